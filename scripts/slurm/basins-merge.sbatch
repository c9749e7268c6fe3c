#!/bin/bash
# Assembles the shards of basins-array.sbatch into the basin picture once every array task has
# succeeded, and computes what needs the whole grid on the CPU engine (all the job's cores): the
# probes and the uncertainty exponent's instances (about 15% of the grid's cells by default; set
# --alpha-samples in BASINS_ARGS of the array for fewer, or --metrics-only for no images).
#
#   jobid=$(sbatch --parsable scripts/slurm/basins-array.sbatch)
#   sbatch --dependency=afterok:"$jobid" scripts/slurm/basins-merge.sbatch
#
# Environment: MAGPEND (default magpend), RUNS (the shards' folder, default runs-basins), OUT (the
# picture's folder, default basins-2048).
#SBATCH --job-name=magpend-basins-merge
#SBATCH --cpus-per-task=16
#SBATCH --time=4:00:00
#SBATCH --output=slurm-%x-%j.out
set -euo pipefail
exec "${MAGPEND:-magpend}" merge "${RUNS:-runs-basins}"/shard-* --out "${OUT:-basins-2048}" --quiet
