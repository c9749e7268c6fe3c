#!/bin/bash
# Assembles the shards of map-array.sbatch (or map-array-gpu.sbatch) into the map's outputs, once
# every array task has succeeded:
#
#   jobid=$(sbatch --parsable scripts/slurm/map-array.sbatch)
#   sbatch --dependency=afterok:"$jobid" scripts/slurm/map-merge.sbatch
#
# Environment: MAGPEND (default magpend), RUNS (the shards' folder, default runs), OUT (the map's
# folder, default map-4096). Merge computes nothing: one CPU, a few minutes for 4096 x 4096.
#SBATCH --job-name=magpend-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=1:00:00
#SBATCH --output=slurm-%x-%j.out
set -euo pipefail
exec "${MAGPEND:-magpend}" merge "${RUNS:-runs}"/shard-* --out "${OUT:-map-4096}" --quiet
