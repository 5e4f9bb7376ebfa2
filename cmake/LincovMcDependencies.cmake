# Every dependency is a Debian package (scripts/install-deps.sh installs them); nothing is
# fetched at configure or build time.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)            # Odeint and Math are header-only
find_package(TBB REQUIRED)
find_package(Threads REQUIRED)           # std::async in lincov/ (the plan's branches)
find_package(Ceres 2.1 REQUIRED)             # checks the version; ceres/jet.h is used header-only
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
include(FindRandom123)
find_package(OpenSSL REQUIRED)               # SHA-256 of scenario files and outputs (provenance)
enable_language(C)                            # FindHDF5 test-compiles a C program
find_package(HDF5 REQUIRED COMPONENTS C)   # the Monte Carlo sample store
