lincov_mc_add_test(lincov_test SOURCES lincov_test.cpp lincov_output_test.cpp lincov_checkpoint_test.cpp
                   DEPS lincov_mc::lincov)
