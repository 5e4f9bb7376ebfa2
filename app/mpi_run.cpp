#include "mpi_run.hpp"

#include <chrono>
#include <climits>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "cli_values.hpp"
#include "lincov_mc/core/output_folder.hpp"
#include "lincov_mc/montecarlo/binary_io.hpp"
#include "lincov_mc/montecarlo/montecarlo_json.hpp"
#include "lincov_mc/montecarlo/sample_store.hpp"

#if defined(LINCOV_MC_HAVE_MPI)
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace lincov_mc::app::mpi {

namespace fs = std::filesystem;
namespace mc = lincov_mc::montecarlo;

namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitInternal = 3;

int g_rank = 0;
int g_size = 1;
[[maybe_unused]] bool g_initialized = false;  ///< MPI_Init was called (MPI builds)
bool g_agreed = false;  ///< inputs_checked() has passed: errors now abort the job

fs::path mpi_dir(const fs::path& dir) { return dir / core::kPartialFolder / "mpi"; }
fs::path rank_dir(const fs::path& dir, int r) {
  return mpi_dir(dir) / ("rank-" + std::to_string(r));
}
fs::path ranks_file(const fs::path& dir) { return mpi_dir(dir) / "ranks"; }

/// The contiguous part of [first, end) rank r of `ranks` flies.
std::pair<long, long> rank_range(long first, long end, int r, int ranks) {
  const long n = end - first;
  return {first + n * r / ranks, first + n * (r + 1) / ranks};
}

std::pair<long, long> provenance_range(const core::Provenance& p) {
  const auto& range = p.settings.at("sample_range");
  return {range.at(0).get<long>(), range.at(1).get<long>()};
}

core::Provenance rank_provenance(const core::Provenance& p, int r) {
  core::Provenance out = p;
  const auto [first, end] = provenance_range(p);
  const auto [a, b] = rank_range(first, end, r, g_size);
  out.settings["sample_range"] = {a, b};
  out.settings["mpi_rank"] = r;
  out.settings["mpi_ranks"] = g_size;
  return out;
}

#if defined(LINCOV_MC_HAVE_MPI)
bool launched_by_mpi() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"}) {
    if (std::getenv(var) != nullptr) return true;
  }
  return false;
}

/// The lowest rank with `failed` set, or size() if none (collective).
int first_failed_rank(bool failed) {
  int mine = failed ? g_rank : g_size;
  int first = g_size;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  return first;
}

/// Waits for every rank without spinning: a rank that finished its samples early would
/// otherwise poll at full speed inside the next collective and take a core from the ranks still
/// flying (Open MPI busy-waits), which a shared or oversubscribed node feels.
void idle_barrier() {
  MPI_Request request = MPI_REQUEST_NULL;
  MPI_Ibarrier(MPI_COMM_WORLD, &request);
  int done = 0;
  while (true) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done != 0) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

long sum_long(long v) {
  long out = 0;
  MPI_Allreduce(&v, &out, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
  return out;
}

/// Every rank's `bytes` on rank 0 (in rank order); empty elsewhere.
std::vector<std::string> gather_bytes(const std::string& bytes) {
  if (bytes.size() > static_cast<std::size_t>(INT_MAX)) {
    throw std::runtime_error("MPI: a rank's sums exceed 2 GiB");
  }
  const int mine = static_cast<int>(bytes.size());
  std::vector<int> sizes(static_cast<std::size_t>(g_size), 0);
  MPI_Gather(&mine, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<int> offsets(static_cast<std::size_t>(g_size), 0);
  long total = 0;
  for (int r = 0; r < g_size; ++r) {
    offsets[static_cast<std::size_t>(r)] = static_cast<int>(total);
    total += sizes[static_cast<std::size_t>(r)];
  }
  if (g_rank == 0 && total > INT_MAX) throw std::runtime_error("MPI: the sums exceed 2 GiB");
  std::string all(g_rank == 0 ? static_cast<std::size_t>(total) : 0, '\0');
  MPI_Gatherv(bytes.data(), mine, MPI_BYTE, all.data(), sizes.data(), offsets.data(), MPI_BYTE, 0,
              MPI_COMM_WORLD);
  std::vector<std::string> out;
  if (g_rank != 0) return out;
  for (int r = 0; r < g_size; ++r) {
    out.push_back(all.substr(static_cast<std::size_t>(offsets[static_cast<std::size_t>(r)]),
                             static_cast<std::size_t>(sizes[static_cast<std::size_t>(r)])));
  }
  return out;
}
#else
int first_failed_rank(bool failed) { return failed ? 0 : 1; }
void idle_barrier() {}
long sum_long(long v) { return v; }
std::vector<std::string> gather_bytes(const std::string& bytes) { return {bytes}; }
#endif

}  // namespace

Session::Session(int& argc, char**& argv) {
#if defined(LINCOV_MC_HAVE_MPI)
  if (!launched_by_mpi()) return;
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  g_initialized = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
#else
  (void)argc;
  (void)argv;
  // Started by mpirun with several ranks, a build without MPI would run the whole command once
  // per rank into the same folder: refuse, as bad input, before anything is written.
  const char* n = std::getenv("OMPI_COMM_WORLD_SIZE");
  if (n == nullptr) n = std::getenv("PMI_SIZE");
  if (n != nullptr && std::atoi(n) > 1) {
    const char* r = std::getenv("OMPI_COMM_WORLD_RANK");
    if (r == nullptr) r = std::getenv("PMI_RANK");
    if (r == nullptr || std::atoi(r) == 0) {
      std::cerr << "lincov-mc: this build has no MPI (LINCOV_MC_MPI=OFF): run it without mpirun, "
                   "or build it with MPI (docs/campaigns.md)\n";
    }
    std::exit(kExitBadInput);
  }
#endif
}

Session::~Session() {
#if defined(LINCOV_MC_HAVE_MPI)
  if (g_initialized) MPI_Finalize();
  g_initialized = false;
#endif
}

bool built_with_mpi() {
#if defined(LINCOV_MC_HAVE_MPI)
  return true;
#else
  return false;
#endif
}

int rank() { return g_rank; }
int size() { return g_size; }
bool active() { return g_size > 1; }
bool root() { return g_rank == 0; }

void barrier() {
#if defined(LINCOV_MC_HAVE_MPI)
  if (active()) MPI_Barrier(MPI_COMM_WORLD);
#endif
}

int broadcast(int value) {
#if defined(LINCOV_MC_HAVE_MPI)
  if (active()) MPI_Bcast(&value, 1, MPI_INT, 0, MPI_COMM_WORLD);
#endif
  return value;
}

bool interrupted_under_mpi(const fs::path& dir) {
  std::error_code ec;
  return fs::exists(ranks_file(dir), ec);
}

int bad_input(const std::string& message) {
  if (!active()) {
    std::cerr << message << "\n";
    return kExitBadInput;
  }
  if (!g_agreed) {
    if (first_failed_rank(true) == g_rank) std::cerr << message << "\n";
    return kExitBadInput;
  }
#if defined(LINCOV_MC_HAVE_MPI)
  std::cerr << "rank " << g_rank << ": " << message << "\n";
  MPI_Abort(MPI_COMM_WORLD, kExitBadInput);
#endif
  return kExitBadInput;
}

int internal_error(const std::string& message) {
  std::cerr << (active() ? "rank " + std::to_string(g_rank) + ": " : std::string()) << message
            << "\n";
#if defined(LINCOV_MC_HAVE_MPI)
  if (active()) MPI_Abort(MPI_COMM_WORLD, kExitInternal);
#endif
  return kExitInternal;
}

void inputs_checked() {
  if (!active() || g_agreed) return;
  if (first_failed_rank(false) < g_size) {
    // Another rank refused the input and said why; this one exits as it does.
#if defined(LINCOV_MC_HAVE_MPI)
    MPI_Finalize();
    g_initialized = false;
#endif
    std::exit(kExitBadInput);
  }
  g_agreed = true;
}

void prepare_output(const fs::path& dir, bool force) {
  inputs_checked();
  if (root()) core::prepare_output_folder(dir, force);
  barrier();
}

void prepare_run_folder(const fs::path& dir, bool force, bool resume,
                        const core::Provenance& provenance) {
  std::error_code ec;
  if (!active()) {
    if (resume && fs::exists(ranks_file(dir), ec)) {
      throw bad_option("--resume", "a run interrupted without MPI",
                       "'" + dir.string() + "', a run interrupted under mpirun -n " +
                           std::to_string([&] {
                             int n = 0;
                             std::ifstream(ranks_file(dir)) >> n;
                             return n;
                           }()) +
                           " (resume it with the same mpirun -n)");
    }
    if (!resume) core::prepare_output_folder(dir, force);
    return;
  }
  const auto [first, end] = provenance_range(provenance);
  if (end - first < g_size) {
    throw bad_option("--samples",
                     "at least as many samples as MPI ranks (" + std::to_string(g_size) + ")",
                     std::to_string(end - first));
  }
  if (resume) {
    if (fs::exists(ranks_file(dir), ec)) {
      int ranks = 0;
      std::ifstream(ranks_file(dir)) >> ranks;
      if (ranks != g_size) {
        throw bad_option("--resume", "a run interrupted under mpirun -n " + std::to_string(g_size),
                         "'" + dir.string() + "', interrupted under mpirun -n " +
                             std::to_string(ranks) + " (resume it with mpirun -n " +
                             std::to_string(ranks) + ")");
      }
      const fs::path mine = rank_dir(dir, g_rank);
      if (mc::has_checkpoint(mine)) {
        core::Provenance old;
        try {
          old = mc::checkpoint_provenance(mine);
        } catch (const std::exception& e) {
          throw bad_option(
              "--resume", "a folder of the same run",
              "the checkpoint in " + mine.string() + " cannot be read (" + e.what() + ")");
        }
        const auto a = mc::run_identity(old);
        const auto b = mc::run_identity(rank_provenance(provenance, g_rank));
        for (auto it = a.begin(); it != a.end(); ++it) {
          if (!b.contains(it.key()) || b.at(it.key()) != it.value()) {
            throw bad_option("--resume", "a folder of the same run",
                             "the run in " + dir.string() + " was made with " + it.key() + " = " +
                                 it.value().dump() + ", this command has " +
                                 (b.contains(it.key()) ? b.at(it.key()).dump() : "none"));
          }
        }
      }
    } else if (mc::has_checkpoint(dir)) {
      throw bad_option("--resume", "a run interrupted under mpirun -n " + std::to_string(g_size),
                       "'" + dir.string() +
                           "', a run interrupted without MPI (resume it without "
                           "mpirun, or with -n 1)");
    }
  }
  inputs_checked();
  if (root()) {
    if (!resume) core::prepare_output_folder(dir, force);
    fs::create_directories(mpi_dir(dir));
    std::ofstream(ranks_file(dir)) << g_size << "\n";
  }
  barrier();
  fs::create_directories(rank_dir(dir, g_rank));
}

mc::MonteCarloRun run_in_folder(const core::ClosedLoopSystem& system, mc::MonteCarloOptions options,
                                const mc::FolderRunOptions& folder,
                                const core::Provenance& provenance) {
  if (!active()) return mc::run_monte_carlo_in_folder(system, options, folder, provenance);
  const auto t_start = std::chrono::steady_clock::now();
  const long first = options.first_sample;
  const long end = options.end_sample;
  const auto [a, b] = rank_range(first, end, g_rank, g_size);
  options.first_sample = a;
  options.end_sample = b;
  if (!root()) options.progress = false;
  mc::FolderRunOptions mine = folder;
  mine.dir = rank_dir(folder.dir, g_rank);
  mine.resume = folder.resume;
  mc::MonteCarloRun local =
      mc::run_monte_carlo_in_folder(system, options, mine, rank_provenance(provenance, g_rank));

  idle_barrier();
  const long incomplete = sum_long(local.complete ? 0 : 1);
  const long done = sum_long(local.next_sample - a);
  if (incomplete > 0) {
    local.complete = false;
    local.first_sample = first;
    local.end_sample = end;
    local.next_sample = first + done;
    local.stop_reason =
        (local.stop_reason.empty() ? std::string("another rank stopped") : local.stop_reason) +
        "; " + std::to_string(incomplete) + " of " + std::to_string(g_size) +
        " MPI ranks stopped early, " + std::to_string(done) + " of " + std::to_string(end - first) +
        " samples done (each rank keeps its own checkpoint; resume with the same "
        "mpirun -n " +
        std::to_string(g_size) + ")";
    return local;
  }

  // The exact sums (sums.bin's encoding) and the kept records, to rank 0.
  mc::BinaryWriter w;
  local.sums.write(w);
  w.u64(local.samples.size());
  for (const mc::SampleRecord& r : local.samples) mc::write_record(w, r);
  const std::vector<std::string> parts = gather_bytes(w.take());
  if (!root()) return local;

  mc::MonteCarloRun merged;
  for (int r = 0; r < g_size; ++r) {
    mc::MonteCarloRun shard = local;  // the same system, layouts and reference on every rank
    const auto [ra, rb] = rank_range(first, end, r, g_size);
    mc::BinaryReader in(parts[static_cast<std::size_t>(r)]);
    shard.sums = mc::RunSums::read(in);
    shard.samples.clear();
    const std::uint64_t kept = in.u64();
    for (std::uint64_t k = 0; k < kept; ++k) shard.samples.push_back(mc::read_record(in));
    if (!in.at_end())
      throw std::runtime_error("MPI: trailing bytes from rank " + std::to_string(r));
    shard.first_sample = ra;
    shard.end_sample = rb;
    shard.next_sample = rb;
    shard.complete = true;
    if (r == 0) {
      merged = std::move(shard);
      mc::reduce_statistics(merged);
    } else {
      mc::merge_into(merged, shard, options.kept_samples);
    }
  }
  merged.provenance = provenance;
  merged.provenance.settings["mpi_ranks"] = g_size;
  if (folder.store != mc::StoreLevel::kNone) {
    std::vector<fs::path> stores;
    for (int r = 0; r < g_size; ++r) stores.push_back(rank_dir(folder.dir, r) / mc::kStoreFile);
    mc::concatenate_stores(stores, folder.dir / mc::kStoreFile,
                           mc::store_layout(merged, folder.store));
  }
  merged.timing_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  merged.provenance.finished_utc = core::utc_now();
  mc::write_monte_carlo_outputs(merged, folder.dir);
  return merged;
}

}  // namespace lincov_mc::app::mpi
