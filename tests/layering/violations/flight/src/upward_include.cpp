// A flight source that includes a systems header: runs up the layer order.
#include "lincov_mc/flight/rendezvous_nav.hpp"
#include "lincov_mc/systems/rendezvous_system.hpp"
