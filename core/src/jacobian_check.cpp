#include "lincov_mc/core/jacobian_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace lincov_mc::core {

namespace internal {

void check_jacobian_size(const char* what, const char* quantity, long got, long expected) {
  if (got != expected) {
    throw std::invalid_argument(
        fmt::format("{}: {} is {}, expected {}", what, quantity, got, expected));
  }
}

StateLayout additive_layout(int n) {
  StateLayout layout;
  layout.add_vector("x", n);
  return layout;
}

}  // namespace internal

namespace {

/// Column groups [start, start + size) covering all columns.
using ColumnGroups = std::vector<std::pair<Eigen::Index, Eigen::Index>>;

ColumnGroups single_group(Eigen::Index cols) { return {{0, cols}}; }

ColumnGroups layout_groups(const StateLayout& in, Eigen::Index cols) {
  internal::check_jacobian_size("compare_jacobians", "Jacobian columns", cols, in.error_size());
  ColumnGroups groups;
  for (const StateBlock& b : in.blocks()) groups.emplace_back(b.error_offset, b.error_size);
  return groups;
}

Eigen::MatrixXd relative_errors(const Eigen::MatrixXd& j_autodiff, const Eigen::MatrixXd& j_hand,
                                const ColumnGroups& groups, const JacobianCheckOptions& options) {
  internal::check_jacobian_size("compare_jacobians", "j_hand.rows()", j_hand.rows(),
                                j_autodiff.rows());
  internal::check_jacobian_size("compare_jacobians", "j_hand.cols()", j_hand.cols(),
                                j_autodiff.cols());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd rel(j_autodiff.rows(), j_autodiff.cols());
  for (Eigen::Index i = 0; i < j_autodiff.rows(); ++i) {
    for (const auto& [start, size] : groups) {
      double scale = 0.0;
      for (Eigen::Index j = start; j < start + size; ++j) {
        if (std::isfinite(j_autodiff(i, j))) scale = std::max(scale, std::abs(j_autodiff(i, j)));
      }
      const double floor = options.row_floor_fraction * scale + options.abs_floor;
      for (Eigen::Index j = start; j < start + size; ++j) {
        const double a = j_autodiff(i, j);
        const double h = j_hand(i, j);
        if (!std::isfinite(a) || !std::isfinite(h)) {
          rel(i, j) = kInf;
        } else {
          const double diff = std::abs(h - a);
          rel(i, j) = diff == 0.0 ? 0.0 : diff / std::max(std::abs(a), floor);
        }
      }
    }
  }
  return rel;
}

JacobianCheckResult compare(std::string function, const Eigen::MatrixXd& j_autodiff,
                            const Eigen::MatrixXd& j_hand, const Eigen::MatrixXd& rel,
                            const JacobianCheckOptions& options) {
  JacobianCheckResult r;
  r.function = std::move(function);
  r.points = 1;
  r.worst_autodiff = j_autodiff;
  r.worst_hand = j_hand;
  r.rel_tol = options.rel_tol;
  r.worst_point = 0;
  for (Eigen::Index i = 0; i < rel.rows(); ++i) {
    for (Eigen::Index j = 0; j < rel.cols(); ++j) {
      const double diff = std::abs(j_hand(i, j) - j_autodiff(i, j));
      r.max_abs_error = std::max(
          r.max_abs_error, std::isfinite(diff) ? diff : std::numeric_limits<double>::infinity());
      if (rel(i, j) > r.max_rel_error || r.worst_row < 0) {
        r.max_rel_error = rel(i, j);
        r.worst_row = static_cast<int>(i);
        r.worst_col = static_cast<int>(j);
      }
    }
  }
  r.pass = r.max_rel_error <= options.rel_tol;
  return r;
}

}  // namespace

Eigen::MatrixXd jacobian_relative_errors(const Eigen::MatrixXd& j_autodiff,
                                         const Eigen::MatrixXd& j_hand,
                                         const JacobianCheckOptions& options) {
  return relative_errors(j_autodiff, j_hand, single_group(j_autodiff.cols()), options);
}

Eigen::MatrixXd jacobian_relative_errors(const Eigen::MatrixXd& j_autodiff,
                                         const Eigen::MatrixXd& j_hand, const StateLayout& in,
                                         const JacobianCheckOptions& options) {
  return relative_errors(j_autodiff, j_hand, layout_groups(in, j_autodiff.cols()), options);
}

JacobianCheckResult compare_jacobians(std::string function, const Eigen::MatrixXd& j_autodiff,
                                      const Eigen::MatrixXd& j_hand,
                                      const JacobianCheckOptions& options) {
  const Eigen::MatrixXd rel = jacobian_relative_errors(j_autodiff, j_hand, options);
  return compare(std::move(function), j_autodiff, j_hand, rel, options);
}

JacobianCheckResult compare_jacobians(std::string function, const Eigen::MatrixXd& j_autodiff,
                                      const Eigen::MatrixXd& j_hand, const StateLayout& in,
                                      const JacobianCheckOptions& options) {
  const Eigen::MatrixXd rel = jacobian_relative_errors(j_autodiff, j_hand, in, options);
  JacobianCheckResult r = compare(std::move(function), j_autodiff, j_hand, rel, options);
  if (r.worst_col >= 0) {
    for (const StateBlock& b : in.blocks()) {
      if (r.worst_col >= b.error_offset && r.worst_col < b.error_offset + b.error_size) {
        r.worst_input_block = b.name;
      }
    }
  }
  return r;
}

void accumulate(JacobianCheckResult& total, const JacobianCheckResult& more) {
  if (more.points == 0) {
    return;
  }
  if (total.points == 0) {
    std::string name = total.function.empty() ? more.function : total.function;
    total = more;
    total.function = std::move(name);
    return;
  }
  const int offset = total.points;
  total.points += more.points;
  total.max_abs_error = std::max(total.max_abs_error, more.max_abs_error);
  total.pass = total.pass && more.pass;
  total.rel_tol = std::min(total.rel_tol, more.rel_tol);
  if (more.max_rel_error > total.max_rel_error) {
    total.max_rel_error = more.max_rel_error;
    total.worst_autodiff = more.worst_autodiff;
    total.worst_hand = more.worst_hand;
    total.worst_point = offset + more.worst_point;
    total.worst_row = more.worst_row;
    total.worst_col = more.worst_col;
    total.worst_input_block = more.worst_input_block;
  }
}

JacobianCheckResult merge(JacobianCheckResult a, const JacobianCheckResult& b) {
  accumulate(a, b);
  return a;
}

std::string format_jacobian_check_header(int name_width) {
  return fmt::format("{:<{}} {:>7} {:>12} {:>12}  {}", "function", name_width, "points",
                     "max_abs_err", "max_rel_err", "verdict");
}

std::string format_jacobian_check_line(const JacobianCheckResult& result, int name_width) {
  const char* verdict = result.points == 0 ? "NO POINTS" : (result.pass ? "PASS" : "FAIL");
  std::string line =
      fmt::format("{:<{}} {:>7} {:>12.3e} {:>12.3e}  {}", result.function, name_width,
                  result.points, result.max_abs_error, result.max_rel_error, verdict);
  if (result.points > 0 && !result.pass) {
    const bool has_entry = result.worst_row >= 0 && result.worst_col >= 0 &&
                           result.worst_row < result.worst_autodiff.rows() &&
                           result.worst_col < result.worst_autodiff.cols();
    if (has_entry) {
      const std::string block =
          result.worst_input_block.empty() ? "" : fmt::format(" [{}]", result.worst_input_block);
      line += fmt::format(
          " (tol {:.1e}; worst entry ({}, {}){} at point {}: autodiff {:.17g}, hand {:.17g})",
          result.rel_tol, result.worst_row, result.worst_col, block, result.worst_point,
          result.worst_autodiff(result.worst_row, result.worst_col),
          result.worst_hand(result.worst_row, result.worst_col));
    } else {
      line += fmt::format(" (tol {:.1e})", result.rel_tol);
    }
  }
  return line;
}

std::string format_jacobian_check_table(const std::vector<JacobianCheckResult>& results) {
  int width = kJacobianCheckNameWidth;
  for (const JacobianCheckResult& r : results) {
    width = std::max(width, static_cast<int>(r.function.size()));
  }
  std::string table = format_jacobian_check_header(width) + "\n";
  for (const JacobianCheckResult& r : results) {
    table += format_jacobian_check_line(r, width) + "\n";
  }
  return table;
}

}  // namespace lincov_mc::core
