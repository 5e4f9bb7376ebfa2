#!/usr/bin/env bash
# Configures and builds lincov-mc (Release) into build/ with two jobs (the machines have 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build build -j2
