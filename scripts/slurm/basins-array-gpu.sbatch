#!/bin/bash
# One shard of a sharded basin picture per array task, on one GPU each (the GPU engine, f32).
#
#   sbatch scripts/slurm/basins-array-gpu.sbatch
#   sbatch --array=3 scripts/slurm/basins-array-gpu.sbatch   # task 3 again (resumes its tiles)
#
# Environment: as basins-array.sbatch (MAGPEND, THETA, OMEGA, F, IM, SHARDS, RUNS, BASINS_ARGS),
# and ADAPTER (`--adapter` of the GPU to use; default: the best one the task sees).
# Merge GPU shards with basins-merge-gpu.sbatch: the merge computes the probes and the metrics'
# instances with the shards' engine.
#SBATCH --job-name=magpend-basins-gpu
#SBATCH --array=0-3
#SBATCH --gres=gpu:1
#SBATCH --cpus-per-task=2
#SBATCH --time=4:00:00
#SBATCH --requeue
#SBATCH --output=slurm-%x-%A_%a.out
set -euo pipefail
SHARDS=${SHARDS:-4}
adapter=()
[[ -n "${ADAPTER:-}" ]] && adapter=(--adapter "$ADAPTER")
# shellcheck disable=SC2086 # BASINS_ARGS is a list of flags
exec "${MAGPEND:-magpend}" basins --theta "${THETA:--0.5:0.5:2048}" --omega "${OMEGA:--1:1:2048}" \
    --f "${F:-3.2}" --im "${IM:-0.17}" ${BASINS_ARGS:-} --backend gpu "${adapter[@]}" \
    --shard "$SLURM_ARRAY_TASK_ID/$SHARDS" --out "${RUNS:-runs-basins}/shard-$SLURM_ARRAY_TASK_ID" --quiet
