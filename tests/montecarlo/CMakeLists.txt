lincov_mc_add_test(montecarlo_test
  SOURCES random_streams_test.cpp monte_carlo_test.cpp streaming_test.cpp consistency_test.cpp
  DEPS lincov_mc::montecarlo)
