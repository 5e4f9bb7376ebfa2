#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job. Until the Monte Carlo vs LinCov
# comparison lands, the main job checks the shipped scenarios and prints what they describe.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
for scenario in scenarios/example_a.toml scenarios/example_b.toml; do
  echo "== lincov-mc validate ${scenario}"
  build/app/lincov-mc validate "${scenario}"
done
