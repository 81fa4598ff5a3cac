#!/usr/bin/env bash
# Builds a qdgrasp dataset on a Slurm cluster: plans it, submits one array of TASKS tasks with CPUS
# cores each, and a merge job that runs once every task has succeeded.
#
#   examples/slurm/submit.sh DATASET_DIR TASKS CPUS -- <qdgrasp dataset plan flags>
#   e.g. examples/slurm/submit.sh /shared/ycb_panda 64 4 -- --objects /shared/ycb --hands panda_2f \
#          --methods contact_explore --seeds 0 --budget 20000 --assets /shared/assets
#
# DATASET_DIR must be on a file system every node sees. QDGRASP names the program (default:
# qdgrasp on the PATH); sbatch passes the environment on. Prints the two job ids. Task logs go to
# DATASET_DIR/slurm/. A task that fails or is cancelled is submitted again on its own
# (dataset_array.sbatch says how); the merge step can be run again at any time.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
dir=${1:?dataset folder}
tasks=${2:?number of array tasks}
cpus=${3:?CPUs per task}
shift 3
[[ ${1:-} == -- ]] && shift
"${QDGRASP:-qdgrasp}" dataset --out "$dir" --plan-only "$@"
mkdir -p "$dir/slurm"
array=$(sbatch --parsable --array="0-$((tasks - 1))" --cpus-per-task="$cpus" --output="$dir/slurm/%A_%a.out" \
  "$here/dataset_array.sbatch" "$dir" "$tasks")
merge=$(sbatch --parsable --dependency="afterok:$array" --output="$dir/slurm/merge_%j.out" \
  "$here/merge.sbatch" "$dir")
echo "$array $merge"
