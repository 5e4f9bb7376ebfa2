#include <lincov_mc/truth/aero.hpp>

namespace lincov_mc::truth {

template Vec3<double> relative_velocity_i<double>(const Vec3<double>&, const Vec3<double>&,
                                                  const AtmosphereModel&);
template Vec3<double> drag_force_i<double>(const Vec3<double>&, const Vec3<double>&,
                                           const AeroParams<double>&,
                                           const AtmosphereParams<double>&, const AeroModel&,
                                           const AtmosphereModel&);
template DragForceJacobians<double> drag_force_jacobians<double>(
    const Vec3<double>&, const Vec3<double>&, const AeroParams<double>&,
    const AtmosphereParams<double>&, const AeroModel&, const AtmosphereModel&);
template Vec3<double> center_of_pressure_b<double>(const AeroParams<double>&, const AeroModel&);
template Mat3N<double, 11> center_of_pressure_jacobian<double>(const AeroParams<double>&,
                                                               const AeroModel&);
template Vec3<double> aero_torque_b<double>(const Vec3<double>&, const Vec3<double>&,
                                            const Quat<double>&, const AeroParams<double>&,
                                            const AtmosphereParams<double>&, const AeroModel&,
                                            const AtmosphereModel&);
template AeroTorqueJacobians<double> aero_torque_jacobians<double>(
    const Vec3<double>&, const Vec3<double>&, const Quat<double>&, const AeroParams<double>&,
    const AtmosphereParams<double>&, const AeroModel&, const AtmosphereModel&);

}  // namespace lincov_mc::truth
