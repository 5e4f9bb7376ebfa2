// Every truth-model Jacobian against autodiff (see jacobian_checks.hpp). This is the one TU that
// instantiates the models with Jets outside the tests; keep it to one file (compile time).

#include "lincov_mc/truth/jacobian_checks.hpp"

#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "lincov_mc/truth/actuators.hpp"
#include "lincov_mc/truth/aero.hpp"
#include "lincov_mc/truth/atmosphere.hpp"
#include "lincov_mc/truth/check_points.hpp"
#include "lincov_mc/truth/error_models.hpp"
#include "lincov_mc/truth/gravity.hpp"
#include "lincov_mc/truth/rigid_body.hpp"
#include "lincov_mc/truth/sensors.hpp"

namespace lincov_mc::truth {
namespace {

using checks::Rng;
using core::StateLayout;
using core::VecX;

/// Results per "<model>.<jacobian>_<block>", kept in first-checked order.
class Collector {
 public:
  explicit Collector(const core::JacobianCheckOptions& options) : options_(options) {}

  template <typename F>
  void check(const std::string& name, F&& f, const StateLayout& in, const StateLayout& out,
             const Eigen::VectorXd& x, const Eigen::MatrixXd& j_hand) {
    accumulate_block_checks(results_, name, std::forward<F>(f), in, out, x, j_hand, options_);
  }

  std::vector<core::JacobianCheckResult> take() { return std::move(results_); }

 private:
  core::JacobianCheckOptions options_;
  std::vector<core::JacobianCheckResult> results_;
};

void check_error_models(Collector& c, int n, Rng rng) {
  StateLayout in;
  in.add_vector("x", 3).add_vector("f", 3).add_vector("eps", 3).add_vector("b", 3);
  StateLayout out;
  out.add_vector("y", 3);
  for (int k = 0; k < n; ++k) {
    Eigen::VectorXd x(12);
    // ε from 0 (Taylor branch) through 1e-5 (either side of the 1e-4 switch) to 1 rad.
    const double eps_mag = (k % 5 == 0) ? 0.0 : std::pow(10.0, rng.uniform(-6.0, 0.0));
    x << rng.box(10.0), rng.parameter(k, 0.01), eps_mag * rng.unit_vector(), rng.box(0.1);
    auto f = [](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(
          scale_misalign(Vec3<T>(xx.template segment<3>(0)), Vec3<T>(xx.template segment<3>(3)),
                         Vec3<T>(xx.template segment<3>(6)), Vec3<T>(xx.template segment<3>(9))));
    };
    const auto J = scale_misalign_jacobians(
        Eigen::Vector3d(x.segment<3>(0)), Eigen::Vector3d(x.segment<3>(3)),
        Eigen::Vector3d(x.segment<3>(6)), Eigen::Vector3d(x.segment<3>(9)));
    Eigen::MatrixXd J_hand(3, 12);
    J_hand << J.J_y_x, J.J_y_f, J.J_y_eps, J.J_y_b;
    c.check("error_models.J_scale_misalign", f, in, out, x, J_hand);
  }
}

void check_atmosphere(Collector& c, int n, Rng rng) {
  const AtmosphereModel atm;
  StateLayout in;
  in.add_vector("r", 3).add_vector("p_atm", 2);
  StateLayout out;
  out.add_vector("rho", 1);
  for (int k = 0; k < n; ++k) {
    Eigen::VectorXd x(5);
    x << rng.leo_position(), checks::random_p_atm(rng, k);
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      VecX<T> y(1);
      y(0) = atmosphere_density(Vec3<T>(xx.template head<3>()),
                                AtmosphereParams<T>::from_vector(xx.template segment<2>(3)), atm);
      return y;
    };
    const auto J = atmosphere_density_jacobians(
        Eigen::Vector3d(x.head<3>()), AtmosphereParams<double>::from_vector(x.segment<2>(3)), atm);
    Eigen::MatrixXd J_hand(1, 5);
    J_hand << J.J_rho_r, J.J_rho_patm;
    c.check("atmosphere.J_rho", f, in, out, x, J_hand);
  }
}

void check_drag_force(Collector& c, int n, Rng rng) {
  const AtmosphereModel atm;
  StateLayout in;
  in.add_vector("r", 3).add_vector("v", 3).add_vector("p_aero", 11).add_vector("p_atm", 2);
  StateLayout out;
  out.add_vector("F", 3);
  for (int k = 0; k < n; ++k) {
    const AeroModel aero = checks::random_aero_model(rng);
    const Eigen::Vector3d r = rng.leo_position();
    Eigen::VectorXd x(19);
    x << r, rng.leo_velocity(r), checks::random_p_aero(rng, k), checks::random_p_atm(rng, k);
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(
          drag_force_i(Vec3<T>(xx.template segment<3>(0)), Vec3<T>(xx.template segment<3>(3)),
                       AeroParams<T>::from_vector(xx.template segment<11>(6)),
                       AtmosphereParams<T>::from_vector(xx.template segment<2>(17)), aero, atm));
    };
    const auto J =
        drag_force_jacobians(Eigen::Vector3d(x.segment<3>(0)), Eigen::Vector3d(x.segment<3>(3)),
                             AeroParams<double>::from_vector(x.segment<11>(6)),
                             AtmosphereParams<double>::from_vector(x.segment<2>(17)), aero, atm);
    Eigen::MatrixXd J_hand(3, 19);
    J_hand << J.J_force_r, J.J_force_v, J.J_force_paero, J.J_force_patm;
    c.check("aero.J_force", f, in, out, x, J_hand);
  }
}

void check_center_of_pressure(Collector& c, int n, Rng rng) {
  StateLayout in;
  in.add_vector("p_aero", 11);
  StateLayout out;
  out.add_vector("R_cp", 3);
  for (int k = 0; k < n; ++k) {
    const AeroModel aero = checks::random_aero_model(rng);
    const Eigen::VectorXd x = checks::random_p_aero(rng, k);
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(center_of_pressure_b(AeroParams<T>::from_vector(xx), aero));
    };
    const Eigen::MatrixXd J_hand =
        center_of_pressure_jacobian(AeroParams<double>::from_vector(x), aero);
    c.check("aero.J_center_of_pressure", f, in, out, x, J_hand);
  }
}

void check_aero_torque(Collector& c, int n, Rng rng) {
  const AtmosphereModel atm;
  StateLayout in;
  in.add_vector("r", 3)
      .add_vector("v", 3)
      .add_attitude("theta")
      .add_vector("p_aero", 11)
      .add_vector("p_atm", 2);
  StateLayout out;
  out.add_vector("torque", 3);
  for (int k = 0; k < n; ++k) {
    const AeroModel aero = checks::random_aero_model(rng);
    const Eigen::Vector3d r = rng.leo_position();
    Eigen::VectorXd x(23);
    x << r, rng.leo_velocity(r), rng.quaternion(), checks::random_p_aero(rng, k),
        checks::random_p_atm(rng, k);
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(
          aero_torque_b(Vec3<T>(xx.template segment<3>(0)), Vec3<T>(xx.template segment<3>(3)),
                        Quat<T>(xx.template segment<4>(6)),
                        AeroParams<T>::from_vector(xx.template segment<11>(10)),
                        AtmosphereParams<T>::from_vector(xx.template segment<2>(21)), aero, atm));
    };
    const auto J = aero_torque_jacobians(
        Eigen::Vector3d(x.segment<3>(0)), Eigen::Vector3d(x.segment<3>(3)),
        Eigen::Vector4d(x.segment<4>(6)), AeroParams<double>::from_vector(x.segment<11>(10)),
        AtmosphereParams<double>::from_vector(x.segment<2>(21)), aero, atm);
    Eigen::MatrixXd J_hand(3, 22);
    J_hand << J.J_torque_r, J.J_torque_v, J.J_torque_theta, J.J_torque_paero, J.J_torque_patm;
    c.check("aero.J_torque", f, in, out, x, J_hand);
  }
}

void check_gravity(Collector& c, int n, Rng rng) {
  const GravityModel g;
  StateLayout in;
  in.add_vector("r", 3);
  StateLayout out;
  out.add_vector("a", 3);
  for (int k = 0; k < n; ++k) {
    Eigen::Vector3d r = rng.leo_position();
    if (k == 0) r = Eigen::Vector3d(0.0, 0.0, core::kEarthRadius + 400e3);  // over the pole
    if (k == 1) r = Eigen::Vector3d(core::kEarthRadius + 400e3, 0.0, 0.0);  // in the equator
    auto f = [&](const auto& x) {
      using T = typename std::decay_t<decltype(x)>::Scalar;
      return VecX<T>(gravity_accel_i(Vec3<T>(x.template head<3>()), g));
    };
    c.check("gravity.J_accel", f, in, out, r, gravity_accel_jacobian_r(r, g));
  }
}

void check_gravity_gradient_torque(Collector& c, int n, Rng rng) {
  StateLayout in;
  in.add_vector("r", 3).add_attitude("theta");
  StateLayout out;
  out.add_vector("torque", 3);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d d = rng.box(1.0);
    const Eigen::Vector3d off = rng.box(0.3);
    Eigen::Matrix3d inertia;  // positive definite, with products of inertia [kg m²]
    inertia << 1200.0 + 100.0 * d(0), 40.0 * off(0), 30.0 * off(1),  //
        40.0 * off(0), 1500.0 + 100.0 * d(1), 20.0 * off(2),         //
        30.0 * off(1), 20.0 * off(2), 900.0 + 100.0 * d(2);
    Eigen::VectorXd x(7);
    x << rng.leo_position(), rng.quaternion();
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(gravity_gradient_torque_b(
          Vec3<T>(xx.template head<3>()), Quat<T>(xx.template segment<4>(3)), inertia, kEarthMu));
    };
    const auto J = gravity_gradient_torque_jacobians(
        Eigen::Vector3d(x.head<3>()), Eigen::Vector4d(x.segment<4>(3)), inertia, kEarthMu);
    Eigen::MatrixXd J_hand(3, 6);
    J_hand << J.J_torque_r, J.J_torque_theta;
    c.check("gravity.J_gravity_gradient_torque", f, in, out, x, J_hand);
  }
}

void check_euler_rate(Collector& c, int n, Rng rng) {
  StateLayout in;
  in.add_vector("omega", 3).add_vector("torque", 3);
  StateLayout out;
  out.add_vector("omegadot", 3);
  for (int k = 0; k < n; ++k) {
    const Eigen::Matrix3d inertia = checks::random_inertia(rng);
    Eigen::VectorXd x(6);
    x << rng.body_rate(), rng.box(1e-2);
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(euler_rate_b(Vec3<T>(xx.template head<3>()), inertia,
                                  Vec3<T>(xx.template segment<3>(3))));
    };
    const auto J = euler_rate_jacobians(Eigen::Vector3d(x.head<3>()), inertia);
    Eigen::MatrixXd J_hand(3, 6);
    J_hand << J.J_omegadot_omega, J.J_omegadot_torque;
    c.check("rigid_body.J_euler_rate", f, in, out, x, J_hand);
  }
}

void check_attitude_step(Collector& c, int n, Rng rng) {
  StateLayout in;
  in.add_attitude("theta").add_vector("omega", 3);
  StateLayout out;
  out.add_attitude("theta");
  for (int k = 0; k < n; ++k) {
    // dt from 1e-6 s (Taylor branch of J) to 10 s (|ω| dt up to 1.7 rad).
    const double dt = rng.log_uniform(1e-6, 10.0);
    Eigen::VectorXd x(7);
    x << rng.quaternion(), rng.body_rate();
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(
          attitude_step(Quat<T>(xx.template head<4>()), Vec3<T>(xx.template segment<3>(4)), dt));
    };
    const auto J = attitude_step_jacobians(Eigen::Vector3d(x.segment<3>(4)), dt);
    Eigen::MatrixXd J_hand(3, 6);
    J_hand << J.J_theta_theta, J.J_theta_omega;
    c.check("rigid_body.J_attitude_step", f, in, out, x, J_hand);
  }
}

void check_wheel_torque(Collector& c, int n, Rng rng) {
  StateLayout in;
  in.add_vector("T_com", 3).add_vector("p_torque", 9);
  StateLayout out;
  out.add_vector("T_wheel", 3);
  for (int k = 0; k < n; ++k) {
    Eigen::VectorXd x(12);
    x << rng.box(1.0), checks::random_smb(rng, k, 0.01, 1e-3, 1e-3);
    auto f = [](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(wheel_torque_c(Vec3<T>(xx.template head<3>()),
                                    ScaleMisalignBias<T>::from_vector(xx.template segment<9>(3))));
    };
    const auto J = wheel_torque_jacobians(Eigen::Vector3d(x.head<3>()),
                                          ScaleMisalignBias<double>::from_vector(x.segment<9>(3)));
    Eigen::MatrixXd J_hand(3, 12);
    J_hand << J.J_torque_com, J.J_torque_p;
    c.check("actuators.J_wheel_torque", f, in, out, x, J_hand);
  }
}

void check_impulsive_dv(Collector& c, int n, Rng rng) {
  const StateLayout in = checks::dv_input_layout();
  StateLayout out;
  out.add_vector("dv_i", 3);
  for (int k = 0; k < n; ++k) {
    const Eigen::VectorXd x = checks::random_dv_point(rng, k);
    auto f = [](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(impulsive_dv_i(Vec3<T>(xx.template head<3>()),
                                    Quat<T>(xx.template segment<4>(3)),
                                    ScaleMisalignBias<T>::from_vector(xx.template segment<9>(7)),
                                    Vec3<T>(xx.template segment<3>(16))));
    };
    const auto J = impulsive_dv_jacobians(
        Eigen::Vector3d(x.head<3>()), Eigen::Vector4d(x.segment<4>(3)),
        ScaleMisalignBias<double>::from_vector(x.segment<9>(7)), Eigen::Vector3d(x.segment<3>(16)));
    Eigen::MatrixXd J_hand(3, 18);
    J_hand << J.J_dv_com, J.J_dv_theta, J.J_dv_p, J.J_dv_noise;
    c.check("actuators.J_impulsive_dv", f, in, out, x, J_hand);
  }
}

void check_gyro(Collector& c, int n, Rng rng) {
  StateLayout in;
  in.add_vector("omega", 3).add_vector("p_gyro", 9);
  StateLayout out;
  out.add_vector("omega_meas", 3);
  for (int k = 0; k < n; ++k) {
    Eigen::VectorXd x(12);
    x << rng.body_rate(), checks::random_smb(rng, k, 1e-3, 1e-3, 1e-5);
    auto f = [](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(gyro_rate_c(Vec3<T>(xx.template head<3>()),
                                 ScaleMisalignBias<T>::from_vector(xx.template segment<9>(3))));
    };
    const auto J = gyro_rate_jacobians(Eigen::Vector3d(x.head<3>()),
                                       ScaleMisalignBias<double>::from_vector(x.segment<9>(3)));
    Eigen::MatrixXd J_hand(3, 12);
    J_hand << J.J_meas_omega, J.J_meas_p;
    c.check("sensors.J_gyro", f, in, out, x, J_hand);
  }
}

void check_star_camera(Collector& c, int n, Rng rng) {
  StateLayout in;
  in.add_attitude("theta_c").add_vector("eps_sc", 3).add_vector("nu", 3);
  StateLayout out;
  out.add_attitude("theta_sc");
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector4d q_sc_c = rng.quaternion();
    Eigen::VectorXd x(10);
    x << rng.quaternion(), rng.parameter(k, 1e-3), rng.parameter(k + 1, 1e-4);
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(star_camera_quat(Quat<T>(xx.template head<4>()), q_sc_c,
                                      Vec3<T>(xx.template segment<3>(4)),
                                      Vec3<T>(xx.template segment<3>(7))));
    };
    const auto J =
        star_camera_jacobians(Eigen::Vector4d(x.head<4>()), q_sc_c,
                              Eigen::Vector3d(x.segment<3>(4)), Eigen::Vector3d(x.segment<3>(7)));
    Eigen::MatrixXd J_hand(3, 9);
    J_hand << J.J_meas_theta, J.J_meas_eps, J.J_meas_nu;
    c.check("sensors.J_star_camera", f, in, out, x, J_hand);
  }
}

template <typename T>
Vec3<T> los_model(const VecX<T>& xx, const OpticalCameraMount& mount) {
  return optical_line_of_sight(
      Vec3<T>(xx.template segment<3>(0)), Quat<T>(xx.template segment<4>(3)),
      Vec3<T>(xx.template segment<3>(7)), Quat<T>(xx.template segment<4>(10)),
      Vec3<T>(xx.template segment<3>(14)), Vec3<T>(xx.template segment<3>(17)), mount);
}

template <int Rows>
Eigen::MatrixXd stack(const OpticalCameraJacobians<double, Rows>& J) {
  Eigen::MatrixXd m(Rows, 18);
  m << J.J_meas_ro, J.J_meas_theta_o, J.J_meas_rc, J.J_meas_theta_c, J.J_meas_featr, J.J_meas_eps;
  return m;
}

void check_line_of_sight(Collector& c, int n, Rng rng) {
  const StateLayout in = checks::camera_input_layout();
  StateLayout out;
  out.add_vector("l", 3);
  for (int k = 0; k < n; ++k) {
    const checks::CameraPoint p = checks::random_camera_point(rng, k);
    const Eigen::VectorXd& x = p.x;
    auto f = [&](const auto& xx) {
      return VecX<typename std::decay_t<decltype(xx)>::Scalar>(los_model(xx, p.mount));
    };
    const auto J = optical_line_of_sight_jacobians(
        Eigen::Vector3d(x.segment<3>(0)), Eigen::Vector4d(x.segment<4>(3)),
        Eigen::Vector3d(x.segment<3>(7)), Eigen::Vector4d(x.segment<4>(10)),
        Eigen::Vector3d(x.segment<3>(14)), Eigen::Vector3d(x.segment<3>(17)), p.mount);
    c.check("sensors.J_line_of_sight", f, in, out, x, stack(J));
  }
}

void check_focal_plane(Collector& c, int n, Rng rng) {
  const StateLayout in = checks::camera_input_layout();
  StateLayout out;
  out.add_vector("z", 2);
  for (int k = 0; k < n; ++k) {
    const checks::CameraPoint p = checks::random_camera_point(rng, k);
    const Eigen::VectorXd& x = p.x;
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(focal_plane(los_model(xx, p.mount)));
    };
    const auto J = optical_camera_jacobians(
        Eigen::Vector3d(x.segment<3>(0)), Eigen::Vector4d(x.segment<4>(3)),
        Eigen::Vector3d(x.segment<3>(7)), Eigen::Vector4d(x.segment<4>(10)),
        Eigen::Vector3d(x.segment<3>(14)), Eigen::Vector3d(x.segment<3>(17)), p.mount);
    c.check("sensors.J_focal_plane", f, in, out, x, stack(J));
  }
}

}  // namespace

std::vector<core::JacobianCheckResult> check_truth_jacobians(
    int points, std::uint64_t seed, const core::JacobianCheckOptions& options) {
  if (points < 1) {
    throw std::invalid_argument("check_truth_jacobians: points is " + std::to_string(points) +
                                ", expected >= 1");
  }
  using Check = void (*)(Collector&, int, Rng);
  const Check models[] = {check_error_models,
                          check_atmosphere,
                          check_drag_force,
                          check_center_of_pressure,
                          check_aero_torque,
                          check_gravity,
                          check_gravity_gradient_torque,
                          check_euler_rate,
                          check_attitude_step,
                          check_wheel_torque,
                          check_impulsive_dv,
                          check_gyro,
                          check_star_camera,
                          check_line_of_sight,
                          check_focal_plane};
  Collector collector(options);
  std::uint64_t i = 0;
  for (const Check check : models) {
    check(collector, points, Rng(seed + i));
    ++i;
  }
  return collector.take();
}

}  // namespace lincov_mc::truth
