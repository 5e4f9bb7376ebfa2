#include <lincov_mc/truth/actuators.hpp>

namespace lincov_mc::truth {

template Vec3<double> wheel_torque_c<double>(const Vec3<double>&, const ScaleMisalignBias<double>&);
template WheelTorqueJacobians<double> wheel_torque_jacobians<double>(
    const Vec3<double>&, const ScaleMisalignBias<double>&);
template Vec3<double> impulsive_dv_i<double>(const Vec3<double>&, const Quat<double>&,
                                             const ScaleMisalignBias<double>&, const Vec3<double>&);
template ImpulsiveDvJacobians<double> impulsive_dv_jacobians<double>(
    const Vec3<double>&, const Quat<double>&, const ScaleMisalignBias<double>&,
    const Vec3<double>&);

}  // namespace lincov_mc::truth
