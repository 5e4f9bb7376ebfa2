#!/bin/bash
# Shard k of a job array: samples [k·N/S, (k+1)·N/S) of N, S = the array's size
# (docs/campaigns.md). No MPI: for schedulers and clusters without it.
#   sbatch --array=0-(S-1) campaigns/slurm/shards.sbatch SCENARIO SAMPLES SEED OUT
# writes OUT/shard-k; then merge.sbatch. A shard submitted again resumes.
#SBATCH --job-name=lincov-mc-shard
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output=lincov-mc-shard-%A_%a.out
set -euo pipefail
scenario=${1:?scenario} samples=${2:?samples} seed=${3:?seed} out=${4:?output folder}
lincov_mc=${LINCOV_MC:-build/app/lincov-mc}
k=${SLURM_ARRAY_TASK_ID:?not a job array} shards=${SLURM_ARRAY_TASK_COUNT:?}
first=$((k * samples / shards)) end=$(((k + 1) * samples / shards))
dir="$out/shard-$k"
where=(--out "$dir")
[ -d "$dir/.partial" ] && where=(--resume "$dir")
mkdir -p "$out"
"$lincov_mc" montecarlo "$scenario" --samples "$first:$end" --seed "$seed" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet "${where[@]}"
