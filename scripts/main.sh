#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job: the Monte Carlo vs LinCov comparison
# on the default scenario (scenarios/translational.toml, N = 1000), written to out/compare/
# (--force: a run of this script replaces the previous one's outputs there).
# A "disagree" verdict (exit status 1) is a result, reported, not a failure of this script.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
status=0
build/app/lincov-mc compare scenarios/translational.toml --samples 1000 --seed 1 \
  --out out/compare --force || status=$?
if [ "$status" -gt 1 ]; then exit "$status"; fi
echo "main: report in out/compare/report.html (verdict exit status ${status})"
