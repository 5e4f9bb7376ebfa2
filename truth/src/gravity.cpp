#include <lincov_mc/truth/gravity.hpp>

namespace lincov_mc::truth {

template Vec3<double> gravity_gradient_torque_b<double>(const Vec3<double>&, const Quat<double>&,
                                                        const Eigen::Matrix3d&, double);
template GravityGradientTorqueJacobians<double> gravity_gradient_torque_jacobians<double>(
    const Vec3<double>&, const Quat<double>&, const Eigen::Matrix3d&, double);

}  // namespace lincov_mc::truth
