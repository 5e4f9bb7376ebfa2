// Autodiff checks of the assembled rendezvous truth model (rendezvous_checks.hpp). The one TU that
// instantiates RendezvousTruth with Jets (compile time).

#include "lincov_mc/truth/rendezvous_checks.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace lincov_mc::truth {
namespace {

using core::JacobianCheckOptions;
using core::JacobianCheckResult;
using core::StateLayout;
using Eigen::MatrixXd;
using Eigen::VectorXd;

void add(std::vector<JacobianCheckResult>& results, const JacobianCheckResult& r) {
  auto it = std::find_if(results.begin(), results.end(),
                         [&](const JacobianCheckResult& x) { return x.function == r.function; });
  if (it == results.end()) {
    results.emplace_back();
    results.back().function = r.function;
    it = results.end() - 1;
  }
  core::accumulate(*it, r);
}

StateLayout additive(const std::string& name, int n) {
  StateLayout l;
  l.add_vector(name, n);
  return l;
}

std::string target_name(const RendezvousTruth& m, int k) {
  return m.options().features.empty() ? std::string("center") : m.options().features[k].name;
}

}  // namespace

RendezvousHandJacobians rendezvous_hand_jacobians(const RendezvousTruth& model,
                                                  const RendezvousCheckPoint& p) {
  RendezvousHandJacobians h;
  h.continuous = model.continuous_jacobians(p.x, p.torque_com_c);
  h.C_x = model.gyro_jacobian(p.x);
  h.H_star_camera = model.star_camera_jacobian(p.x);
  for (int k = 0; k < model.camera_targets(); ++k) {
    h.H_camera.push_back(model.optical_camera_jacobian(p.x, k));
  }
  h.impulse = model.impulse_jacobians(p.x, p.dv_com_c);
  return h;
}

void check_rendezvous_point(std::vector<JacobianCheckResult>& results, const RendezvousTruth& model,
                            const RendezvousCheckPoint& p, const RendezvousHandJacobians& hand,
                            const JacobianCheckOptions& options) {
  const StateLayout& L = model.layout();
  const int n_x = L.size();
  const int n = L.error_size();
  const int n_w = model.noise_layout().error_size();

  // Continuous rate: input (x, T_com, w), output the error rate (rendezvous_checks.hpp).
  {
    StateLayout in = L;
    in.append(additive("torque_com", 3), "u.").append(model.noise_layout(), "w.");
    VectorXd xin(n_x + 3 + n_w);
    xin << p.x, p.torque_com_c, VectorXd::Zero(n_w);
    const VectorXd tangent_bar =
        model.rate_tangent(p.x, p.torque_com_c, VectorXd(VectorXd::Zero(n_w)));
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      const VecX<T> x = xx.head(n_x);
      const VecX<T> tangent =
          model.rate_tangent(x, Vec3<T>(xx.template segment<3>(n_x)), VecX<T>(xx.tail(n_w)));
      return error_rate(L, x, tangent, p.x, tangent_bar);
    };
    const MatrixXd A = core::autodiff_jacobian(f, in, additive("xdot", n), xin);
    add(results,
        core::compare_jacobians("rendezvous.F_x", A.leftCols(n), hand.continuous.F_x, L, options));
    add(results, core::compare_jacobians("rendezvous.F_u", A.middleCols(n, 3), hand.continuous.F_u,
                                         options));
    add(results, core::compare_jacobians("rendezvous.G_w", A.rightCols(n_w), hand.continuous.G_w,
                                         model.noise_layout(), options));
  }
  // Gyro (Eq. 74).
  {
    auto f = [&](const auto& x) {
      using T = typename std::decay_t<decltype(x)>::Scalar;
      return VecX<T>(model.gyro(VecX<T>(x)));
    };
    add(results, core::check_jacobian("rendezvous.C_x", f, L, additive("omega_meas", 3), p.x,
                                      hand.C_x, options));
  }
  // Star camera (Eq. 76), attitude output.
  {
    StateLayout out;
    out.add_attitude("q_sc");
    auto f = [&](const auto& x) {
      using T = typename std::decay_t<decltype(x)>::Scalar;
      return VecX<T>(model.star_camera(VecX<T>(x)));
    };
    add(results, core::check_jacobian("rendezvous.H_star_camera", f, L, out, p.x,
                                      hand.H_star_camera, options));
  }
  // Optical camera, each target (Eqs. 78–79).
  for (int k = 0; k < model.camera_targets(); ++k) {
    auto f = [&](const auto& x) {
      using T = typename std::decay_t<decltype(x)>::Scalar;
      return VecX<T>(model.optical_camera(VecX<T>(x), k));
    };
    add(results, core::check_jacobian("rendezvous.H_camera_" + target_name(model, k), f, L,
                                      additive("z", 2), p.x, hand.H_camera[k], options));
  }
  // Impulse x ↦ x⁺ (Eqs. 57, 71): input (x, Δv_com, Δw), output x⁺ in L's error coordinates.
  {
    StateLayout in = L;
    in.append(additive("dv_com", 3), "u.").append(additive("dw", 3), "w.");
    VectorXd xin(n_x + 6);
    xin << p.x, p.dv_com_c, Eigen::Vector3d::Zero();
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return model.apply_impulse(VecX<T>(xx.head(n_x)), Vec3<T>(xx.template segment<3>(n_x)),
                                 Vec3<T>(xx.template segment<3>(n_x + 3)));
    };
    const MatrixXd A = core::autodiff_jacobian(f, in, L, xin);
    const MatrixXd I_plus_D = MatrixXd::Identity(n, n) + hand.impulse.D_x;
    add(results, core::compare_jacobians("rendezvous.D_x", A.leftCols(n), I_plus_D, L, options));
    add(results,
        core::compare_jacobians("rendezvous.D_du", A.middleCols(n, 3), hand.impulse.D_du, options));
    add(results,
        core::compare_jacobians("rendezvous.D_w", A.rightCols(3), hand.impulse.D_w, options));
  }
}

RendezvousCheckPoint random_rendezvous_point(const RendezvousTruth& model, checks::Rng& rng,
                                             int k) {
  const RendezvousOffsets& o = model.value_offsets();
  RendezvousCheckPoint p;
  p.x = model.layout().zero_value();
  const Eigen::Vector3d r_o = rng.leo_position();
  const Eigen::Vector4d q_o = rng.quaternion();
  const Eigen::Vector4d q_c = rng.quaternion();
  p.x.segment<3>(o.r_o) = r_o;
  p.x.segment<3>(o.v_o) = rng.leo_velocity(r_o);
  p.x.segment<4>(o.q_o) = q_o;
  p.x.segment<3>(o.w_o) = rng.body_rate();
  p.x.segment<4>(o.q_c) = q_c;
  p.x.segment<3>(o.w_c) = rng.body_rate();
  p.x.segment<3>(o.v_c) = p.x.segment<3>(o.v_o) + rng.box(1.0);
  const Eigen::VectorXd& sigma = model.parameter_sigma();
  for (int i = 0; i < model.parameter_count(); ++i) {
    const double s3 = sigma(i) > 0.0 ? 3.0 * sigma(i) : 1e-3;
    double v = 0.0;
    if (k % 4 == 3) v = rng.uniform(-0.3, 0.3);
    if (k % 4 == 1 || k % 4 == 2) v = s3 * rng.uniform(-1.0, 1.0);
    p.x(o.params + i) = v;
  }
  const RendezvousTruthOptions& m = model.options();
  const Eigen::Vector3d featr =
      m.features.empty()
          ? Eigen::Vector3d::Zero()
          : Eigen::Vector3d(m.features[0].position_object_m + p.x.segment<3>(o.features));
  p.x.segment<3>(o.r_c) = checks::chaser_position_seeing(
      rng, r_o, q_o, q_c, featr, Eigen::Vector3d(p.x.segment<3>(o.optrk)), m.camera);
  p.torque_com_c = rng.box(0.1);
  p.dv_com_c = rng.log_uniform(1e-3, 5.0) * rng.unit_vector();
  return p;
}

RendezvousTruthOptions random_rendezvous_options(checks::Rng& rng) {
  RendezvousTruthOptions o;
  auto tau = [&]() { return rng.uniform() < 0.3 ? kRandomConstant : rng.uniform(100.0, 1e4); };
  for (RendezvousVehicle* v : {&o.object, &o.chaser}) {
    v->mass_kg = rng.uniform(200.0, 5000.0);
    v->inertia_kg_m2 = checks::random_inertia(rng);
    v->aero = checks::random_aero_model(rng);
    v->accel_psd_m2_per_s3 = rng.uniform(0.0, 1e-9);
    v->torque_psd_n2_m2_s = rng.uniform(0.0, 1e-6) * Eigen::Matrix3d::Identity();
    const double t = tau();
    v->b_cd = {0.05, t};
    v->b_area = {0.03, t};
    v->f_cp = {0.07, t};
    v->eps_cp = {0.03, t};
    v->b_cp = {0.02, t};
  }
  o.atm_b_hs = {0.05, tau()};
  o.atm_b_rho0 = {0.2, tau()};
  const double t_gyro = tau();
  o.gyro_f = {1e-4, t_gyro};
  o.gyro_eps = {1e-4, t_gyro};
  o.gyro_b = {5e-6, t_gyro};
  o.starcam_eps = {3e-4, tau()};
  o.optrk_eps = {3e-4, tau()};
  const double t_torque = tau();
  o.torque_f = {3e-5, t_torque};
  o.torque_eps = {3e-4, t_torque};
  o.torque_b = {3e-5, t_torque};
  const double t_dv = tau();
  o.dv_f = {3e-4, t_dv};
  o.dv_eps = {3e-4, t_dv};
  o.dv_b = {3e-4, t_dv};
  o.q_starcam_c = rng.quaternion();
  o.starcam_noise_sigma_rad = 3e-4;
  o.camera.T_optrk_c = core::quat_to_dcm(Eigen::Vector4d(rng.quaternion()));
  o.camera.r_optrk_c = rng.uniform(0.5, 1.5) * rng.unit_vector();
  o.camera_noise_sigma_rad = 3e-4;
  o.features = {{"f1", rng.box(1.0)}, {"f2", rng.box(1.0)}};
  o.feature_knowledge_sigma_m = 3e-3;
  o.gyro_arw_psd_rad2_per_s = 2.8e-10;
  o.wheel_noise_psd_n2_m2_s = 1e-11;
  o.dv_noise_sigma_m_per_s = 3e-5;
  return o;
}

namespace {

/// Checks `points` points, the k-th of model_at(rng) (a fixed model, or a new random one).
template <typename ModelAt>
std::vector<JacobianCheckResult> check_points(int points, std::uint64_t seed,
                                              const JacobianCheckOptions& options,
                                              ModelAt&& model_at) {
  if (points < 1) {
    throw std::invalid_argument("check_rendezvous_truth_jacobians: points is " +
                                std::to_string(points) + ", expected >= 1");
  }
  checks::Rng rng(seed);
  std::vector<JacobianCheckResult> results;
  for (int k = 0; k < points; ++k) {
    const RendezvousTruth model = model_at(rng);
    const RendezvousCheckPoint p = random_rendezvous_point(model, rng, k);
    check_rendezvous_point(results, model, p, rendezvous_hand_jacobians(model, p), options);
  }
  return results;
}

}  // namespace

std::vector<JacobianCheckResult> check_rendezvous_truth_jacobians(
    const RendezvousTruth& model, int points, std::uint64_t seed,
    const JacobianCheckOptions& options) {
  return check_points(points, seed, options, [&](checks::Rng&) { return model; });
}

std::vector<JacobianCheckResult> check_rendezvous_truth_jacobians(
    int points, std::uint64_t seed, const JacobianCheckOptions& options) {
  return check_points(points, seed, options, [](checks::Rng& rng) {
    return RendezvousTruth(random_rendezvous_options(rng));
  });
}

}  // namespace lincov_mc::truth
