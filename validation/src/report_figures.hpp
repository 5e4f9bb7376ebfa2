#pragma once

// Internal to validation/: the report's plots (docs/report.md). Every figure is declared once,
// through a FigureSink, so html_report() and plot_ids() cannot disagree about which plots exist.

#include <functional>
#include <string>
#include <vector>

#include "lincov_mc/validation/report.hpp"

namespace lincov_mc::validation::internal {

/// Everything a figure is drawn from.
struct ReportContext {
  const Comparison& comparison;
  const core::EngineResults& lincov;
  const core::EngineResults& mc;
  const ComparisonSetup& setup;
  const ReportData& data;
  const ReportOptions& options;
  /// LinCov alone (lincov_html_report()): `comparison` and `mc` are empty and not drawn.
  bool lincov_only = false;
  /// data.samples if they match the results (sizes of key times, maneuvers, grid and vectors),
  /// else null; `samples_note` says why they are not used.
  const std::vector<montecarlo::SampleRecord>* samples = nullptr;
  std::string samples_note;
};

/// Checks data.samples against the results and fills ctx.samples / ctx.samples_note.
void attach_samples(ReportContext& ctx);

/// The axes of a report block: data.axes, else default_block_axes(), with one label per
/// component.
BlockAxes axes_of(const ReportContext& ctx, const core::StateBlock& block);

/// Receives the report's sections and figures in page order.
class FigureSink {
 public:
  virtual ~FigureSink() = default;
  /// A figure: `id` is unique in the page; `draw` returns the gnuplot script body (after the
  /// terminal and output are set) for a `width`×`height` SVG; `caption` is HTML.
  virtual void figure(const std::string& id, const std::string& caption, int width, int height,
                      const std::function<std::string()>& draw) = 0;
  /// HTML text between figures (section headings, tables, notes).
  virtual void html(const std::string& text) = 0;
};

/// The 3σ time histories: per report block, D_true, D_nav, P_true and P̂.
void history_section(const ReportContext& ctx, FigureSink& sink);
/// Dispersion ellipses at the key times with the Monte Carlo scatter (paper Figs. 4–5).
void ellipse_section(const ReportContext& ctx, FigureSink& sink);
/// Δv per maneuver: table, and LinCov 3σ against the Monte Carlo histogram.
void dv_section(const ReportContext& ctx, FigureSink& sink);
/// The `plan` options table and arrival ellipses (only with data.plan).
void plan_section(const ReportContext& ctx, FigureSink& sink);
/// Error against range (only with data.error_vs_range).
void range_section(const ReportContext& ctx, FigureSink& sink);
/// LinCov's validity index against time, one figure per source, the threshold marked.
void validity_section(const ReportContext& ctx, FigureSink& sink);

/// A plot id from free text: letters, digits, '_', '-' and '.' kept, '+' written "plus",
/// anything else '_'.
std::string id_part(const std::string& s);

/// "%.4g"-style number text ("NaN" for NaN).
std::string fmt(double x, const char* f = "%.4g");

}  // namespace lincov_mc::validation::internal
