#include <lincov_mc/truth/rigid_body.hpp>

namespace lincov_mc::truth {

template Vec3<double> euler_rate_b<double>(const Vec3<double>&, const Eigen::Matrix3d&,
                                           const Vec3<double>&);
template EulerRateJacobians<double> euler_rate_jacobians<double>(const Vec3<double>&,
                                                                 const Eigen::Matrix3d&);
template AttitudeErrorRateJacobians<double> attitude_error_rate_jacobians<double>(
    const Vec3<double>&);
template Quat<double> attitude_step<double>(const Quat<double>&, const Vec3<double>&, double);
template AttitudeStepJacobians<double> attitude_step_jacobians<double>(const Vec3<double>&, double);

}  // namespace lincov_mc::truth
