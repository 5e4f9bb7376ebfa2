#!/bin/bash
# After the shards (sbatch --dependency=afterok:ARRAY_JOB): merge them exactly, then compare the
# merged Monte Carlo with LinCov (docs/campaigns.md).
#   sbatch --dependency=afterok:JOB campaigns/slurm/merge.sbatch SCENARIO OUT
# writes OUT/merged (montecarlo.json, sums.bin, store.h5) and OUT/compare (report.html, ...).
#SBATCH --job-name=lincov-mc-merge
#SBATCH --ntasks=1
#SBATCH --time=00:30:00
#SBATCH --output=lincov-mc-merge-%j.out
set -euo pipefail
scenario=${1:?scenario} out=${2:?output folder}
lincov_mc=${LINCOV_MC:-build/app/lincov-mc}
"$lincov_mc" merge "$out"/shard-* --out "$out/merged"
status=0
"$lincov_mc" compare "$scenario" --montecarlo "$out/merged" --out "$out/compare" || status=$?
# 1 is a "disagree" verdict (the report says where); anything else is a failure.
[ "$status" -le 1 ] || exit "$status"
