// Streaming statistics, blocks, checkpoints, failures and the sample store of the Monte Carlo
// (docs/montecarlo.md), on the exact linear toy system (tests/support/linear_toy_system.hpp).

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "lincov_mc/montecarlo/monte_carlo.hpp"
#include "lincov_mc/montecarlo/montecarlo_json.hpp"
#include "lincov_mc/montecarlo/random_streams.hpp"
#include "lincov_mc/montecarlo/sample_store.hpp"
#include "linear_toy_system.hpp"

namespace lincov_mc::montecarlo {
namespace {

using testing::LinearToySystem;

constexpr std::uint64_t kSeed = 20261220;

MonteCarloOptions options(long first, long end, int threads) {
  MonteCarloOptions o;
  o.seed = kSeed;
  o.first_sample = first;
  o.end_sample = end;
  o.threads = threads;
  o.kept_samples = 100000;
  o.kept_grid_samples = 100000;
  return o;
}

/// montecarlo.json's statistics as text (threads and timing aside): equal texts, equal bits.
std::string statistics_text(const MonteCarloRun& run) {
  nlohmann::ordered_json j = monte_carlo_to_json(run);
  j.erase("threads");
  j.erase("timing_s");
  j.erase("provenance");
  return j.dump(1);
}

std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("lincov_mc_stream_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// The streaming sums give the two-pass sample covariance (about the mean, N − 1) of the kept
// records to rounding: the bound 1e-12 relative to σ² is 10⁴ ε, far above the ε·|m|²/σ² of the
// one-pass formula with |m| ≲ σ, and far below any sampling effect.
TEST(Streaming, SumsGiveTheTwoPassCovariance) {
  const LinearToySystem toy;
  const long N = 250;
  const MonteCarloRun run = run_monte_carlo(toy, options(0, N, 2));
  ASSERT_EQ(static_cast<long>(run.samples.size()), N);
  for (std::size_t k = 0; k < run.results.key_times.size(); ++k) {
    const Eigen::Index n = run.samples[0].key_times[k].dx.size();
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(n);
    for (const SampleRecord& r : run.samples) mean += r.key_times[k].dx;
    mean /= static_cast<double>(N);
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(n, n);
    for (const SampleRecord& r : run.samples) {
      const Eigen::VectorXd d = r.key_times[k].dx - mean;
      cov += d * d.transpose();
    }
    cov /= static_cast<double>(N - 1);
    const Eigen::MatrixXd& S = run.results.key_times[k].stats.D_true;
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = 0; j < n; ++j) {
        const double scale = std::sqrt(cov(i, i) * cov(j, j));
        EXPECT_LE(std::abs(S(i, j) - cov(i, j)), 1e-12 * scale)
            << "key " << k << " (" << i << "," << j << ")";
      }
    }
    EXPECT_LE((run.results.key_times[k].stats.mean_dx - mean).cwiseAbs().maxCoeff(),
              1e-12 * std::sqrt(cov.diagonal().maxCoeff()));
  }
}

// The block size, the thread count and the kept records never change a bit of the statistics.
TEST(Streaming, BlocksThreadsAndKeptRecordsDoNotChangeTheBits) {
  const LinearToySystem toy;
  const MonteCarloRun reference = run_monte_carlo(toy, options(0, 130, 1));
  const std::string text = statistics_text(reference);
  for (const long block : {1L, 7L, 64L, 1000L}) {
    for (const int threads : {1, 3}) {
      MonteCarloOptions o = options(0, 130, threads);
      o.block_samples = block;
      o.kept_samples = 10;
      o.kept_grid_samples = 3;
      const MonteCarloRun run = run_monte_carlo(toy, o);
      EXPECT_EQ(statistics_text(run), text) << "block " << block << ", threads " << threads;
      ASSERT_EQ(run.samples.size(), 10u);
      EXPECT_EQ(run.samples[2].grid.size(), reference.samples[2].grid.size());
      EXPECT_TRUE(run.samples[3].grid.empty());  // kept without its grid
      EXPECT_TRUE(run.samples[9].key_times == reference.samples[9].key_times);
    }
  }
}

/// Stops a run after `blocks` blocks, keeping the state it had then.
class StopAfter final : public RunObserver {
 public:
  explicit StopAfter(int blocks) : left_(blocks) {}
  void after_block(const std::vector<SampleRecord>& block,
                   const MonteCarloCheckpoint& state) override {
    for (const SampleRecord& r : block) seen_.push_back(r.index);
    state_ = state;
    --left_;
  }
  bool stop_requested() override { return left_ <= 0; }
  const MonteCarloCheckpoint& state() const { return state_; }
  const std::vector<long>& seen() const { return seen_; }

 private:
  int left_;
  MonteCarloCheckpoint state_;
  std::vector<long> seen_;
};

// A run stopped after some blocks and resumed from its state equals the uninterrupted run to
// the bit; the observer sees every sample once, in order.
TEST(Streaming, ResumeFromAStateIsBitIdentical) {
  const LinearToySystem toy;
  const MonteCarloRun whole = run_monte_carlo(toy, options(10, 210, 2));
  StopAfter stop(3);
  MonteCarloOptions first = options(10, 210, 2);
  first.block_samples = 16;
  first.observer = &stop;
  const MonteCarloRun part = run_monte_carlo(toy, first);
  EXPECT_FALSE(part.complete);
  EXPECT_EQ(part.next_sample, 10 + 3 * 16);
  EXPECT_EQ(stop.state().next_sample, 10 + 3 * 16);
  ASSERT_EQ(stop.seen().size(), 48u);
  for (std::size_t k = 0; k < stop.seen().size(); ++k) EXPECT_EQ(stop.seen()[k], 10 + long(k));

  MonteCarloOptions rest = options(10, 210, 1);
  rest.block_samples = 5;  // another block size and thread count after the resume
  const MonteCarloCheckpoint state = stop.state();
  rest.resume = &state;
  const MonteCarloRun resumed = run_monte_carlo(toy, rest);
  EXPECT_TRUE(resumed.complete);
  EXPECT_EQ(statistics_text(resumed), statistics_text(whole));
  EXPECT_TRUE(resumed.samples == whole.samples);

  // A state of another range is refused.
  MonteCarloOptions other = options(0, 100, 1);
  other.resume = &state;
  EXPECT_THROW(run_monte_carlo(toy, other), std::invalid_argument);
}

/// Draws that throw for one sample, and give a NaN initial dispersion for another.
class FaultyDraws final : public core::RandomDraws {
 public:
  FaultyDraws(std::uint64_t seed, long sample)
      : inner_(seed, static_cast<std::uint64_t>(sample)), sample_(sample) {}
  Eigen::VectorXd normal(int stream, int n) override {
    if (sample_ == 5 && stream != kStreamInitialDispersion && stream != kStreamInitialKnowledge &&
        ++calls_ == 40) {
      throw std::runtime_error("injected model exception");
    }
    Eigen::VectorXd z = inner_.normal(stream, n);
    if (sample_ == 9 && stream == kStreamInitialDispersion) {
      z(0) = std::numeric_limits<double>::quiet_NaN();
    }
    return z;
  }

 private:
  SampleDraws inner_;
  long sample_;
  int calls_ = 0;
};

// A failed sample is recorded (index, time, reason) and left out; the others' statistics are
// exactly those of the runs around it (exact sums); max_failures stops a run that goes wrong.
TEST(Streaming, FailedSamplesAreRecordedAndLeftOut) {
  const LinearToySystem toy;
  MonteCarloOptions o = options(0, 40, 2);
  o.draws_factory = [](std::uint64_t seed, long sample) {
    return std::make_unique<FaultyDraws>(seed, sample);
  };
  const MonteCarloRun run = run_monte_carlo(toy, o);
  EXPECT_TRUE(run.complete);
  ASSERT_EQ(run.failed_samples(), 2);
  EXPECT_EQ(run.completed_samples(), 38);
  const SampleFailure& a = run.sums.failures[0];
  const SampleFailure& b = run.sums.failures[1];
  EXPECT_EQ(a.index, 5);
  EXPECT_EQ(a.reason, "injected model exception");
  EXPECT_GT(a.t_s, 0.0);
  EXPECT_EQ(b.index, 9);
  EXPECT_NE(b.reason.find("non-finite"), std::string::npos) << b.reason;
  EXPECT_EQ(b.t_s, 0.0);
  std::vector<MonteCarloRun> parts;
  for (const auto& [first, end] : std::vector<std::pair<long, long>>{{0, 5}, {6, 9}, {10, 40}}) {
    parts.push_back(run_monte_carlo(toy, options(first, end, 1)));
  }
  MonteCarloRun merged = parts[0];
  for (std::size_t i = 1; i < parts.size(); ++i) {
    merged.sums.add(parts[i].sums);
  }
  reduce_statistics(merged);
  EXPECT_TRUE(core::results_identical(run.results, merged.results));
  // The failures travel through montecarlo.json.
  const MonteCarloRun back = monte_carlo_from_json(monte_carlo_to_json(run));
  EXPECT_EQ(back.sums.failures, run.sums.failures);

  MonteCarloOptions strict = o;
  strict.max_failures = 1;
  strict.block_samples = 4;
  const MonteCarloRun stopped = run_monte_carlo(toy, strict);
  EXPECT_FALSE(stopped.complete);
  EXPECT_EQ(stopped.next_sample, 12);  // the block of sample 9 ends at 12
  EXPECT_NE(stopped.stop_reason.find("--max-failures 1"), std::string::npos);
}

// The store holds every completed sample in order, bit for bit, and concatenated segments give
// the store of the whole run.
TEST(SampleStore, RoundTripAndConcatenation) {
  const LinearToySystem toy;
  const auto dir = temp_dir("store");
  const MonteCarloRun run = run_monte_carlo(toy, options(0, 150, 2));
  for (const StoreLevel level : {StoreLevel::kKeyTimes, StoreLevel::kFull}) {
    const StoreLayout layout = store_layout(run, level);
    {
      StoreWriter a(dir / "a.h5", layout);
      StoreWriter b(dir / "b.h5", layout);
      for (const SampleRecord& r : run.samples) (r.index < 70 ? a : b).append(r);
      b.append_failures({{151, 2.5, "a failure"}});
      a.close();
      b.close();
    }
    concatenate_stores({dir / "a.h5", dir / "b.h5"}, dir / "all.h5", layout);
    const StoreReader reader(dir / "all.h5");
    ASSERT_EQ(reader.rows(), 150);
    EXPECT_TRUE(reader.layout().compatible(layout));
    const std::vector<SampleRecord> back = reader.read(0, 150);
    for (std::size_t k = 0; k < back.size(); ++k) {
      SampleRecord want = run.samples[k];
      want.covariances = SampleCovariances{};
      if (level != StoreLevel::kFull) want.grid.clear();
      EXPECT_TRUE(back[k] == want) << "row " << k;
    }
    ASSERT_EQ(reader.failures().size(), 1u);
    EXPECT_EQ(reader.failures()[0].reason, "a failure");
    EXPECT_THROW(reader.read(140, 20), std::out_of_range);
  }
  // A store of another layout is refused.
  const StoreLayout keytimes = store_layout(run, StoreLevel::kKeyTimes);
  EXPECT_THROW(concatenate_stores({dir / "a.h5"}, dir / "x.h5", keytimes), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace lincov_mc::montecarlo
