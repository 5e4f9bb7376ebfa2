#include <lincov_mc/truth/sensors.hpp>

namespace lincov_mc::truth {

template Vec3<double> gyro_rate_c<double>(const Vec3<double>&, const ScaleMisalignBias<double>&);
template GyroJacobians<double> gyro_rate_jacobians<double>(const Vec3<double>&,
                                                           const ScaleMisalignBias<double>&);
template Quat<double> star_camera_quat<double>(const Quat<double>&, const Eigen::Vector4d&,
                                               const Vec3<double>&, const Vec3<double>&);
template StarCameraJacobians<double> star_camera_jacobians<double>(const Quat<double>&,
                                                                   const Eigen::Vector4d&,
                                                                   const Vec3<double>&,
                                                                   const Vec3<double>&);
template Vec3<double> optical_line_of_sight<double>(const Vec3<double>&, const Quat<double>&,
                                                    const Vec3<double>&, const Quat<double>&,
                                                    const Vec3<double>&, const Vec3<double>&,
                                                    const OpticalCameraMount&);
template Vec2<double> focal_plane<double>(const Vec3<double>&);
template Eigen::Matrix<double, 2, 3> focal_plane_jacobian<double>(const Vec3<double>&);
template Vec2<double> optical_camera_measurement<double>(const Vec3<double>&, const Quat<double>&,
                                                         const Vec3<double>&, const Quat<double>&,
                                                         const Vec3<double>&, const Vec3<double>&,
                                                         const OpticalCameraMount&);
template OpticalCameraJacobians<double, 3> optical_line_of_sight_jacobians<double>(
    const Vec3<double>&, const Quat<double>&, const Vec3<double>&, const Quat<double>&,
    const Vec3<double>&, const Vec3<double>&, const OpticalCameraMount&);
template OpticalCameraJacobians<double, 2> optical_camera_jacobians<double>(
    const Vec3<double>&, const Quat<double>&, const Vec3<double>&, const Quat<double>&,
    const Vec3<double>&, const Vec3<double>&, const OpticalCameraMount&);

}  // namespace lincov_mc::truth
