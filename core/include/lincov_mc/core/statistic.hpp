#pragma once

/// @file
/// The statistics both engines report and the spaces they are reported in, as types: which
/// covariance of a CovarianceSet (Eqs. 39–42 and the flight computer's P̂), or a maneuver's Δv,
/// and whether in the error coordinates of the state layouts or of the report quantities. Their
/// names ("D_true", "D_nav", "P_true", "P_hat", "dv"; "state", "report") are the ones every
/// output file and option uses.

#include <Eigen/Core>
#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "lincov_mc/core/engine_results.hpp"

namespace lincov_mc::core {

/// One reported statistic.
enum class Statistic {
  kDTrue,  ///< true dispersion δx = x ⊖ x̄ (truth coordinates in the state space)
  kDNav,   ///< navigation dispersion δx̂ = x̂ ⊖ m(x̄)
  kPTrue,  ///< true navigation error δe = x̂ ⊖ m(x)
  kPHat,   ///< the flight computer's own covariance (no sample covariance)
  kDv,     ///< a maneuver's Δv (commanded or applied)
};

/// The three sample covariances the Monte Carlo and LinCov both estimate, in report order.
inline constexpr std::array<Statistic, 3> kSampleStatistics = {Statistic::kDTrue, Statistic::kDNav,
                                                               Statistic::kPTrue};
/// The four covariances of a CovarianceSet, in report order.
inline constexpr std::array<Statistic, 4> kCovarianceStatistics = {
    Statistic::kDTrue, Statistic::kDNav, Statistic::kPTrue, Statistic::kPHat};

/// Where a covariance is expressed.
enum class Space {
  kState,   ///< error coordinates of the truth layout (D_true) or the navigation layout (others)
  kReport,  ///< the report quantities (report_layout(), e.g. relative position in LVLH)
};

/// "D_true", "D_nav", "P_true", "P_hat", "dv".
constexpr std::string_view to_string(Statistic s) {
  switch (s) {
    case Statistic::kDTrue:
      return "D_true";
    case Statistic::kDNav:
      return "D_nav";
    case Statistic::kPTrue:
      return "P_true";
    case Statistic::kPHat:
      return "P_hat";
    case Statistic::kDv:
      return "dv";
  }
  return "?";
}

/// "state", "report".
constexpr std::string_view to_string(Space s) { return s == Space::kState ? "state" : "report"; }

/// The statistic named `name` (to_string()'s names), or none.
constexpr std::optional<Statistic> statistic_from_string(std::string_view name) {
  for (Statistic s :
       {Statistic::kDTrue, Statistic::kDNav, Statistic::kPTrue, Statistic::kPHat, Statistic::kDv}) {
    if (to_string(s) == name) return s;
  }
  return std::nullopt;
}

/// Written by name in JSON ("D_true", ...) and in text streams.
NLOHMANN_JSON_SERIALIZE_ENUM(Statistic, {{Statistic::kDTrue, "D_true"},
                                         {Statistic::kDNav, "D_nav"},
                                         {Statistic::kPTrue, "P_true"},
                                         {Statistic::kPHat, "P_hat"},
                                         {Statistic::kDv, "dv"}})
NLOHMANN_JSON_SERIALIZE_ENUM(Space, {{Space::kState, "state"}, {Space::kReport, "report"}})
inline std::ostream& operator<<(std::ostream& out, Statistic s) { return out << to_string(s); }
inline std::ostream& operator<<(std::ostream& out, Space s) { return out << to_string(s); }

/// What the statistic is, in words and symbols ("true dispersion δx = x ⊖ x̄").
constexpr std::string_view description(Statistic s) {
  switch (s) {
    case Statistic::kDTrue:
      return "true dispersion δx = x ⊖ x̄";
    case Statistic::kDNav:
      return "navigation dispersion δx̂ = x̂ ⊖ m(x̄)";
    case Statistic::kPTrue:
      return "true navigation error δe = x̂ ⊖ m(x)";
    case Statistic::kPHat:
      return "the filter's own covariance P̂";
    case Statistic::kDv:
      return "Δv";
  }
  return "?";
}

/// Whether the statistic is one of a CovarianceSet's four covariances (not Δv).
constexpr bool is_covariance(Statistic s) { return s != Statistic::kDv; }

/// Whether the statistic's state-space covariance is in truth coordinates (D_true) rather than
/// navigation coordinates.
constexpr bool in_truth_coordinates(Statistic s) { return s == Statistic::kDTrue; }

namespace detail {
inline void require_covariance(Statistic s) {
  if (!is_covariance(s)) throw std::invalid_argument("Δv is not a member of a CovarianceSet");
}
}  // namespace detail

/// The covariance of statistic `s` in space `space`.
/// @throws std::invalid_argument for Statistic::kDv.
inline const Eigen::MatrixXd& covariance(const CovarianceSet& c, Statistic s, Space space) {
  detail::require_covariance(s);
  const bool state = space == Space::kState;
  switch (s) {
    case Statistic::kDTrue:
      return state ? c.D_true : c.report_D_true;
    case Statistic::kDNav:
      return state ? c.D_nav : c.report_D_nav;
    case Statistic::kPTrue:
      return state ? c.P_true : c.report_P_true;
    default:
      return state ? c.P_hat : c.report_P_hat;
  }
}
inline Eigen::MatrixXd& covariance(CovarianceSet& c, Statistic s, Space space) {
  return const_cast<Eigen::MatrixXd&>(covariance(std::as_const(c), s, space));
}

/// The sample mean that goes with statistic `s` in `space`; null for P̂ (no sample statistic).
/// @throws std::invalid_argument for Statistic::kDv.
inline const Eigen::VectorXd* mean(const CovarianceSet& c, Statistic s, Space space) {
  detail::require_covariance(s);
  const bool state = space == Space::kState;
  switch (s) {
    case Statistic::kDTrue:
      return state ? &c.mean_dx : &c.report_mean_dx;
    case Statistic::kDNav:
      return state ? &c.mean_dx_hat : &c.report_mean_dx_hat;
    case Statistic::kPTrue:
      return state ? &c.mean_de : &c.report_mean_de;
    default:
      return nullptr;
  }
}
inline Eigen::VectorXd* mean(CovarianceSet& c, Statistic s, Space space) {
  return const_cast<Eigen::VectorXd*>(mean(std::as_const(c), s, space));
}

/// The report-space covariance of statistic `s` at one point of the output grid.
/// @throws std::invalid_argument for Statistic::kDv.
inline const Eigen::MatrixXd& covariance(const GridPointResult& g, Statistic s) {
  detail::require_covariance(s);
  switch (s) {
    case Statistic::kDTrue:
      return g.report_D_true;
    case Statistic::kDNav:
      return g.report_D_nav;
    case Statistic::kPTrue:
      return g.report_P_true;
    default:
      return g.report_P_hat;
  }
}
inline Eigen::MatrixXd& covariance(GridPointResult& g, Statistic s) {
  return const_cast<Eigen::MatrixXd&>(covariance(std::as_const(g), s));
}

}  // namespace lincov_mc::core
