# truth/: truth models (environment, dynamics, sensors, actuators). Depends on core only.
# Model functions are header templates (they run with double and with ceres::Jet); the .cpp files
# hold their explicit instantiations for double, declared `extern template` in the headers.
lincov_mc_add_layer(truth
  SOURCES
    src/error_models.cpp
    src/gravity.cpp
    src/atmosphere.cpp
    src/aero.cpp
    src/actuators.cpp
    src/sensors.cpp
    src/markov.cpp
    src/rigid_body.cpp
    src/translational.cpp
    src/jacobian_checks.cpp
    src/rendezvous_truth.cpp
    src/rendezvous_checks.cpp
  DEPS
    lincov_mc::core)
