#pragma once

/// @file
/// The sample store (docs/outputs.md, "The sample store"): an HDF5 file of per-sample values,
/// one row per completed sample in sample order, chunked and compressed (shuffle + deflate),
/// appended as samples finish. What it keeps is chosen by StoreLevel:
///
///   keytimes  index, stream_key, dx0, de0, key/{dx, dx_hat, de, report_dx, report_dx_hat,
///             report_de} [N × K × ·], maneuver/{dv_commanded, dv_applied} [N × M × n_dv],
///             counters [N × C]; failures/{index, t_s, reason}
///   full      the same and grid/{report_dx, report_dx_hat, report_de} [N × G × n_r]
///
/// Root attributes: format, level, system, seed, sample_range, and JSON texts of the layouts,
/// events and provenance. Objects carry no modification times, and rows are written in whole
/// chunks, so two stores of the same samples hold the same datasets to the bit however the run
/// was split, interrupted or resumed.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "lincov_mc/montecarlo/monte_carlo.hpp"

namespace lincov_mc::montecarlo {

/// What the store keeps (`--store`).
enum class StoreLevel { kNone, kKeyTimes, kFull };

std::string to_string(StoreLevel level);
/// "none", "keytimes" or "full"; nullopt otherwise.
std::optional<StoreLevel> parse_store_level(const std::string& text);

/// The store's file name in an output folder.
inline constexpr const char* kStoreFile = "store.h5";
inline constexpr const char* kStoreFormat = "lincov_mc.store/1";

/// The shape and identity of a store (from the run it belongs to).
struct StoreLayout {
  StoreLevel level = StoreLevel::kKeyTimes;
  std::string system;
  std::uint64_t seed = 0;
  long first_sample = 0;
  long end_sample = 0;
  Eigen::Index n = 0, n_nav = 0, n_report = 0, n_dv = 0;
  std::size_t key_times = 0, maneuvers = 0, grid_points = 0, counters = 0;
  nlohmann::ordered_json description;  ///< layouts, event names and times (JSON attribute)
  std::string provenance;              ///< the run's provenance, JSON text
  /// Whether two layouts describe stores that can be concatenated (all but the provenance and
  /// the sample range equal).
  bool compatible(const StoreLayout& other) const;
};

/// The layout of the store of `run` (its skeleton suffices: layouts and reference events).
StoreLayout store_layout(const MonteCarloRun& run, StoreLevel level);

/// Writes a store. Rows are buffered and written in whole chunks of kStoreChunkRows.
class StoreWriter {
 public:
  /// Creates `file` (replacing it). @throws std::runtime_error if HDF5 cannot create it.
  StoreWriter(const std::filesystem::path& file, const StoreLayout& layout);
  ~StoreWriter();
  StoreWriter(const StoreWriter&) = delete;
  StoreWriter& operator=(const StoreWriter&) = delete;
  /// Appends one completed sample. @throws std::invalid_argument if its shape is not the
  /// layout's.
  void append(const SampleRecord& record);
  void append_failures(const std::vector<SampleFailure>& failures);
  /// Writes what is buffered and closes the file. Called by the destructor if not before
  /// (errors are then swallowed: call it).
  void close();
  long rows() const { return rows_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  long rows_ = 0;
};

/// Reads a store.
class StoreReader {
 public:
  /// @throws std::runtime_error if the file is not a readable store of kStoreFormat.
  explicit StoreReader(const std::filesystem::path& file);
  ~StoreReader();
  StoreReader(const StoreReader&) = delete;
  StoreReader& operator=(const StoreReader&) = delete;
  const StoreLayout& layout() const;
  long rows() const;
  /// Rows [first, first + count) as records (grid values only in a full store).
  std::vector<SampleRecord> read(long first, long count) const;
  std::vector<SampleFailure> failures() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Writes `out` (through a temporary and a rename) with the rows and failures of `inputs` in
/// order, under `layout` (its provenance and sample range); every input must be compatible.
/// Reads one input at a time. @throws std::invalid_argument naming an incompatible input.
void concatenate_stores(const std::vector<std::filesystem::path>& inputs,
                        const std::filesystem::path& out, const StoreLayout& layout);

/// Rows per chunk (and per write).
inline constexpr long kStoreChunkRows = 64;

}  // namespace lincov_mc::montecarlo
