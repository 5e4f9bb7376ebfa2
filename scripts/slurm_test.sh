#!/usr/bin/env bash
# The test of docs/campaigns.md's Slurm batch scripts (ctest slurm_batch_scripts, label slurm):
# a single-node Slurm on localhost (scripts/slurm_localhost.sh), then
#   1. campaigns/slurm/mpi.sbatch with 2 tasks (mpirun inside the allocation), and
#   2. campaigns/slurm/shards.sbatch as a 3-task array, then merge.sbatch after it,
# each checked against one process: the same sums.bin bytes, a comparison written.
# Exit 77 (skipped) when Slurm, munge or mpirun is not installed, or not run as root.
#   scripts/slurm_test.sh BUILD/app/lincov-mc
set -euo pipefail
cd "$(dirname "$0")/.."
exe=$(realpath "${1:?lincov-mc executable}")
for tool in slurmctld slurmd munged sbatch mpirun; do
  command -v "$tool" >/dev/null || { echo "slurm_test: $tool not installed: skipped"; exit 77; }
done
[ "$(id -u)" -eq 0 ] || { echo "slurm_test: needs root (SlurmUser=root): skipped"; exit 77; }
work=$(mktemp -d /tmp/lincov_mc_slurm.XXXXXX)
trap 'scripts/slurm_localhost.sh stop "$work/slurm"; rm -rf "$work"' EXIT
eval "$(scripts/slurm_localhost.sh start "$work/slurm")"
export SLURM_CONF LINCOV_MC="$exe" MPIRUN_FLAGS="--allow-run-as-root"
scenario=scenarios/translational.toml samples=45 seed=4

"$exe" montecarlo "$scenario" --samples "$samples" --seed "$seed" --quiet --out "$work/single" >/dev/null

sbatch --wait --quiet --chdir="$PWD" --ntasks=2 -o "$work/mpi.out" \
  campaigns/slurm/mpi.sbatch "$scenario" "$samples" "$seed" "$work/mpi"
array=$(sbatch --parsable --chdir="$PWD" --array=0-2 -o "$work/shard-%a.out" \
  campaigns/slurm/shards.sbatch "$scenario" "$samples" "$seed" "$work/shards")
sbatch --wait --quiet --chdir="$PWD" --dependency="afterok:$array" -o "$work/merge.out" \
  campaigns/slurm/merge.sbatch "$scenario" "$work/shards"

fail=0
check() {  # what, condition
  if eval "$2"; then echo "slurm_test: $1: ok"; else echo "slurm_test: $1: FAILED"; fail=1; fi
}
check "MPI job ran on 2 ranks" \
  "grep -q '\"mpi_ranks\": 2' '$work/mpi/montecarlo.json'"
check "MPI job's sums.bin equals one process's" "cmp -s '$work/single/sums.bin' '$work/mpi/sums.bin'"
check "MPI job wrote its comparison" "[ -f '$work/mpi/comparison.json' ]"
check "3 shards merged equal one process's sums.bin" \
  "cmp -s '$work/single/sums.bin' '$work/shards/merged/sums.bin'"
check "compare --montecarlo of the merged shards" "[ -f '$work/shards/compare/comparison.json' ]"
if [ "$fail" -ne 0 ]; then
  tail -n 20 "$work"/*.out "$work/slurm"/*.log
fi
exit "$fail"
