// The section pieces both systems' schemas share (section_io.hpp).

#include "section_io.hpp"

#include <fmt/format.h>

#include "lincov_mc/core/units.hpp"

namespace lincov_mc::systems {

namespace {
constexpr std::string_view kTranslationalModelChoices[] = {"cw_downrange", "double_integrator"};
}  // namespace

std::string_view to_string(TranslationalDisturbanceModel model) {
  return kTranslationalModelChoices[static_cast<int>(model)];
}

namespace section_io {

using core::schema::in_file_unit;
using core::schema::KeySpec;
using core::schema::TableReader;
using units::sigma3_to_sigma;
namespace schema = core::schema;

namespace {
const KeySpec kThrusterKeys[] = {
    schema::Sigma("direction_sigma3_mrad", "mrad", schema::kMaxAngleSigma3_mrad),
    schema::Sigma("bias_sigma3_mm_per_s", "mm/s", 1e4),
    schema::Sigma("scale_factor_sigma3_ppm", "ppm", schema::kMaxPpm),
    schema::Sigma("noise_sigma3_mm_per_s", "mm/s", 1e4),
    schema::Tau("parameter_time_constant_s"),
};
}  // namespace

std::span<const std::string_view> translational_model_choices() {
  return kTranslationalModelChoices;
}

std::span<const KeySpec> thruster_keys() { return kThrusterKeys; }

Thrusters read_thrusters(const TableReader& t) {
  Thrusters th;
  th.direction_sigma_rad = schema::mrad_sigma(t, "direction_sigma3_mrad");
  th.bias_sigma_m_per_s =
      units::mm_per_s_to_m_per_s(sigma3_to_sigma(t.number("bias_sigma3_mm_per_s")));
  th.scale_factor_sigma = schema::ppm_sigma(t, "scale_factor_sigma3_ppm");
  th.noise_sigma_m_per_s =
      units::mm_per_s_to_m_per_s(sigma3_to_sigma(t.number("noise_sigma3_mm_per_s")));
  th.parameter_time_constant_s = t.number("parameter_time_constant_s");
  return th;
}

void describe_thrusters(std::string& out, const Thrusters& t) {
  const std::span<const KeySpec> k = kThrusterKeys;
  out += fmt::format(
      "  thrusters, impulsive Δv: direction {:g} mrad, bias {:g} mm/s, scale factor {:g} ppm, "
      "noise {:g} mm/s per burn; τ {}\n",
      in_file_unit(k, "direction_sigma3_mrad", t.direction_sigma_rad),
      in_file_unit(k, "bias_sigma3_mm_per_s", t.bias_sigma_m_per_s),
      in_file_unit(k, "scale_factor_sigma3_ppm", t.scale_factor_sigma),
      in_file_unit(k, "noise_sigma3_mm_per_s", t.noise_sigma_m_per_s),
      schema::tau_text(t.parameter_time_constant_s));
}

Disturbances read_disturbances(const TableReader& t, bool rotational) {
  Disturbances d;
  d.translational_model = schema::choice<TranslationalDisturbanceModel>(t, "translational_model",
                                                                        kTranslationalModelChoices);
  d.translational_downrange_sigma_m_per_rev =
      sigma3_to_sigma(t.number("translational_downrange_sigma3_m_per_rev"));
  d.rotational_sigma_rad_per_rev =
      rotational ? sigma3_to_sigma(t.number("rotational_sigma3_rad_per_rev")) : 0.0;
  return d;
}

void derive_translational_disturbance(const core::Orbit& o, Disturbances& d) {
  switch (d.translational_model) {
    case TranslationalDisturbanceModel::kCwDownrange:
      d.relative_accel_psd_m2_per_s3 = core::cw_downrange_accel_psd(
          d.translational_downrange_sigma_m_per_rev, o.mean_motion_rad_per_s);
      break;
    case TranslationalDisturbanceModel::kDoubleIntegrator:
      d.relative_accel_psd_m2_per_s3 = units::double_integrator_psd_from_sigma_per_rev(
          d.translational_downrange_sigma_m_per_rev, o.period_s);
      break;
  }
  d.vehicle_accel_psd_m2_per_s3 = 0.5 * d.relative_accel_psd_m2_per_s3;
}

void describe_initial_errors(std::string& out, const Errors& e, std::span<const KeySpec> keys) {
  const InitialDispersion& d = e.initial_dispersion;
  const InitialKnowledge& k = e.initial_knowledge;
  // Both tables give these rows in the same units: the dispersion's keys convert both.
  const auto row = [&](std::string_view label, std::string_view key, const Eigen::Vector3d& dv,
                       const Eigen::Vector3d& kv) {
    const double per_si = in_file_unit(keys, key, 1.0);
    out += fmt::format("  {:<38}{} | {}\n", label, schema::vec_text(dv, per_si),
                       schema::vec_text(kv, per_si));
  };
  out += "Initial errors (3σ; vectors per LVLH axis):      dispersion | knowledge\n";
  row("relative position [m]", "relative_position_sigma3_m", d.relative_position_sigma_m,
      k.relative_position_sigma_m);
  row("relative velocity [m/s]", "relative_velocity_sigma3_m_per_s",
      d.relative_velocity_sigma_m_per_s, k.relative_velocity_sigma_m_per_s);
  row("object inertial position [m]", "object_position_sigma3_m", d.object_position_sigma_m,
      k.object_position_sigma_m);
  row("object inertial velocity [m/s]", "object_velocity_sigma3_m_per_s",
      d.object_velocity_sigma_m_per_s, k.object_velocity_sigma_m_per_s);
}

void describe_translational_disturbance(std::string& out, const Disturbances& d,
                                        std::span<const KeySpec> keys) {
  out += fmt::format(
      "Disturbances (3σ): translational {:g} m/rev downrange, read as {} → relative "
      "acceleration PSD {:.4g} m²/s³ per axis, per vehicle (Eq. 59) {:.4g} m²/s³\n",
      in_file_unit(keys, "translational_downrange_sigma3_m_per_rev",
                   d.translational_downrange_sigma_m_per_rev),
      to_string(d.translational_model), d.relative_accel_psd_m2_per_s3,
      d.vehicle_accel_psd_m2_per_s3);
}

}  // namespace section_io

}  // namespace lincov_mc::systems
