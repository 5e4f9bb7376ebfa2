# validation/: LinCov vs Monte Carlo comparison and reports.
lincov_mc_add_layer(validation
  SOURCES src/statistics.cpp src/comparison.cpp src/comparison_json.cpp src/report.cpp
          src/report_figures.cpp src/gnuplot.cpp src/campaign_report.cpp
  DEPS lincov_mc::montecarlo lincov_mc::lincov nlohmann_json::nlohmann_json Boost::boost)
