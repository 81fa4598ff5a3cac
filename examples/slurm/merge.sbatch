#!/usr/bin/env bash
# The merge step of a qdgrasp dataset, after its array (submit.sh: --dependency=afterok:<array>):
# the merged view grasps/<object>__<hand>.h5 + meshes/, and index.csv, from the complete jobs.
#SBATCH --job-name=qdgrasp-merge
#SBATCH --cpus-per-task=1
set -euo pipefail
dir=${1:?dataset folder}
"${QDGRASP:-qdgrasp}" dataset --merge --out "$dir"
exec "${QDGRASP:-qdgrasp}" dataset --status --out "$dir"
