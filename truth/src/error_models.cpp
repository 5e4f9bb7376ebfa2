#include <lincov_mc/truth/error_models.hpp>

namespace lincov_mc::truth {

template Vec3<double> scale_misalign<double>(const Vec3<double>&, const Vec3<double>&,
                                             const Vec3<double>&, const Vec3<double>&);
template ScaleMisalignJacobians<double> scale_misalign_jacobians<double>(const Vec3<double>&,
                                                                         const Vec3<double>&,
                                                                         const Vec3<double>&,
                                                                         const Vec3<double>&);

}  // namespace lincov_mc::truth
