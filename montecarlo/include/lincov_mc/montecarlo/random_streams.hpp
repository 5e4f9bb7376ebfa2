#pragma once

/// @file
/// Counter-based random streams for the Monte Carlo (docs/montecarlo.md, docs/numerics.md
/// "Random numbers").
///
/// Every draw is a pure function of (seed, sample, stream, draw index), computed with Random123's
/// Philox4x64-10:
///
///   key     = {seed, sample}
///   counter = {block, stream, kind, 0},   block = draw index / 4, kind 0 = normal, 1 = uniform
///
/// One Philox call gives four 64-bit words w0..w3. Uniform draw k of a stream is
/// `r123::u01<double>(w[k mod 4])` of block k/4 (kind 1), a value in (0, 1]. Normal draws come from
/// block k/4 of kind 0 by the project's own Box–Muller transform: with u_a = u01(w0),
/// u_b = u01(w1) (and likewise w2, w3 for the second pair),
///
///   z0 = √(−2 ln u_a) cos(2π u_b),   z1 = √(−2 ln u_a) sin(2π u_b),
///
/// so normal draw k is z_{k mod 4} of block k/4 (u01 never returns 0, so the logarithm is finite).
/// Nothing depends on std::normal_distribution (implementation-defined) or on any shared generator:
/// any sample can be replayed alone, and a new stream leaves every other stream's draws unchanged.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <vector>

#include "lincov_mc/core/closed_loop_system.hpp"

namespace lincov_mc::montecarlo {

/// Stream id of the initial true dispersion δx₀ ~ N(0, D₀). Fixed and far above any system's
/// noise_streams() count, so a system that adds a stream does not move these draws.
inline constexpr int kStreamInitialDispersion = 1 << 30;
/// Stream id of the initial navigation knowledge error δe₀ ~ N(0, P₀).
inline constexpr int kStreamInitialKnowledge = (1 << 30) + 1;

/// Uniform draw `index` of `stream` for (seed, sample): u01 of one Philox4x64 word, in (0, 1].
/// @throws std::invalid_argument if stream < 0.
double uniform_draw(std::uint64_t seed, std::uint64_t sample, int stream, std::uint64_t index);

/// Standard normal draw `index` of `stream` for (seed, sample), by the Box–Muller transform above.
/// @throws std::invalid_argument if stream < 0.
double normal_draw(std::uint64_t seed, std::uint64_t sample, int stream, std::uint64_t index);

/// The random draws of one Monte Carlo sample: each stream is read sequentially from draw index 0.
/// normal(s, n) returns normal_draw(seed, sample, s, k) for the next n indices k of stream s, so
/// the values do not depend on how requests are chunked or interleaved between streams.
/// Not thread-safe (one object per sample, used by one thread).
class SampleDraws final : public core::RandomDraws {
 public:
  SampleDraws(std::uint64_t seed, std::uint64_t sample) : seed_(seed), sample_(sample) {}

  /// The next `n` standard normal draws of `stream`.
  /// @throws std::invalid_argument if stream < 0 or n < 0.
  Eigen::VectorXd normal(int stream, int n) override;
  /// normal(stream, out.size()) into `out`, with no heap allocation once the stream exists.
  /// @throws std::invalid_argument if stream < 0.
  void normal_into(int stream, Eigen::Ref<Eigen::VectorXd> out) override;
  /// normal_into() computing only the Box–Muller pairs that hold a needed draw (the others are
  /// set to 0; the stream advances by out.size()).
  /// @throws std::invalid_argument if stream < 0 or needed.size() != out.size().
  void normal_into_needed(int stream, Eigen::Ref<Eigen::VectorXd> out,
                          const std::vector<char>& needed) override;

  /// The next `n` uniform draws in (0, 1] of `stream` (a sequence separate from the normals).
  /// @throws std::invalid_argument if stream < 0 or n < 0.
  Eigen::VectorXd uniform(int stream, int n);

  /// Normal draws of `stream` taken so far.
  std::uint64_t normals_used(int stream) const;

  std::uint64_t seed() const { return seed_; }
  std::uint64_t sample() const { return sample_; }

 private:
  struct Stream {
    std::uint64_t next = 0;                   ///< next draw index
    std::uint64_t block = ~std::uint64_t{0};  ///< block held in `words` and `values`
    std::array<std::uint64_t, 4> words{};     ///< the block's Philox output (normals)
    unsigned pairs = 0;                       ///< normals: bit p set = values[2p], [2p+1] computed
    std::array<double, 4> values{};
  };
  void fill_normals(int stream, Eigen::Ref<Eigen::VectorXd> out, const std::vector<char>* needed);
  std::uint64_t seed_;
  std::uint64_t sample_;
  std::map<int, Stream> normals_;
  std::map<int, Stream> uniforms_;
};

}  // namespace lincov_mc::montecarlo
