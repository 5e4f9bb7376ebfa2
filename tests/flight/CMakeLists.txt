# flight-software model tests (see flight/): Jacobians against autodiff, closed forms.
lincov_mc_add_test(flight_translational_test
  SOURCES
    translational_nav_test.cpp
  DEPS
    lincov_mc::flight)

# 6-DOF rendezvous flight software: partials against autodiff, filter, guidance, control.
lincov_mc_add_test(flight_rendezvous_test
  SOURCES
    rendezvous_jacobians_test.cpp
    rendezvous_sim_test.cpp
    iterated_update_test.cpp
  DEPS
    lincov_mc::flight)
