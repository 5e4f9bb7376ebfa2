#!/bin/bash
# One Monte Carlo vs LinCov comparison across the job's tasks with MPI (docs/campaigns.md).
#   sbatch --ntasks=R campaigns/slurm/mpi.sbatch SCENARIO SAMPLES SEED OUT
# Submit it again with the same arguments after a time-out or a preemption: it resumes.
#SBATCH --job-name=lincov-mc-mpi
#SBATCH --ntasks=2
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output=lincov-mc-mpi-%j.out
set -euo pipefail
scenario=${1:?scenario} samples=${2:?samples} seed=${3:?seed} out=${4:?output folder}
lincov_mc=${LINCOV_MC:-build/app/lincov-mc}
where=(--out "$out")
[ -d "$out/.partial" ] && where=(--resume "$out")
# Open MPI's mpirun takes the ranks and nodes from the Slurm allocation. As root add
# --allow-run-as-root (or export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1).
mpirun ${MPIRUN_FLAGS:-} "$lincov_mc" compare "$scenario" --samples "$samples" --seed "$seed" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet "${where[@]}"
