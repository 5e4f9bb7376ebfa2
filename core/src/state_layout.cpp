#include "lincov_mc/core/state_layout.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace lincov_mc::core {

namespace internal {

void layout_size_abort(const char* what, const char* quantity, long got, long expected) {
  std::fprintf(stderr, "lincov_mc::core::StateLayout::%s: %s is %ld, expected %ld\n", what,
               quantity, got, expected);
  std::abort();
}

void check_cross_dims(long rows, long cols, const StateLayout& row_layout,
                      const StateLayout& col_layout) {
  if (rows != row_layout.error_size() || cols != col_layout.error_size()) {
    throw std::invalid_argument(fmt::format(
        "error_block: matrix is {}x{}, expected {}x{} (row layout [{}], column layout [{}])", rows,
        cols, row_layout.error_size(), col_layout.error_size(), row_layout.describe(),
        col_layout.describe()));
  }
}

}  // namespace internal

StateLayout& StateLayout::add_block(std::string_view name, BlockKind kind, int size,
                                    int error_size) {
  if (name.empty()) {
    throw std::invalid_argument("StateLayout: a block name must not be empty");
  }
  if (contains(name)) {
    throw std::invalid_argument(fmt::format(
        "StateLayout: duplicate block name '{}' (existing blocks: {})", name, describe()));
  }
  if (size < 1) {
    throw std::invalid_argument(
        fmt::format("StateLayout: block '{}' has size {}, expected >= 1", name, size));
  }
  StateBlock b{std::string(name), kind, size, error_size, size_, error_size_};
  index_.emplace(b.name, static_cast<int>(blocks_.size()));
  blocks_.push_back(std::move(b));
  size_ += size;
  error_size_ += error_size;
  return *this;
}

StateLayout& StateLayout::add_vector(std::string_view name, int n) {
  return add_block(name, BlockKind::kVector, n, n);
}

StateLayout& StateLayout::add_attitude(std::string_view name) {
  return add_block(name, BlockKind::kAttitude, 4, 3);
}

StateLayout& StateLayout::append(const StateLayout& other, std::string_view prefix) {
  // Check every name first so that a failure leaves *this unchanged.
  for (const StateBlock& b : other.blocks_) {
    const std::string name = std::string(prefix) + b.name;
    if (contains(name)) {
      throw std::invalid_argument(
          fmt::format("StateLayout: duplicate block name '{}' when appending (existing blocks: {})",
                      name, describe()));
    }
  }
  if (&other == this) {
    // Only reachable with a non-empty prefix; copy first, add_block grows blocks_.
    const StateLayout copy = other;
    return append(copy, prefix);
  }
  for (const StateBlock& b : other.blocks_) {
    add_block(std::string(prefix) + b.name, b.kind, b.size, b.error_size);
  }
  return *this;
}

StateLayout StateLayout::concat(std::initializer_list<Part> parts) {
  StateLayout out;
  for (const Part& p : parts) {
    out.append(p.layout, p.prefix);
  }
  return out;
}

bool StateLayout::contains(std::string_view name) const {
  return index_.find(name) != index_.end();
}

const StateBlock& StateLayout::block(std::string_view name) const {
  const auto it = index_.find(name);
  if (it == index_.end()) {
    throw std::out_of_range(fmt::format("StateLayout: no block named '{}' (existing blocks: {})",
                                        name, blocks_.empty() ? "none" : describe()));
  }
  return blocks_[static_cast<std::size_t>(it->second)];
}

std::string StateLayout::describe() const {
  std::string out;
  for (const StateBlock& b : blocks_) {
    if (!out.empty()) out += ", ";
    out += b.name;
  }
  return out;
}

VecX<double> StateLayout::zero_value() const {
  VecX<double> x = VecX<double>::Zero(size_);
  for (const StateBlock& b : blocks_) {
    if (b.kind == BlockKind::kAttitude) {
      x.segment<4>(b.offset) = quat_identity<double>();
    }
  }
  return x;
}

bool StateLayout::operator==(const StateLayout& other) const {
  if (blocks_.size() != other.blocks_.size()) return false;
  for (std::size_t i = 0; i < blocks_.size(); ++i) {
    const StateBlock& a = blocks_[i];
    const StateBlock& b = other.blocks_[i];
    if (a.name != b.name || a.kind != b.kind || a.size != b.size) return false;
  }
  return true;
}

void StateLayout::check_dims(const char* what, long rows, long cols) const {
  if (rows != error_size_ || cols != error_size_) {
    throw std::invalid_argument(fmt::format("StateLayout::{}: matrix is {}x{}, expected {}x{} ({})",
                                            what, rows, cols, error_size_, error_size_,
                                            describe()));
  }
}

void StateLayout::check_count(const char* what, const char* quantity, long got,
                              long expected) const {
  if (got != expected) {
    throw std::invalid_argument(fmt::format("StateLayout::{}: {} is {}, expected {} ({})", what,
                                            quantity, got, expected, describe()));
  }
}

void StateLayout::plus_in_place(Eigen::Ref<VecX<double>> x,
                                const Eigen::Ref<const VecX<double>>& delta) const {
  if (x.size() != size_) internal::layout_size_abort("plus_in_place", "x.size()", x.size(), size_);
  if (delta.size() != error_size_) {
    internal::layout_size_abort("plus_in_place", "delta.size()", delta.size(), error_size_);
  }
  for (const StateBlock& b : blocks_) {
    if (b.kind == BlockKind::kVector) {
      x.segment(b.offset, b.size) += delta.segment(b.error_offset, b.size);
    } else {
      const Quat<double> q_bar = x.segment<4>(b.offset);
      const Vec3<double> d_theta = delta.segment<3>(b.error_offset);
      x.segment<4>(b.offset) = quat_multiply(delta_quat(d_theta), q_bar);
    }
  }
}

}  // namespace lincov_mc::core
