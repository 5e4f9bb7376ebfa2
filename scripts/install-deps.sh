#!/usr/bin/env bash
# Installs the Debian 12 packages lincov-mc builds with, when any is missing. Run as root.
# Nothing is fetched at configure or build time: these packages are everything the build needs.
set -euo pipefail
packages=(
  build-essential cmake git clang-format
  libeigen3-dev libboost-dev libtbb-dev libceres-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libfmt-dev libtomlplusplus-dev libcli11-dev librandom123-dev nlohmann-json3-dev
  libhdf5-dev libssl-dev python3 python3-numpy python3-h5py
  gnuplot-nox chromium time bc
  libopenmpi-dev openmpi-bin   # MPI (docs/campaigns.md): optional at build time, tested in CI
  slurm-wlm munge              # the Slurm batch scripts' test on a localhost Slurm
  clang-14 libclang-rt-14-dev   # the opt-in fuzzer (docs/hardening.md): clang 14 and libFuzzer
)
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
