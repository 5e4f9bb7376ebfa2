#pragma once

/// @file
/// Named state blocks, the ⊕/⊖ maps between a state and its error state, and named views on
/// error-state vectors and matrices (docs/architecture.md and "State layouts").
///
/// A layout is an ordered list of blocks. Each block has a value size (its length in the state
/// vector x) and an error size (its length in the error state δx):
/// - `kVector`: size n, error size n; `x ⊕ δ = x + δ`, `y ⊖ x = y − x`;
/// - `kAttitude`: a quaternion [x, y, z, w] (rotation.hpp), size 4, error size 3;
///   `q ⊕ δθ = δq(δθ) ⊗ q̄` (the paper's update, Eqs. 97–98) and
///   `q_y ⊖ q_x = quat_to_rotvec(q_y ⊗ q_x*)`, so `(x ⊕ δ) ⊖ x = δ` for |δθ| < π and
///   `x ⊕ (y ⊖ x) = y` (up to the quaternion sign).
/// Offsets are assigned in insertion order: `offset` in the value vector, `error_offset` in the
/// error vector.
///
/// Example:
///
///     StateLayout chaser;
///     chaser.add_vector("r", 3).add_vector("v", 3).add_attitude("q").add_vector("w", 3);
///     StateLayout truth = StateLayout::concat({{"object.", object}, {"chaser.", chaser}});
///     truth.error_block(P, "chaser.r") = ...;            // 3×3 diagonal block, writable
///     truth.error_block(P, "chaser.r", "object.r");      // cross block
///     truth.error_segment(dx, "chaser.v");               // 3-vector view
///     truth.value_segment(x, "chaser.q");                // 4-vector view of the quaternion
///
/// Name lookups cost a map search and throw on an unknown name: look blocks up once (e.g. when a
/// model is built), not inside Jet-templated model code. plus() and minus() never throw; a size
/// mismatch there is a programming error and aborts with a message.

#include <Eigen/Core>
#include <functional>
#include <initializer_list>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "lincov_mc/core/rotation.hpp"

namespace lincov_mc::core {

/// How a block is perturbed: additively, or as a small rotation of a quaternion.
enum class BlockKind { kVector, kAttitude };

/// One named block of a layout.
struct StateBlock {
  std::string name;  ///< full name, e.g. "chaser.r"
  BlockKind kind;    ///< kVector or kAttitude
  int size;          ///< length in the value vector (4 for an attitude)
  int error_size;    ///< length in the error vector (3 for an attitude)
  int offset;        ///< start in the value vector
  int error_offset;  ///< start in the error vector
};

namespace internal {

/// Prints "StateLayout::<what>: <quantity> is <got>, expected <expected>" and aborts.
[[noreturn]] void layout_size_abort(const char* what, const char* quantity, long got,
                                    long expected);

}  // namespace internal

/// An ordered set of named state blocks with their value and error-state index ranges.
class StateLayout {
 public:
  /// One part of a concatenation: every block of `layout`, renamed `prefix + name`.
  struct Part {
    std::string_view prefix;
    const StateLayout& layout;
  };

  StateLayout() = default;

  /// Appends a vector block of n components (value size = error size = n).
  /// @throws std::invalid_argument if the name is empty or already used, or n < 1.
  StateLayout& add_vector(std::string_view name, int n);

  /// Appends an attitude block: a quaternion [x, y, z, w] (size 4) with a 3-component small-angle
  /// error δθ (error size 3).
  /// @throws std::invalid_argument if the name is empty or already used.
  StateLayout& add_attitude(std::string_view name);

  /// Appends every block of `other`, in order, named `prefix + name`.
  /// @throws std::invalid_argument on a duplicate name (nothing is appended then).
  StateLayout& append(const StateLayout& other, std::string_view prefix = {});

  /// The layout made of the given parts in order, e.g.
  /// `StateLayout::concat({{"truth.", truth}, {"nav.", nav}})` for an augmented state.
  /// @throws std::invalid_argument on a duplicate name.
  static StateLayout concat(std::initializer_list<Part> parts);

  /// Length of the value vector x.
  int size() const { return size_; }
  /// Length of the error vector δx.
  int error_size() const { return error_size_; }
  /// The blocks in order.
  const std::vector<StateBlock>& blocks() const { return blocks_; }
  /// Whether a block of this name exists.
  bool contains(std::string_view name) const;
  /// The block of this name.
  /// @throws std::out_of_range naming the missing block and listing the existing ones.
  const StateBlock& block(std::string_view name) const;
  /// Block names in order, comma-separated (for messages).
  std::string describe() const;

  /// The value vector with every vector block zero and every attitude block the identity.
  VecX<double> zero_value() const;

  /// x ⊕ δ: additive for vector blocks, `δq(δθ) ⊗ q̄` for attitude blocks (Eqs. 97–98).
  /// The result has the scalar of δ; x may be double when δ is a Jet.
  /// @pre x.size() == size(), delta.size() == error_size() (aborts otherwise).
  template <typename DerivedX, typename DerivedD>
  VecX<typename DerivedD::Scalar> plus(const Eigen::MatrixBase<DerivedX>& x,
                                       const Eigen::MatrixBase<DerivedD>& delta) const;

  /// x ← x ⊕ δ in place, for doubles: the arithmetic of plus(), without a heap allocation.
  /// @pre x.size() == size(), delta.size() == error_size() (aborts otherwise).
  void plus_in_place(Eigen::Ref<VecX<double>> x, const Eigen::Ref<const VecX<double>>& delta) const;

  /// y ⊖ x: additive for vector blocks, `quat_to_rotvec(q_y ⊗ q_x*)` for attitude blocks, the
  /// shortest rotation, |δθ| ≤ π. The result has the scalar of y; x may be double when y is a Jet.
  /// @pre sizes == size() (aborts otherwise); the quaternions of x are unit.
  template <typename DerivedY, typename DerivedX>
  VecX<typename DerivedY::Scalar> minus(const Eigen::MatrixBase<DerivedY>& y,
                                        const Eigen::MatrixBase<DerivedX>& x) const;

  /// Diagonal block (name, name) of a square error-state matrix (error_size × error_size), as a
  /// writable Eigen block.
  /// @throws std::out_of_range on an unknown name, std::invalid_argument on a size mismatch.
  template <typename Derived>
  Eigen::Block<Derived> error_block(Eigen::MatrixBase<Derived>& m, std::string_view name) const {
    return error_block(m, name, name);
  }
  template <typename Derived>
  Eigen::Block<const Derived> error_block(const Eigen::MatrixBase<Derived>& m,
                                          std::string_view name) const {
    return error_block(m, name, name);
  }

  /// Cross block (row_name, col_name) of a square error-state matrix, writable.
  template <typename Derived>
  Eigen::Block<Derived> error_block(Eigen::MatrixBase<Derived>& m, std::string_view row_name,
                                    std::string_view col_name) const {
    check_dims("error_block", m.rows(), m.cols());
    const StateBlock& r = block(row_name);
    const StateBlock& c = block(col_name);
    return m.derived().block(r.error_offset, c.error_offset, r.error_size, c.error_size);
  }
  template <typename Derived>
  Eigen::Block<const Derived> error_block(const Eigen::MatrixBase<Derived>& m,
                                          std::string_view row_name,
                                          std::string_view col_name) const {
    check_dims("error_block", m.rows(), m.cols());
    const StateBlock& r = block(row_name);
    const StateBlock& c = block(col_name);
    return m.derived().block(r.error_offset, c.error_offset, r.error_size, c.error_size);
  }

  /// Rows of block `name` of a matrix with error_size() rows (e.g. a Jacobian whose output is
  /// this layout), writable.
  template <typename Derived>
  Eigen::Block<Derived> error_rows(Eigen::MatrixBase<Derived>& m, std::string_view name) const {
    check_count("error_rows", "rows", m.rows(), error_size_);
    const StateBlock& b = block(name);
    return m.derived().block(b.error_offset, 0, b.error_size, m.cols());
  }
  template <typename Derived>
  Eigen::Block<const Derived> error_rows(const Eigen::MatrixBase<Derived>& m,
                                         std::string_view name) const {
    check_count("error_rows", "rows", m.rows(), error_size_);
    const StateBlock& b = block(name);
    return m.derived().block(b.error_offset, 0, b.error_size, m.cols());
  }

  /// Columns of block `name` of a matrix with error_size() columns (e.g. a Jacobian whose input
  /// is this layout, or H), writable.
  template <typename Derived>
  Eigen::Block<Derived> error_cols(Eigen::MatrixBase<Derived>& m, std::string_view name) const {
    check_count("error_cols", "columns", m.cols(), error_size_);
    const StateBlock& b = block(name);
    return m.derived().block(0, b.error_offset, m.rows(), b.error_size);
  }
  template <typename Derived>
  Eigen::Block<const Derived> error_cols(const Eigen::MatrixBase<Derived>& m,
                                         std::string_view name) const {
    check_count("error_cols", "columns", m.cols(), error_size_);
    const StateBlock& b = block(name);
    return m.derived().block(0, b.error_offset, m.rows(), b.error_size);
  }

  /// Segment of block `name` of an error vector (length error_size()), writable.
  template <typename Derived>
  Eigen::VectorBlock<Derived> error_segment(Eigen::MatrixBase<Derived>& v,
                                            std::string_view name) const {
    check_count("error_segment", "length", v.size(), error_size_);
    const StateBlock& b = block(name);
    return v.derived().segment(b.error_offset, b.error_size);
  }
  template <typename Derived>
  Eigen::VectorBlock<const Derived> error_segment(const Eigen::MatrixBase<Derived>& v,
                                                  std::string_view name) const {
    check_count("error_segment", "length", v.size(), error_size_);
    const StateBlock& b = block(name);
    return v.derived().segment(b.error_offset, b.error_size);
  }

  /// Segment of block `name` of a value vector (length size()), writable; 4 long for an attitude.
  template <typename Derived>
  Eigen::VectorBlock<Derived> value_segment(Eigen::MatrixBase<Derived>& x,
                                            std::string_view name) const {
    check_count("value_segment", "length", x.size(), size_);
    const StateBlock& b = block(name);
    return x.derived().segment(b.offset, b.size);
  }
  template <typename Derived>
  Eigen::VectorBlock<const Derived> value_segment(const Eigen::MatrixBase<Derived>& x,
                                                  std::string_view name) const {
    check_count("value_segment", "length", x.size(), size_);
    const StateBlock& b = block(name);
    return x.derived().segment(b.offset, b.size);
  }

  /// Same blocks (names, kinds, sizes) in the same order.
  bool operator==(const StateLayout& other) const;

 private:
  StateLayout& add_block(std::string_view name, BlockKind kind, int size, int error_size);
  void check_dims(const char* what, long rows, long cols) const;
  void check_count(const char* what, const char* quantity, long got, long expected) const;

  std::vector<StateBlock> blocks_;
  std::map<std::string, int, std::less<>> index_;
  int size_ = 0;
  int error_size_ = 0;
};

namespace internal {

/// @throws std::invalid_argument unless m is row_layout.error_size() × col_layout.error_size().
void check_cross_dims(long rows, long cols, const StateLayout& row_layout,
                      const StateLayout& col_layout);

}  // namespace internal

/// Cross block of a matrix whose rows follow `row_layout` and whose columns follow `col_layout`
/// (e.g. M_x, navigation × truth), writable.
/// @throws std::out_of_range on an unknown name, std::invalid_argument on a size mismatch.
template <typename Derived>
Eigen::Block<Derived> error_block(Eigen::MatrixBase<Derived>& m, const StateLayout& row_layout,
                                  std::string_view row_name, const StateLayout& col_layout,
                                  std::string_view col_name) {
  internal::check_cross_dims(m.rows(), m.cols(), row_layout, col_layout);
  const StateBlock& r = row_layout.block(row_name);
  const StateBlock& c = col_layout.block(col_name);
  return m.derived().block(r.error_offset, c.error_offset, r.error_size, c.error_size);
}

/// Read-only form of the cross-layout error_block().
template <typename Derived>
Eigen::Block<const Derived> error_block(const Eigen::MatrixBase<Derived>& m,
                                        const StateLayout& row_layout, std::string_view row_name,
                                        const StateLayout& col_layout, std::string_view col_name) {
  internal::check_cross_dims(m.rows(), m.cols(), row_layout, col_layout);
  const StateBlock& r = row_layout.block(row_name);
  const StateBlock& c = col_layout.block(col_name);
  return m.derived().block(r.error_offset, c.error_offset, r.error_size, c.error_size);
}

template <typename DerivedX, typename DerivedD>
VecX<typename DerivedD::Scalar> StateLayout::plus(const Eigen::MatrixBase<DerivedX>& x,
                                                  const Eigen::MatrixBase<DerivedD>& delta) const {
  using T = typename DerivedD::Scalar;
  if (x.size() != size_) internal::layout_size_abort("plus", "x.size()", x.size(), size_);
  if (delta.size() != error_size_) {
    internal::layout_size_abort("plus", "delta.size()", delta.size(), error_size_);
  }
  const VecX<T> x_t = x.derived().template cast<T>();
  VecX<T> y(size_);
  for (const StateBlock& b : blocks_) {
    if (b.kind == BlockKind::kVector) {
      y.segment(b.offset, b.size) =
          x_t.segment(b.offset, b.size) + delta.derived().segment(b.error_offset, b.size);
    } else {
      const Quat<T> q_bar = x_t.template segment<4>(b.offset);
      const Vec3<T> d_theta = delta.derived().template segment<3>(b.error_offset);
      y.template segment<4>(b.offset) = quat_multiply(delta_quat(d_theta), q_bar);
    }
  }
  return y;
}

template <typename DerivedY, typename DerivedX>
VecX<typename DerivedY::Scalar> StateLayout::minus(const Eigen::MatrixBase<DerivedY>& y,
                                                   const Eigen::MatrixBase<DerivedX>& x) const {
  using T = typename DerivedY::Scalar;
  if (y.size() != size_) internal::layout_size_abort("minus", "y.size()", y.size(), size_);
  if (x.size() != size_) internal::layout_size_abort("minus", "x.size()", x.size(), size_);
  const VecX<T> x_t = x.derived().template cast<T>();
  VecX<T> d(error_size_);
  for (const StateBlock& b : blocks_) {
    if (b.kind == BlockKind::kVector) {
      d.segment(b.error_offset, b.size) =
          y.derived().segment(b.offset, b.size) - x_t.segment(b.offset, b.size);
    } else {
      const Quat<T> q_y = y.derived().template segment<4>(b.offset);
      const Quat<T> q_x = x_t.template segment<4>(b.offset);
      d.template segment<3>(b.error_offset) =
          quat_to_rotvec(quat_multiply(q_y, quat_conjugate(q_x)));
    }
  }
  return d;
}

}  // namespace lincov_mc::core
