lincov_mc_add_test(validation_test
  SOURCES statistics_test.cpp comparison_test.cpp report_test.cpp report_browser_test.cpp
  DEPS lincov_mc::validation
  SLOW "ReportInBrowser.*:HtmlReport.*:LincovReport.*")
