// A lincov header that includes the other engine's header: the engines never see each other.
#include <lincov_mc/montecarlo/monte_carlo.hpp>
