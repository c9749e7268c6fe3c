#!/bin/bash
# One shard of a sharded periodicity map per array task, on one GPU each (the GPU engine, f32).
#
#   sbatch scripts/slurm/map-array-gpu.sbatch
#   sbatch --array=3 scripts/slurm/map-array-gpu.sbatch   # task 3 again (resumes its tiles)
#
# Environment: as map-array.sbatch (MAGPEND, F, IM, SHARDS, RUNS, MAP_ARGS), and
#   ADAPTER  `--adapter` of the GPU to use (default: the best one the task sees; SLURM's
#            --gres=gpu:1 makes only the task's GPU visible)
# The shards of one job must all be computed with the same engine: merge refuses a mix of GPU and
# CPU shards (their records differ in the last bits).
#SBATCH --job-name=magpend-map-gpu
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
# shellcheck disable=SC2086 # MAP_ARGS is a list of flags
exec "${MAGPEND:-magpend}" map --f "${F:-0.2:10:4096}" --im "${IM:-0:5:4096}" ${MAP_ARGS:-} \
    --backend gpu "${adapter[@]}" \
    --shard "$SLURM_ARRAY_TASK_ID/$SHARDS" --out "${RUNS:-runs}/shard-$SLURM_ARRAY_TASK_ID" --quiet
