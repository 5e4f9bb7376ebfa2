# closed-loop system tests (see systems/): the translational 3-DOF system end to end, with both
# engines (tests may link any layer; the libraries keep the dependency rule).
lincov_mc_add_test(systems_translational_test
  SOURCES
    translational_system_test.cpp
    translational_scenario_test.cpp
  DEPS
    lincov_mc::systems
    lincov_mc::lincov
    lincov_mc::montecarlo
    lincov_mc::validation
  SLOW "TranslationalSystem.MonteCarlo*:TranslationalSystem.Compare*:TranslationalSystem.Coast*")

# the closed-loop 6-DOF rendezvous system (example_a.toml, example_b.toml): reference, Jacobians,
# short compares.
lincov_mc_add_test(systems_rendezvous_test
  SOURCES
    rendezvous_system_test.cpp
    example_b_test.cpp
  DEPS
    lincov_mc::systems
    lincov_mc::lincov
    lincov_mc::montecarlo
    lincov_mc::validation
  SLOW "RendezvousSystem.ShortCompare*:ExampleB.ShortProximityCompare*")

# The iterated EKF in both systems and engines: one iteration is the EKF, LinCov is the EKF's,
# short compares.
lincov_mc_add_test(systems_iekf_test
  SOURCES
    iekf_test.cpp
  DEPS
    lincov_mc::systems
    lincov_mc::lincov
    lincov_mc::montecarlo
    lincov_mc::validation
  SLOW "Iekf.Compare*")

# LinCov's structured propagation against the dense reference path on a short Example A span.
lincov_mc_add_test(systems_rendezvous_lincov_structure_test
  SOURCES
    rendezvous_lincov_structure_test.cpp
  DEPS
    lincov_mc::systems
    lincov_mc::lincov
  SLOW "*")

# The plan on example_a_paper.toml: the paper's selection and midcourse Δv (a few seconds).
lincov_mc_add_test(systems_example_a_paper_test
  SOURCES
    example_a_paper_test.cpp
  DEPS
    lincov_mc::systems
    lincov_mc::studies
  SLOW "*")

# The plan branched at the options' shared flight against full runs, on the short Example A.
lincov_mc_add_test(systems_rendezvous_plan_branch_test
  SOURCES
    rendezvous_plan_branch_test.cpp
  DEPS
    lincov_mc::systems
    lincov_mc::studies)

# Heap allocations in the Monte Carlo's step loop (Example A), counted by a replaced malloc: its
# own binary, since the replacement counts for every test in it.
lincov_mc_add_test(systems_step_allocation_test
  SOURCES
    step_allocation_test.cpp
  DEPS
    lincov_mc::systems
    lincov_mc::montecarlo)

# LinCov's second-order validity index: Hessians against the hand-written Jacobians, the
# Gaussian variance formula, the scaling with the error scale, the outputs.
lincov_mc_add_test(systems_validity_test
  SOURCES
    validity_test.cpp
  DEPS
    lincov_mc::systems
    lincov_mc::lincov)

# LinCov's error budget: closure on the translational system, Example A and Example B, each share
# against the LinCov of its source alone, and a budget that loses a source.
lincov_mc_add_test(systems_budget_test
  SOURCES
    budget_test.cpp
  DEPS
    lincov_mc::systems
    lincov_mc::lincov
  SLOW "Budget.*Example*")

# LinCov's covariance thread: the same bits as one thread on Example A, Example B's short run and
# a navigation map that changes.
lincov_mc_add_test(systems_lincov_lane_test
  SOURCES
    lincov_lane_test.cpp
  DEPS
    lincov_mc::systems
    lincov_mc::lincov)

# --error-scale from each system's table of error fields: every error key of the schema claimed,
# each claim what the key fills, scaling the options = scaling the file (bit-identical at K = 0.5).
lincov_mc_add_test(systems_error_scaling_test
  SOURCES
    error_scaling_test.cpp
  DEPS
    lincov_mc::systems
    lincov_mc::lincov)
