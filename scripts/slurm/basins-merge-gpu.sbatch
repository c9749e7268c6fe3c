#!/bin/bash
# Assembles the shards of basins-array-gpu.sbatch into the basin picture once every array task has
# succeeded, computing the probes and the uncertainty exponent's instances on one GPU (the shards'
# engine, so that the picture is the one an unsharded GPU run gives).
#
#   jobid=$(sbatch --parsable scripts/slurm/basins-array-gpu.sbatch)
#   sbatch --dependency=afterok:"$jobid" scripts/slurm/basins-merge-gpu.sbatch
#
# Environment: MAGPEND (default magpend), RUNS (default runs-basins), OUT (default basins-2048).
#SBATCH --job-name=magpend-basins-merge-gpu
#SBATCH --gres=gpu:1
#SBATCH --cpus-per-task=2
#SBATCH --time=2:00:00
#SBATCH --output=slurm-%x-%j.out
set -euo pipefail
exec "${MAGPEND:-magpend}" merge "${RUNS:-runs-basins}"/shard-* --out "${OUT:-basins-2048}" --quiet
