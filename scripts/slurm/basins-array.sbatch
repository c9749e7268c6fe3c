#!/bin/bash
# One shard of a sharded basin picture per array task, on the CPU engine: the grid cells of
# tiles I, I+N, ... (the probes and the basin metrics are computed by basins-merge.sbatch).
#
#   sbatch scripts/slurm/basins-array.sbatch
#   sbatch --array=3 scripts/slurm/basins-array.sbatch   # task 3 again (resumes its tiles)
#
# Environment (sbatch passes the submitter's environment; set a variable to change it):
#   MAGPEND      the binary (default: magpend on PATH)
#   THETA, OMEGA the grid's axes MIN:MAX:N (default: Fig 20b's box at 2048 x 2048)
#   F, IM        the drive: frequency (Hz) and amplitude (A) (default 3.2, 0.17)
#   SHARDS       shards of the job; must match --array=0-(SHARDS-1) (default 8)
#   RUNS         folder of the shards' run directories (default runs-basins)
#   BASINS_ARGS  further `magpend basins` flags, the same in every task and in the merge's job
#                (e.g. "--probe=-0.3,0.5 --alpha-samples 2000")
# A task that is cancelled, pre-empted or killed is re-run with the same command (requeued by
# SLURM, or `sbatch --array=I` of this file): it resumes its shard from the tiles it saved.
#SBATCH --job-name=magpend-basins
#SBATCH --array=0-7
#SBATCH --cpus-per-task=16
#SBATCH --time=12:00:00
#SBATCH --requeue
#SBATCH --output=slurm-%x-%A_%a.out
set -euo pipefail
SHARDS=${SHARDS:-8}
# shellcheck disable=SC2086 # BASINS_ARGS is a list of flags
exec "${MAGPEND:-magpend}" basins --theta "${THETA:--0.5:0.5:2048}" --omega "${OMEGA:--1:1:2048}" \
    --f "${F:-3.2}" --im "${IM:-0.17}" ${BASINS_ARGS:-} --threads "$SLURM_CPUS_PER_TASK" \
    --shard "$SLURM_ARRAY_TASK_ID/$SHARDS" --out "${RUNS:-runs-basins}/shard-$SLURM_ARRAY_TASK_ID" --quiet
