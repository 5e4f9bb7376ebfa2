#pragma once

/// @file
/// What one Monte Carlo sample yields: its dispersions and errors at the key times, its Δv
/// dispersions at the maneuvers, its report dispersions on the output grid, its event counters
/// (SampleRecord) — or, if its flight failed, when and why (SampleFailure).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "lincov_mc/montecarlo/binary_io.hpp"

namespace lincov_mc::montecarlo {

/// One sample's values at one key time (error coordinates of the layouts).
struct KeyTimeSample {
  Eigen::VectorXd dx;                                 ///< δx = x ⊖ x̄, n
  Eigen::VectorXd dx_hat;                             ///< δx̂ = x̂ ⊖ m(x̄), n̂
  Eigen::VectorXd de;                                 ///< δe = x̂ ⊖ m(x), n̂
  Eigen::VectorXd report_dx;                          ///< r(x) ⊖ r(x̄), n_r
  Eigen::VectorXd report_dx_hat;                      ///< r̂(x̂) ⊖ r(x̄), n_r
  Eigen::VectorXd report_de;                          ///< r̂(x̂) ⊖ r(x), n_r
  bool operator==(const KeyTimeSample& other) const;  ///< exact (bitwise) equality, sizes included
};

/// One sample's Δv dispersions at one maneuver (system's Δv frame).
struct ManeuverSample {
  Eigen::VectorXd dv_commanded;                        ///< Δv_com − Δv̄_com
  Eigen::VectorXd dv_applied;                          ///< Δv_app − Δv̄_app
  bool operator==(const ManeuverSample& other) const;  ///< exact (bitwise) equality, sizes included
};

/// One sample's report dispersions at one output-grid point.
struct GridSample {
  Eigen::VectorXd report_dx;
  Eigen::VectorXd report_dx_hat;
  Eigen::VectorXd report_de;
  bool operator==(const GridSample& other) const;  ///< exact (bitwise) equality, sizes included
};

/// The flight computer's covariances one sample had at the key times and grid points: summed
/// into the run's exact sums once the sample has completed (a failed sample adds nothing), never
/// stored per sample.
struct SampleCovariances {
  std::vector<Eigen::MatrixXd> key_P_hat;          ///< P̂ per key time
  std::vector<Eigen::MatrixXd> key_report_P_hat;   ///< R̂P̂R̂ᵀ per key time
  std::vector<Eigen::MatrixXd> grid_report_P_hat;  ///< R̂P̂R̂ᵀ per grid point
};

/// Everything kept of one sample.
struct SampleRecord {
  long index = 0;
  Eigen::VectorXd dx0;                    ///< applied initial dispersion x₀ ⊖ x̄₀
  Eigen::VectorXd de0;                    ///< applied initial knowledge error x̂₀ ⊖ m(x₀)
  std::vector<KeyTimeSample> key_times;   ///< per key-time occurrence, in timeline order
  std::vector<ManeuverSample> maneuvers;  ///< per maneuver occurrence, in timeline order
  std::vector<GridSample> grid;           ///< per output-grid point (may be dropped: see kept)
  Eigen::VectorXd counters;  ///< the system's counters at the end of the flight (counter_names)
  SampleCovariances covariances;  ///< transient: summed, then cleared (not compared or stored)
  /// Exact (bitwise) equality of everything but `covariances`, sizes included.
  bool operator==(const SampleRecord& other) const;
};

/// A sample whose flight failed: a non-finite state, or an exception from a model. It is
/// recorded and left out of the statistics; the run goes on (docs/montecarlo.md, "Failures").
struct SampleFailure {
  long index = 0;
  double t_s = 0.0;    ///< time on the scenario's clock at which the flight stopped [s]
  std::string reason;  ///< what happened, in words
  bool operator==(const SampleFailure&) const = default;
};

/// Binary encoding of records and failures (checkpoints).
void write_record(BinaryWriter& w, const SampleRecord& r);
SampleRecord read_record(BinaryReader& r);
void write_failure(BinaryWriter& w, const SampleFailure& f);
SampleFailure read_failure(BinaryReader& r);

}  // namespace lincov_mc::montecarlo
