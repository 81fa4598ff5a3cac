#!/usr/bin/env bash
# One array task of a qdgrasp dataset: the jobs of shard $SLURM_ARRAY_TASK_ID of TASKS.
#   sbatch --array=0-$((TASKS-1)) --cpus-per-task=C dataset_array.sbatch DATASET_DIR TASKS
# (submit.sh does it). The task resumes whatever its shard holds: complete jobs are checked and
# skipped, an interrupted job continues from its checkpoint, so a cancelled, preempted or failed
# task is simply submitted again: sbatch --array=K dataset_array.sbatch DATASET_DIR TASKS.
# TASKS is passed, not read from $SLURM_ARRAY_TASK_COUNT, which is 1 for such a resubmission.
#SBATCH --job-name=qdgrasp-dataset
#SBATCH --cpus-per-task=2
set -euo pipefail
dir=${1:?dataset folder}
tasks=${2:?number of array tasks}
# Threads per task = the CPUs Slurm gave it; results do not depend on the thread count.
exec "${QDGRASP:-qdgrasp}" dataset --out "$dir" --resume --shard "$SLURM_ARRAY_TASK_ID/$tasks" \
  --threads "${SLURM_CPUS_PER_TASK:-1}"
