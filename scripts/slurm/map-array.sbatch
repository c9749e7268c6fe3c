#!/bin/bash
# One shard of a sharded periodicity map per array task, on the CPU engine.
#
#   sbatch scripts/slurm/map-array.sbatch                 # 16 tasks: shards 0..15 of 16
#   sbatch --array=3 scripts/slurm/map-array.sbatch       # task 3 again (resumes its tiles)
#
# Environment (sbatch passes the submitter's environment; set a variable to change it):
#   MAGPEND  the binary (default: magpend on PATH)
#   F, IM    the axes MIN:MAX:N (default: the paper's plane at 4096 x 4096)
#   SHARDS   shards of the job; must match --array=0-(SHARDS-1) (default 16)
#   RUNS     folder of the shards' run directories (default runs)
#   MAP_ARGS further `magpend map` flags, the same in every task (e.g. "--model fitted")
# A task that is cancelled, pre-empted or killed is re-run with the same command (requeued by
# SLURM, or `sbatch --array=I` of this file): it resumes its shard from the tiles it saved.
#SBATCH --job-name=magpend-map
#SBATCH --array=0-15
#SBATCH --cpus-per-task=16
#SBATCH --time=12:00:00
#SBATCH --requeue
#SBATCH --output=slurm-%x-%A_%a.out
set -euo pipefail
SHARDS=${SHARDS:-16}
# shellcheck disable=SC2086 # MAP_ARGS is a list of flags
exec "${MAGPEND:-magpend}" map --f "${F:-0.2:10:4096}" --im "${IM:-0:5:4096}" ${MAP_ARGS:-} \
    --threads "$SLURM_CPUS_PER_TASK" \
    --shard "$SLURM_ARRAY_TASK_ID/$SHARDS" --out "${RUNS:-runs}/shard-$SLURM_ARRAY_TASK_ID" --quiet
