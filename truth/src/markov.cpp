#include <lincov_mc/truth/markov.hpp>

namespace lincov_mc::truth {

template double markov_rate<double>(const double&, double);
template MarkovStep<double> markov_discrete<double>(const double&, double, double);

}  // namespace lincov_mc::truth
