#!/bin/bash
# Submit a pagoda job to Slurm:   sbatch slurm/pagoda.sbatch jobs/eb_position_sweep.cfg [pagoda options]
# One MPI rank per task, OpenMP threads per rank from --cpus-per-task.
# Not yet exercised on a real Slurm; checkpointing, resume and array-split sweeps come with
# the cluster issue. This template
# runs one job in one allocation.
#SBATCH --job-name=pagoda
#SBATCH --ntasks=2
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=results/%x-%j.log
set -euo pipefail
job=${1:?usage: sbatch slurm/pagoda.sbatch JOB.cfg [pagoda run options]}
shift
export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
mkdir -p results
# OpenMPI's mpirun reads the Slurm allocation: one rank per task
mpirun build/pagoda run "$job" "$@"
