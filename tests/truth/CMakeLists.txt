# truth-model tests (see truth/): every hand-written Jacobian against Ceres autodiff, and physics.
lincov_mc_add_test(truth_models_test
  SOURCES
    dynamics_test.cpp
    aero_test.cpp
    actuators_sensors_test.cpp
    markov_test.cpp
    jacobian_checks_test.cpp
  DEPS
    lincov_mc::truth)

# translational 3-DOF truth models: hand-written Jacobians against autodiff.
lincov_mc_add_test(truth_translational_test
  SOURCES
    translational_test.cpp
  DEPS
    lincov_mc::truth)

# The assembled 6-DOF truth model: layout, Jacobians against autodiff, physics by integration.
lincov_mc_add_test(truth_rendezvous_test
  SOURCES
    rendezvous_truth_test.cpp
    rendezvous_physics_test.cpp
  DEPS
    lincov_mc::truth
    lincov_mc::systems)
