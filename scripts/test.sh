#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test. This is README's test command and
# what .ci/run calls. Then the AddressSanitizer + UndefinedBehaviorSanitizer subset (the tests
# labelled `sanitize`, in build-asan/): docs/hardening.md.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh --tests
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j2
# The sanitizer tree is also the build without MPI (LINCOV_MC_MPI=OFF): it configures without
# MPI and compiles the one file that differs (app/mpi_run.cpp), docs/campaigns.md.
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLINCOV_MC_SANITIZE=ON \
  -DLINCOV_MC_BUILD_BENCH=OFF -DLINCOV_MC_MPI=OFF -DLINCOV_MC_PYTHON=OFF >/dev/null
cmake --build build-asan -j2 --target core_scenario_test fuzz_corpus_test
make -C build-asan/app --no-print-directory mpi_run.cpp.o
ctest --test-dir build-asan -L sanitize --output-on-failure --no-tests=error -j2
