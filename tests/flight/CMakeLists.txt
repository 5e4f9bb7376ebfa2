# flight-software model tests (see flight/): Jacobians against autodiff, closed forms.
lincov_mc_add_test(flight_translational_test
  SOURCES
    translational_nav_test.cpp
  DEPS
    lincov_mc::flight)
