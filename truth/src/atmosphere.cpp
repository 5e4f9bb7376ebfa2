#include <lincov_mc/truth/atmosphere.hpp>

namespace lincov_mc::truth {

template double atmosphere_density<double>(const Vec3<double>&, const AtmosphereParams<double>&,
                                           const AtmosphereModel&);
template AtmosphereJacobians<double> atmosphere_density_jacobians<double>(
    const Vec3<double>&, const AtmosphereParams<double>&, const AtmosphereModel&);

}  // namespace lincov_mc::truth
