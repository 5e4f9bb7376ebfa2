#pragma once

/// @file
/// A Monte Carlo run that lives in its output folder (docs/montecarlo.md, "Checkpoint and
/// resume"): while it runs, `DIR/.partial/` holds
///
///   checkpoint.bin    the completed samples [first, next) as exact sums, failures and kept
///                     records, and the run's identity; rewritten atomically every
///                     `checkpoint_every_s` seconds and when a stop is requested (a signal)
///   segment-N.h5      the sample store of block N (when --store is not none), each written
///                     atomically when its block ends
///
/// so that an interruption at any moment — kill -9 included — loses at most the samples flown
/// since the last checkpoint, and resume continues from it: segments after the checkpoint and
/// temporary files are removed, the remaining samples flown, and the statistics and store come
/// out bit-identical to an uninterrupted run (sums are exact; the store is rewritten in sample
/// order from its segments). When the run completes, store.h5, sums.bin and montecarlo.json are
/// written; finish_folder() removes .partial once the caller has written its own outputs and
/// the manifest.

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>

#include "lincov_mc/core/provenance.hpp"
#include "lincov_mc/montecarlo/monte_carlo.hpp"
#include "lincov_mc/montecarlo/sample_store.hpp"

namespace lincov_mc::montecarlo {

/// How to run a Monte Carlo in its folder.
struct FolderRunOptions {
  std::filesystem::path dir;                 ///< the output folder (prepared by the caller)
  StoreLevel store = StoreLevel::kKeyTimes;  ///< what the sample store keeps
  double checkpoint_every_s = 30.0;          ///< seconds between checkpoints
  bool resume = false;                       ///< continue the run a checkpoint in dir describes
  /// Set (by a signal handler) to stop the run after its current block, with a checkpoint.
  const std::atomic<bool>* stop = nullptr;
};

/// The identity a checkpoint must share with a resumed run: the provenance's statistics
/// settings, the scenario digest, the sample range and the store level.
nlohmann::ordered_json run_identity(const core::Provenance& provenance);

/// Runs (or resumes) `options`'s samples of `system` in `folder.dir` (see the file comment).
/// `options.observer`, if set, is told of the start and of every block (progress); it stops the
/// run through `folder.stop`, so that the block it stops after is checkpointed.
/// `provenance` is the run's (written into every output). Returns the run; if it stopped early
/// (a stop request, max_failures) `complete` is false and the checkpoint holds its state.
/// @throws std::invalid_argument if `folder.resume` and the folder's checkpoint belongs to
///   another run (the message names the setting that differs).
MonteCarloRun run_monte_carlo_in_folder(const core::ClosedLoopSystem& system,
                                        MonteCarloOptions options, const FolderRunOptions& folder,
                                        const core::Provenance& provenance);

/// Whether `dir` holds the checkpoint of an interrupted run.
bool has_checkpoint(const std::filesystem::path& dir);

/// The provenance recorded in `dir`'s checkpoint. @throws std::runtime_error if unreadable.
core::Provenance checkpoint_provenance(const std::filesystem::path& dir);

/// Removes `dir/.partial` (after the run's outputs and manifest are written).
void finish_folder(const std::filesystem::path& dir);

}  // namespace lincov_mc::montecarlo
