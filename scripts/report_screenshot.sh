#!/usr/bin/env bash
# Regenerates docs/report.png, the screenshot README.md shows: the top of the report that
# `compare` writes for the default scenario (scenarios/translational.toml, N = 1000, seed 1),
# rendered by headless Chromium at 1400 px wide. Needs a build (scripts/build.sh) and chromium.
# A "disagree" verdict (exit status 1) is a result, not a failure of this script.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/report-screenshot}
status=0
build/app/lincov-mc compare scenarios/translational.toml --samples 1000 --seed 1 --threads 2 \
  --quiet --out "$out" >/dev/null || status=$?
if [ "$status" -gt 1 ]; then exit "$status"; fi
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --user-data-dir="$profile" \
  --window-size=1400,1900 --screenshot="$PWD/docs/report.png" \
  "file://$(realpath "$out")/report.html" >/dev/null 2>&1
echo "report_screenshot: wrote docs/report.png from $out/report.html"
