#pragma once

/// @file
/// Monte Carlo across MPI ranks (docs/campaigns.md, "MPI"). Under `mpirun -n R` (or `srun`),
/// rank r flies the contiguous part [A + n·r/R, A + n·(r+1)/R) of the samples [A, B) with the
/// ordinary engine and its threads, in its own folder `DIR/.partial/mpi/rank-r` (its own
/// checkpoint and store: resume works rank by rank); then every rank sends its exact sums (the
/// sums.bin encoding) and kept records to rank 0, which adds them with RunSums::add, concatenates
/// the ranks' stores in sample order and alone writes the output folder and prints. Exact sums
/// depend only on the set of samples, so the statistics are bit-identical to one process for
/// any R and thread count.
///
/// Without an MPI launcher (or in a build without MPI, LINCOV_MC_MPI=OFF) everything here is
/// the single-process behaviour: one rank, nothing to agree on.

#include <filesystem>
#include <string>

#include "lincov_mc/core/closed_loop_system.hpp"
#include "lincov_mc/core/provenance.hpp"
#include "lincov_mc/montecarlo/monte_carlo.hpp"
#include "lincov_mc/montecarlo/run_folder.hpp"

namespace lincov_mc::app::mpi {

/// MPI for the lifetime of main(): initialized only when an MPI launcher started the process
/// (and the build has MPI), finalized at the end.
class Session {
 public:
  Session(int& argc, char**& argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
};

/// Whether the build has MPI.
bool built_with_mpi();
int rank();
int size();
/// More than one rank.
bool active();
/// Rank 0: the one that writes outputs and prints.
bool root();

/// Waits for every rank (nothing without MPI).
void barrier();
/// Rank 0's `value` on every rank.
int broadcast(int value);
/// Whether `dir` holds a Monte Carlo interrupted under MPI (its ranks' checkpoints).
bool interrupted_under_mpi(const std::filesystem::path& dir);

/// Bad input found on this rank: before the ranks agreed the input is good, the first failing
/// rank prints `message` and every rank returns 2 (nothing written); after it, this rank prints
/// and aborts the job with status 2. Returns the exit status (2).
int bad_input(const std::string& message);
/// An internal error: printed; under MPI the job is aborted with status 3. Returns 3.
int internal_error(const std::string& message);

/// Every rank has checked its input: collective. If any rank failed (bad_input() before this),
/// every rank exits with status 2, nothing written.
void inputs_checked();

/// For a command that writes `dir` (no Monte Carlo of its own): agree the input is good, rank 0
/// prepares the folder (core::prepare_output_folder), then every rank waits for it.
void prepare_output(const std::filesystem::path& dir, bool force);

/// For a command that flies the Monte Carlo of `provenance` (its settings hold sample_range)
/// in `dir`: under MPI, checks that there are at least as many samples as ranks and, for a
/// resume, that the interrupted run used as many ranks and the same settings; then as
/// prepare_output() (a resume prepares nothing). Single process: a resume of a run
/// interrupted under MPI is refused. @throws core::InputError.
void prepare_run_folder(const std::filesystem::path& dir, bool force, bool resume,
                        const core::Provenance& provenance);

/// montecarlo::run_monte_carlo_in_folder() over the ranks (see the file comment). On rank 0 the
/// run of all samples, its outputs written in folder.dir; on the others their own part. If any
/// rank stopped early, every rank returns an incomplete run (each rank's checkpoint holds).
montecarlo::MonteCarloRun run_in_folder(const core::ClosedLoopSystem& system,
                                        montecarlo::MonteCarloOptions options,
                                        const montecarlo::FolderRunOptions& folder,
                                        const core::Provenance& provenance);

}  // namespace lincov_mc::app::mpi
