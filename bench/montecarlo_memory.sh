#!/usr/bin/env bash
# Peak resident memory of `lincov-mc montecarlo` against the sample count (issue: flat in N).
# Usage: bench/montecarlo_memory.sh SCENARIO "N1 N2 ..." [STORE] [THREADS]
#   e.g. bench/montecarlo_memory.sh scenarios/example_a.toml "100 10000" keytimes 2
# Prints, per N: wall time, peak RSS (GNU time's "Maximum resident set size"), and the sizes of
# montecarlo.json, sums.bin and store.h5; then the RSS of each N against the first.
set -euo pipefail
cd "$(dirname "$0")/.."
scenario=${1:?scenario}
counts=${2:?sample counts}
store=${3:-keytimes}
threads=${4:-2}
exe=build/app/lincov-mc
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
first_rss=""
for n in $counts; do
  out="$work/mc_$n"
  /usr/bin/time -f "%e %M" -o "$work/time_$n" \
    "$exe" montecarlo "$scenario" --samples "$n" --seed 1 --threads "$threads" --store "$store" \
    --quiet --out "$out" >/dev/null
  read -r wall rss_kb <"$work/time_$n"
  size() { if [ -f "$1" ]; then stat -c %s "$1"; else echo 0; fi; }
  printf 'N %6s  wall %8.1f s  peak RSS %8.1f MiB  montecarlo.json %9s B  sums.bin %9s B  store.h5 %11s B (%s B/sample)\n' \
    "$n" "$wall" "$(echo "$rss_kb / 1024" | bc -l)" "$(size "$out/montecarlo.json")" \
    "$(size "$out/sums.bin")" "$(size "$out/store.h5")" "$(( $(size "$out/store.h5") / n ))"
  if [ -z "$first_rss" ]; then first_rss=$rss_kb; fi
  printf '          peak RSS / first: %.3f\n' "$(echo "$rss_kb / $first_rss" | bc -l)"
done
