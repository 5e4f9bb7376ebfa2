# lincov/: augmented-covariance engine. Knows only core's closed-loop system interface.
lincov_mc_add_layer(lincov
  SOURCES
    src/lincov.cpp
    src/lincov_output.cpp
    src/validity.cpp
  DEPS
    lincov_mc::core fmt::fmt nlohmann_json::nlohmann_json Threads::Threads)
