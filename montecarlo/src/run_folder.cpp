#include "lincov_mc/montecarlo/run_folder.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "lincov_mc/core/atomic_file.hpp"
#include "lincov_mc/core/output_folder.hpp"
#include "lincov_mc/montecarlo/binary_io.hpp"
#include "lincov_mc/montecarlo/montecarlo_json.hpp"

namespace lincov_mc::montecarlo {

namespace fs = std::filesystem;

namespace {

using Json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

constexpr std::uint64_t kCheckpointMagic = 0x3150434d434c4cULL;  // "LLCMCP1"
constexpr std::uint64_t kCheckpointVersion = 1;

fs::path partial_dir(const fs::path& dir) { return dir / core::kPartialFolder; }
fs::path checkpoint_file(const fs::path& dir) { return partial_dir(dir) / "checkpoint.bin"; }

fs::path segment_file(const fs::path& dir, long segment) {
  char name[64];
  std::snprintf(name, sizeof name, "segment-%09ld.h5", segment);
  return partial_dir(dir) / name;
}

std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + file.string());
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

/// What a checkpoint holds.
struct Checkpoint {
  std::string provenance;  ///< JSON text of the run's provenance
  long segments = 0;       ///< store segments [0, segments) belong to the checkpoint
  MonteCarloCheckpoint state;
};

void write_checkpoint(const fs::path& dir, const Checkpoint& c) {
  BinaryWriter w;
  w.u64(kCheckpointMagic);
  w.u64(kCheckpointVersion);
  w.str(c.provenance);
  w.i64(c.segments);
  w.i64(c.state.next_sample);
  c.state.sums.write(w);
  w.u64(c.state.kept.size());
  for (const SampleRecord& r : c.state.kept) write_record(w, r);
  core::write_file_atomically(checkpoint_file(dir), w.take());
}

Checkpoint read_checkpoint(const fs::path& dir) {
  const std::string bytes = read_bytes(checkpoint_file(dir));
  BinaryReader r(bytes);
  if (r.u64() != kCheckpointMagic || r.u64() != kCheckpointVersion) {
    throw std::runtime_error(checkpoint_file(dir).string() +
                             " is not a checkpoint of this version");
  }
  Checkpoint c;
  c.provenance = r.str();
  c.segments = r.i64();
  c.state.next_sample = r.i64();
  c.state.sums = RunSums::read(r);
  const std::uint64_t kept = r.u64();
  for (std::uint64_t k = 0; k < kept; ++k) c.state.kept.push_back(read_record(r));
  if (!r.at_end()) throw std::runtime_error(checkpoint_file(dir).string() + ": trailing bytes");
  return c;
}

/// Writes the store segments and checkpoints of a run in its folder.
class FolderObserver final : public RunObserver {
 public:
  FolderObserver(const FolderRunOptions& folder, std::string provenance, long segments,
                 long failures_so_far)
      : folder_(folder),
        provenance_(std::move(provenance)),
        segments_(segments),
        failures_seen_(failures_so_far),
        last_checkpoint_(Clock::now()) {}

  void set_layout(const StoreLayout& layout) { layout_ = layout; }

  void after_block(const std::vector<SampleRecord>& block,
                   const MonteCarloCheckpoint& state) override {
    if (folder_.store != StoreLevel::kNone) {
      const std::vector<SampleFailure> new_failures(state.sums.failures.begin() + failures_seen_,
                                                    state.sums.failures.end());
      // Each block's failures are the last ones (blocks run in sample order).
      const fs::path file = segment_file(folder_.dir, segments_);
      fs::path tmp = file;
      tmp += ".tmp." + std::to_string(segments_);
      {
        StoreWriter writer(tmp, layout_);
        for (const SampleRecord& r : block) writer.append(r);
        writer.append_failures(new_failures);
        writer.close();
      }
      fs::rename(tmp, file);
      ++segments_;
    }
    failures_seen_ = static_cast<long>(state.sums.failures.size());
    const bool stopping = folder_.stop != nullptr && folder_.stop->load();
    const double since = std::chrono::duration<double>(Clock::now() - last_checkpoint_).count();
    if (stopping || since >= folder_.checkpoint_every_s) checkpoint(state);
  }

  bool stop_requested() override { return folder_.stop != nullptr && folder_.stop->load(); }

  void checkpoint(const MonteCarloCheckpoint& state) {
    write_checkpoint(folder_.dir, {provenance_, segments_, state});
    last_checkpoint_ = Clock::now();
  }

  long segments() const { return segments_; }

 private:
  const FolderRunOptions& folder_;
  std::string provenance_;
  StoreLayout layout_;
  long segments_;
  long failures_seen_;
  Clock::time_point last_checkpoint_;
};

/// Removes what an interruption left after the checkpoint: temporaries, and store segments the
/// checkpoint does not count.
void clean_partial(const fs::path& dir, long segments) {
  core::remove_temporaries(dir);
  std::error_code ec;
  if (!fs::is_directory(partial_dir(dir), ec)) return;
  std::vector<fs::path> doomed;
  for (const fs::directory_entry& e : fs::directory_iterator(partial_dir(dir))) {
    const std::string name = e.path().filename().string();
    if (name.rfind("segment-", 0) == 0) {
      const long k = std::strtol(name.c_str() + 8, nullptr, 10);
      if (k >= segments) doomed.push_back(e.path());
    }
  }
  for (const fs::path& p : doomed) fs::remove(p, ec);
}

}  // namespace

Json run_identity(const core::Provenance& p) {
  Json id;
  id["scenario_sha256"] = p.scenario_sha256;
  for (const std::string& key : core::statistics_settings()) {
    if (key == "scenario_sha256") continue;
    id[key] = p.settings.contains(key) ? p.settings.at(key) : Json();
  }
  for (const char* key : {"sample_range", "store"}) {
    id[key] = p.settings.contains(key) ? p.settings.at(key) : Json();
  }
  return id;
}

bool has_checkpoint(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(checkpoint_file(dir), ec);
}

core::Provenance checkpoint_provenance(const fs::path& dir) {
  return core::provenance_from_json(Json::parse(read_checkpoint(dir).provenance));
}

void finish_folder(const fs::path& dir) {
  std::error_code ec;
  fs::remove_all(partial_dir(dir), ec);
}

MonteCarloRun run_monte_carlo_in_folder(const core::ClosedLoopSystem& system,
                                        MonteCarloOptions options, const FolderRunOptions& folder,
                                        const core::Provenance& provenance) {
  const std::string provenance_text = core::to_json(provenance).dump();
  Checkpoint resumed;
  bool have_resumed = false;
  if (folder.resume && has_checkpoint(folder.dir)) {
    core::Provenance old;
    try {
      resumed = read_checkpoint(folder.dir);
      old = core::provenance_from_json(Json::parse(resumed.provenance));
    } catch (const std::exception& e) {
      // A damaged checkpoint is bad input to --resume, not a bug.
      throw std::invalid_argument("the checkpoint in " + folder.dir.string() + " cannot be read (" +
                                  e.what() + ")");
    }
    const Json a = run_identity(old);
    const Json b = run_identity(provenance);
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (!b.contains(it.key()) || b.at(it.key()) != it.value()) {
        throw std::invalid_argument(
            "the run in " + folder.dir.string() + " was made with " + it.key() + " = " +
            it.value().dump() + ", this command has " +
            (b.contains(it.key()) ? b.at(it.key()).dump() : std::string("none")) +
            " (resume with the options of the interrupted run)");
      }
    }
    have_resumed = true;
    clean_partial(folder.dir, resumed.segments);
  } else {
    finish_folder(folder.dir);  // a stale .partial of nothing resumable
  }
  std::error_code ec;
  fs::create_directories(partial_dir(folder.dir), ec);
  if (ec) throw std::runtime_error("cannot create " + partial_dir(folder.dir).string());

  RunObserver* const caller = options.observer;  // told of the start and every block too
  FolderObserver observer(folder, have_resumed ? resumed.provenance : provenance_text,
                          have_resumed ? resumed.segments : 0,
                          have_resumed ? static_cast<long>(resumed.state.sums.failures.size()) : 0);
  options.observer = &observer;
  if (have_resumed) options.resume = &resumed.state;

  struct LayoutHook final : RunObserver {
    FolderObserver& inner;
    StoreLevel level;
    const core::Provenance& provenance;
    RunObserver* outer;
    explicit LayoutHook(FolderObserver& o, StoreLevel l, const core::Provenance& p, RunObserver* c)
        : inner(o), level(l), provenance(p), outer(c) {}
    void on_start(const MonteCarloRun& run) override {
      MonteCarloRun with_provenance = run;
      with_provenance.provenance = provenance;
      inner.set_layout(store_layout(with_provenance, level));
      if (outer != nullptr) outer->on_start(run);
    }
    void after_block(const std::vector<SampleRecord>& block,
                     const MonteCarloCheckpoint& state) override {
      // The caller's first: a stop it requests through folder.stop checkpoints this block.
      if (outer != nullptr) outer->after_block(block, state);
      inner.after_block(block, state);
    }
    bool stop_requested() override { return inner.stop_requested(); }
    void at_start_state(const MonteCarloCheckpoint& state) override {
      inner.checkpoint(state);  // the folder's identity, from the first moment
    }
  } hook(observer, folder.store, provenance, caller);
  options.observer = &hook;

  MonteCarloRun run = run_monte_carlo(system, options);
  run.provenance = provenance;
  if (!run.complete) return run;

  // Complete: the store in sample order from its segments, then the statistics.
  const fs::path dir = folder.dir;
  if (folder.store != StoreLevel::kNone) {
    std::vector<fs::path> segments;
    for (long k = 0; k < observer.segments(); ++k) segments.push_back(segment_file(dir, k));
    concatenate_stores(segments, dir / kStoreFile, store_layout(run, folder.store));
  }
  run.provenance.finished_utc = core::utc_now();
  write_monte_carlo_outputs(run, dir);
  return run;
}

}  // namespace lincov_mc::montecarlo
