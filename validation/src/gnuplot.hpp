#pragma once

// Internal to validation/: running gnuplot for the report (report.cpp, report_figures.cpp).

#include <optional>
#include <string>

namespace lincov_mc::validation::internal {

/// Single-quotes a word for /bin/sh.
std::string shell_quote(const std::string& s);

/// A gnuplot single-quoted string literal ('' stands for a quote inside it).
std::string gp_string(const std::string& s);

/// `&`, `<`, `>`, `"` escaped for HTML text and attribute values.
std::string html_escape(const std::string& s);

/// Runs gnuplot on `body` after `set terminal svg size width,height` and `set output`; the script
/// goes through a file, the pipe carries one `load` line. Returns the `<svg ...>...</svg>` element
/// with every id it defines prefixed by `id_prefix` (and every reference to them), so many plots
/// inline in one page keep unique ids; nullopt with `error` set on failure.
std::optional<std::string> run_gnuplot(const std::string& gnuplot, const std::string& body,
                                       int width, int height, const std::string& id_prefix,
                                       std::string& error);

/// Prefixes every `id="X"` in an SVG with `prefix` and rewrites `href="#X"`, `xlink:href="#X"`
/// and `url(#X)` accordingly.
std::string prefix_svg_ids(const std::string& svg, const std::string& prefix);

}  // namespace lincov_mc::validation::internal
