#include "lincov_mc/montecarlo/random_streams.hpp"

#include <Random123/philox.h>

#include <Random123/uniform.hpp>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace lincov_mc::montecarlo {

namespace {

constexpr std::uint64_t kKindNormal = 0;
constexpr std::uint64_t kKindUniform = 1;

void check_stream(int stream) {
  if (stream < 0) {
    throw std::invalid_argument("random stream id is " + std::to_string(stream) +
                                ", expected >= 0");
  }
}

/// One Philox4x64-10 block: key {seed, sample}, counter {block, stream, kind, 0}.
std::array<std::uint64_t, 4> philox_block(std::uint64_t seed, std::uint64_t sample, int stream,
                                          std::uint64_t kind, std::uint64_t block) {
  r123::Philox4x64 rng;
  const r123::Philox4x64::ctr_type ctr = {
      {block, static_cast<std::uint64_t>(stream), kind, std::uint64_t{0}}};
  const r123::Philox4x64::key_type key = {{seed, sample}};
  const r123::Philox4x64::ctr_type out = rng(ctr, key);
  return {out[0], out[1], out[2], out[3]};
}

/// Box–Muller on two u01 uniforms: z0 = r cos θ, z1 = r sin θ, r = √(−2 ln u_a), θ = 2π u_b.
void box_muller(std::uint64_t wa, std::uint64_t wb, double& z0, double& z1) {
  const double u_a = r123::u01<double>(wa);  // (0, 1]: the logarithm is finite
  const double u_b = r123::u01<double>(wb);
  const double r = std::sqrt(-2.0 * std::log(u_a));
  const double theta = 2.0 * std::numbers::pi * u_b;
  z0 = r * std::cos(theta);
  z1 = r * std::sin(theta);
}

std::array<double, 4> normal_block(std::uint64_t seed, std::uint64_t sample, int stream,
                                   std::uint64_t block) {
  const auto w = philox_block(seed, sample, stream, kKindNormal, block);
  std::array<double, 4> z{};
  box_muller(w[0], w[1], z[0], z[1]);
  box_muller(w[2], w[3], z[2], z[3]);
  return z;
}

std::array<double, 4> uniform_block(std::uint64_t seed, std::uint64_t sample, int stream,
                                    std::uint64_t block) {
  const auto w = philox_block(seed, sample, stream, kKindUniform, block);
  return {r123::u01<double>(w[0]), r123::u01<double>(w[1]), r123::u01<double>(w[2]),
          r123::u01<double>(w[3])};
}

}  // namespace

double uniform_draw(std::uint64_t seed, std::uint64_t sample, int stream, std::uint64_t index) {
  check_stream(stream);
  return uniform_block(seed, sample, stream, index / 4)[index % 4];
}

double normal_draw(std::uint64_t seed, std::uint64_t sample, int stream, std::uint64_t index) {
  check_stream(stream);
  return normal_block(seed, sample, stream, index / 4)[index % 4];
}

Eigen::VectorXd SampleDraws::normal(int stream, int n) {
  check_stream(stream);
  if (n < 0) throw std::invalid_argument("normal(): n is " + std::to_string(n) + ", expected >= 0");
  Eigen::VectorXd out(n);
  normal_into(stream, out);
  return out;
}

void SampleDraws::normal_into(int stream, Eigen::Ref<Eigen::VectorXd> out) {
  check_stream(stream);
  fill_normals(stream, out, nullptr);
}

void SampleDraws::normal_into_needed(int stream, Eigen::Ref<Eigen::VectorXd> out,
                                     const std::vector<char>& needed) {
  check_stream(stream);
  if (static_cast<Eigen::Index>(needed.size()) != out.size()) {
    throw std::invalid_argument("normal_into_needed(): needed has " +
                                std::to_string(needed.size()) + " entries, expected " +
                                std::to_string(out.size()));
  }
  fill_normals(stream, out, &needed);
}

void SampleDraws::fill_normals(int stream, Eigen::Ref<Eigen::VectorXd> out,
                               const std::vector<char>* needed) {
  Stream& st = normals_[stream];
  const Eigen::Index n = out.size();
  // Block by block (the same draws as one at a time); within a block only the Box–Muller pairs
  // that hold a needed draw are transformed, each once.
  Eigen::Index i = 0;
  while (i < n) {
    const std::uint64_t block = st.next / 4;
    if (block != st.block) {
      st.words = philox_block(seed_, sample_, stream, kKindNormal, block);
      st.block = block;
      st.pairs = 0;
    }
    const auto k0 = static_cast<Eigen::Index>(st.next % 4);
    const Eigen::Index take = std::min<Eigen::Index>(n - i, 4 - k0);
    for (Eigen::Index j = 0; j < take; ++j) {
      const Eigen::Index at = i + j;
      if (needed != nullptr && (*needed)[static_cast<std::size_t>(at)] == 0) {
        out(at) = 0.0;
        continue;
      }
      const auto k = static_cast<std::size_t>(k0 + j);
      const std::size_t pair = k / 2;
      if ((st.pairs & (1u << pair)) == 0) {
        box_muller(st.words[2 * pair], st.words[2 * pair + 1], st.values[2 * pair],
                   st.values[2 * pair + 1]);
        st.pairs |= 1u << pair;
      }
      out(at) = st.values[k];
    }
    i += take;
    st.next += static_cast<std::uint64_t>(take);
  }
}

Eigen::VectorXd SampleDraws::uniform(int stream, int n) {
  check_stream(stream);
  if (n < 0) {
    throw std::invalid_argument("uniform(): n is " + std::to_string(n) + ", expected >= 0");
  }
  Stream& st = uniforms_[stream];
  Eigen::VectorXd out(n);
  for (int i = 0; i < n; ++i) {
    const std::uint64_t block = st.next / 4;
    if (block != st.block) {
      st.values = uniform_block(seed_, sample_, stream, block);
      st.block = block;
    }
    out(i) = st.values[st.next % 4];
    ++st.next;
  }
  return out;
}

std::uint64_t SampleDraws::normals_used(int stream) const {
  const auto it = normals_.find(stream);
  return it == normals_.end() ? 0 : it->second.next;
}

}  // namespace lincov_mc::montecarlo
