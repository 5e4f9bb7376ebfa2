#!/usr/bin/env bash
# Installs the Debian 12 packages lincov-mc builds and runs with, when any is missing. Run as
# root. Nothing is fetched at configure or build time: these packages are everything the build
# needs. `--tests` adds what only the tests and developer tools use (headless Chromium for the
# report check, pytest and Jupyter's nbconvert for the Python module's tests and notebook, clang
# for the opt-in fuzzer): scripts/test.sh passes it, scripts/main.sh does not.
set -euo pipefail
packages=(
  build-essential cmake git clang-format
  libeigen3-dev libboost-dev libtbb-dev libceres-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libfmt-dev libtomlplusplus-dev libcli11-dev librandom123-dev nlohmann-json3-dev
  libhdf5-dev libssl-dev python3 python3-numpy python3-h5py
  pybind11-dev python3-dev       # the Python module (docs/python.md)
  libopenmpi-dev openmpi-bin     # MPI (docs/campaigns.md): optional at build time, tested in CI
  gnuplot-nox time bc
)
test_packages=(
  chromium                       # report.html checked in headless Chromium (docs/report.md)
  python3-pytest                 # the Python module's tests
  python3-nbconvert python3-ipykernel python3-matplotlib   # examples/example_a.ipynb
  clang-14 libclang-rt-14-dev    # the opt-in fuzzer (docs/hardening.md): clang 14 and libFuzzer
  slurm-wlm munge                # the Slurm batch scripts' test on a localhost Slurm
)
for arg in "$@"; do
  case "$arg" in
    --tests) packages+=("${test_packages[@]}") ;;
    *) echo "install-deps: unknown option '$arg' (expected --tests)" >&2; exit 2 ;;
  esac
done
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
