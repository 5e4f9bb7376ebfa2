#include <lincov_mc/truth/gravity.hpp>

namespace lincov_mc::truth {

template double gravity_potential<double>(const Vec3<double>&, const GravityModel&);
template Vec3<double> gravity_accel_i<double>(const Vec3<double>&, const GravityModel&);
template Mat3<double> gravity_accel_jacobian_r<double>(const Vec3<double>&, const GravityModel&);
template Vec3<double> gravity_gradient_torque_b<double>(const Vec3<double>&, const Quat<double>&,
                                                        const Eigen::Matrix3d&, double);
template GravityGradientTorqueJacobians<double> gravity_gradient_torque_jacobians<double>(
    const Vec3<double>&, const Quat<double>&, const Eigen::Matrix3d&, double);

}  // namespace lincov_mc::truth
