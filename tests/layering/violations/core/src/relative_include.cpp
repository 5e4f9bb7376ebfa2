// A core source that reaches into truth/ by a relative path.
#include "../../truth/include/lincov_mc/truth/gravity.hpp"
