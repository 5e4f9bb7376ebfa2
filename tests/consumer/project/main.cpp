// Uses lincov-mc's core through its installed package: rotations, CW and a scenario file.
#include <cmath>
#include <iostream>

#include "lincov_mc/core/cw.hpp"
#include "lincov_mc/core/rotation.hpp"
#include "lincov_mc/core/version.hpp"

int main() {
  using lincov_mc::core::Quat;
  const Eigen::Vector3d eps(0.1, -0.2, 0.3);
  const Quat<double> q = lincov_mc::core::rotvec_to_quat(eps);
  const Eigen::Vector3d back = lincov_mc::core::quat_to_rotvec(q);
  const Eigen::Matrix<double, 6, 6> phi = lincov_mc::core::cw_stm(0.0011, 600.0);
  const bool ok = (back - eps).norm() < 1e-12 && std::isfinite(phi.norm());
  std::cout << (ok ? "consumer ok" : "consumer FAILED") << " (lincov-mc " << lincov_mc::kVersion
            << ")\n";
  return ok ? 0 : 1;
}
