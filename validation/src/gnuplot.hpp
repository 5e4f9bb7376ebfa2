#pragma once

// The gnuplot runner's declarations now live in the public header (studies/ draws the sweep's
// figures with it); this name stays for validation/'s own sources.

#include "lincov_mc/validation/gnuplot.hpp"
