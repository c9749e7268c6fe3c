#!/usr/bin/env bash
# The cluster guide (docs/guide/how-to/clusters.md) on a real SLURM: a one-node SLURM on localhost
# (munged, slurmctld, slurmd; 2 CPUs and one GPU for the scheduler) runs the templates in
# scripts/slurm/ as the guide says, only the sizes reduced through their variables and sbatch's
# own flags:
#  1. map-array.sbatch as a 4-task job array and map-merge.sbatch after it with
#     --dependency=afterok: the merged map must equal an unsharded run byte for byte;
#  2. pre-emption: a second array in which one task is cancelled (scancel: SIGTERM, the tile in
#     flight finished) and another killed (scancel --batch --signal=KILL) while they compute; both
#     are resubmitted (sbatch --array=I), and a third is requeued (scontrol requeue); all must
#     resume from the tiles they saved (those files are not written again), and the merge must
#     again equal the unsharded map byte for byte;
#  3. basins-array.sbatch (2 tasks) and basins-merge.sbatch: the merged picture (the merge computes
#     the probes and the metrics) equals an unsharded `basins` run byte for byte;
#  4. the GPU templates (--gres=gpu:1, --backend gpu) for maps and basins, where a GPU adapter
#     opens (Mesa's lavapipe in CI), against unsharded GPU runs.
# `--estimate` of the map's and the basins' job is printed before they are submitted.
#
# Usage: scripts/slurm-check.sh            (as root: it installs slurm-wlm and munge if missing)
# Environment: MAGPEND (binary, default target/release/magpend, built if missing),
#   KEEP=1 (keep the work folder), SLURM_CHECK_TIMEOUT (seconds each wait may take, default 300).
# Skipped, with the reason printed and status 0, only where slurm-wlm cannot be installed.
# The daemons it starts are stopped by their pids when it ends, however it ends.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
started=$(date +%s)
limit=${SLURM_CHECK_TIMEOUT:-300}
say() { echo "slurm-check: $* ($(($(date +%s) - started)) s)"; }
fail() {
    say "FAILED: $*"
    exit 1
}

# --- slurm-wlm and munge ----------------------------------------------------------------------
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
    if [[ $(id -u) -ne 0 ]] || ! command -v apt-get >/dev/null; then
        say "skipped: slurm-wlm and munge are not installed and cannot be (needs root and apt-get)"
        exit 0
    fi
    export DEBIAN_FRONTEND=noninteractive
    if ! { apt-get update -qq && apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null; }; then
        say "skipped: apt-get could not install slurm-wlm and munge"
        exit 0
    fi
fi
bin=${MAGPEND:-$here/target/release/magpend}
if [[ ! -x $bin ]]; then
    (cd "$here" && cargo build --release --quiet --bin magpend)
fi
bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")

# --- a one-node cluster on localhost -------------------------------------------------------------
work=$(mktemp -d /tmp/magpend-slurm.XXXXXX)
chmod 755 "$work"
pidfiles=("$work/slurmd.pid" "$work/slurmctld.pid" "$work/munged.pid")
stop() {
    local rc=$?
    set +e
    # Jobs first (nothing must keep running), then the daemons, each by the pid it wrote.
    [[ -n ${SLURM_CONF:-} && -f $work/slurmctld.pid ]] && timeout 10 scancel --full --quiet --user=root >/dev/null 2>&1
    local f p
    for f in "${pidfiles[@]}"; do
        [[ -f $f ]] || continue
        p=$(cat "$f")
        [[ $p =~ ^[0-9]+$ ]] || continue
        kill "$p" 2>/dev/null
        for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
        kill -0 "$p" 2>/dev/null && kill -9 "$p" 2>/dev/null
    done
    if ((rc != 0)); then
        for log in "$work"/slurmctld.log "$work"/slurmd.log "$work"/jobs/slurm-*.out; do
            [[ -f $log ]] && { echo "--- $log (last lines)"; tail -n 15 "$log"; }
        done
    fi
    if [[ ${KEEP:-0} == 1 ]]; then echo "slurm-check: kept $work"; else rm -rf "$work"; fi
    exit "$rc"
}
trap stop EXIT
trap 'exit 130' INT TERM

# munge: a fresh key, its own socket (the system's munged, if any, is left alone).
install -d -m 700 "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
munged --force --key-file="$work/munge/munge.key" --socket="$work/munge/munge.socket" \
    --pid-file="$work/munged.pid" --log-file="$work/munged.log" --seed-file="$work/munge/seed" \
    || fail "munged did not start (see $work/munged.log)"

host=$(hostname -s)
mkdir -p "$work/state" "$work/spool" "$work/jobs"
cat >"$work/slurm.conf" <<EOF
ClusterName=magpend-check
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$work/munge/munge.socket
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=1
MpiDefault=none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
GresTypes=gpu
ReturnToService=2
SlurmdParameters=config_overrides
KillWait=20
MinJobAge=3600
MessageTimeout=20
NodeName=$host NodeAddr=127.0.0.1 CPUs=2 Gres=gpu:1 State=UNKNOWN
PartitionName=check Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
# One GPU for the scheduler (SLURM 22.05 counts a GPU only with a device file: /dev/null stands
# in), so that the GPU templates' --gres=gpu:1 is scheduled; the task opens whatever adapter there
# is (Mesa's lavapipe in CI).
echo "NodeName=$host Name=gpu File=/dev/null Count=1" >"$work/gres.conf"
export SLURM_CONF=$work/slurm.conf
slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" || fail "slurmd did not start"
deadline=$(($(date +%s) + 60))
until [[ $(sinfo -h -N -o %t 2>/dev/null) == idle ]]; do
    (($(date +%s) < deadline)) || fail "the node is not idle after 60 s: $(sinfo -N 2>&1 | tail -n 1)"
    sleep 0.5
done
say "SLURM $(sinfo -V | cut -d' ' -f2) up: $(sinfo -h -N -o '%N %c CPUs %t')"

# --- the job: sizes reduced through the templates' variables ------------------------------------
# 16 x 8 cells, a fixed transient (every cell integrates the same number of periods), 16 tiles of
# one frequency column each (8 cells), 4 shards of 4 tiles: about 3 s per shard on one core.
export MAGPEND=$bin F=2:6:16 IM=0.5:2:8 SHARDS=4 MAP_ARGS="--transient 800 --samples 64 --tile 8"
per_shard=4
arrays=(label.npy mean_theta.npy amplitude.npy periods.npy final_state.npy poincare.npy map.png figure.png summary.csv)
cd "$work/jobs"
# shellcheck disable=SC2086
"$bin" map --f "$F" --im "$IM" $MAP_ARGS --shard 1/4 --estimate
# shellcheck disable=SC2086
"$bin" map --f "$F" --im "$IM" $MAP_ARGS --out "$work/whole" --quiet
say "unsharded map computed"

# Fails unless every file named after the first two arguments is the same in both folders.
same_files() {
    local ref=$1 dir=$2 a
    shift 2
    for a in "$@"; do
        cmp -s "$ref/$a" "$dir/$a" || fail "$dir/$a differs from the unsharded run's ($ref/$a)"
    done
}
same_as_whole() { same_files "$work/whole" "$1" "${arrays[@]}"; }

# Waits until every job in "$@" has left the queue; fails after $limit s.
wait_jobs() {
    local deadline=$(($(date +%s) + limit))
    while [[ -n $(squeue -h -j "$(IFS=,; echo "$*")" -o %i 2>/dev/null) ]]; do
        (($(date +%s) < deadline)) || fail "jobs $* still queued after $limit s: $(squeue -h -j "$(IFS=,; echo "$*")" -o '%i %T %r' | tr '\n' ';')"
        sleep 0.5
    done
}

# The final state of a job or array task (from scontrol: no accounting database here).
state_of() { { scontrol -o show job "$1" 2>/dev/null || true; } | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -n 1; }

# Submits the CPU template for array indices $1 (one CPU per task: two tasks at a time here).
submit_array() { sbatch --parsable --array="$1" --cpus-per-task=1 --time=10 "$here/scripts/slurm/map-array.sbatch"; }

# --- 1. the array and the merge, as the guide says ---------------------------------------------
export RUNS=$work/runs OUT=$work/merged
array=$(submit_array 0-3)
merge=$(sbatch --parsable --dependency=afterok:"$array" "$here/scripts/slurm/map-merge.sbatch")
say "submitted array $array (4 tasks) and merge $merge (afterok:$array)"
wait_jobs "$array" "$merge"
for i in 0 1 2 3; do
    [[ $(state_of "${array}_$i") == COMPLETED ]] || fail "array task ${array}_$i ended $(state_of "${array}_$i")"
done
[[ $(state_of "$merge") == COMPLETED ]] || fail "merge job $merge ended $(state_of "$merge")"
same_as_whole "$OUT"
say "1. 4 array tasks + merge: the merged map equals the unsharded run byte for byte"

# --- 2. pre-emption: a task cancelled and one killed while they compute, both resubmitted -------
export RUNS=$work/runs2 OUT=$work/merged2
tiles_of() { { find "$RUNS/shard-$1/tiles" -name '*.rec' 2>/dev/null || true; } | wc -l; }
# Waits until task $1 of array $2 is running with at least one of its tiles saved and not all.
wait_mid_shard() {
    local deadline=$(($(date +%s) + limit)) n
    while :; do
        n=$(tiles_of "$1")
        if [[ $(state_of "${2}_$1") == RUNNING ]] && ((n >= 1 && n < per_shard)); then return 0; fi
        ((n < per_shard)) || fail "task ${2}_$1 finished its shard before it could be interrupted: make the tiles longer"
        (($(date +%s) < deadline)) || fail "task ${2}_$1 did not start computing within $limit s"
        sleep 0.05
    done
}
# Lists "inode mtime name" of a shard's tiles, sorted.
tile_stamps() { (cd "$RUNS/shard-$1/tiles" && stat -c '%i %Y %n' -- *.rec | sort); }
array=$(submit_array 0-3)
say "submitted array $array (4 tasks) to interrupt"
wait_mid_shard 0 "$array"
scancel "${array}_0"
wait_mid_shard 1 "$array"
# A plain `scancel --signal=KILL` of a job is a cancel like the one above (SLURM sends SIGTERM
# first, then SIGKILL after KillWait); --batch sends SIGKILL itself to the task's processes.
scancel --batch --signal=KILL "${array}_1"
wait_jobs "${array}_0" "${array}_1"
state0=$(state_of "${array}_0") state1=$(state_of "${array}_1")
[[ $state0 != COMPLETED && $state1 != COMPLETED ]] || fail "the interrupted tasks ended $state0, $state1"
out0=$work/jobs/slurm-magpend-map-${array}_0.out out1=$work/jobs/slurm-magpend-map-${array}_1.out
grep -q 'interrupted with' "$out0" || fail "the cancelled task did not stop after its tile in flight: $(cat "$out0")"
! grep -q 'interrupt' "$out1" || fail "the killed task was interrupted, not killed: $(cat "$out1")"
exit1=$(scontrol -o show job "${array}_1" | sed -n 's/.* ExitCode=\([0-9:]*\).*/\1/p')
[[ $exit1 == *:9 ]] || fail "the killed task's exit code is $exit1, expected signal 9"
saved0=$(tiles_of 0) saved1=$(tiles_of 1)
((saved0 < per_shard && saved1 < per_shard)) || fail "the interrupted shards hold $saved0 and $saved1 of $per_shard tiles"
say "task 0 cancelled ($state0, $saved0 of $per_shard tiles saved), task 1 killed ($state1, $saved1 of $per_shard tiles saved)"
before0=$(tile_stamps 0) before1=$(tile_stamps 1)
again0=$(submit_array 0) again1=$(submit_array 1)
merge=$(sbatch --parsable --dependency=afterok:"${array}_2":"${array}_3":"$again0":"$again1" "$here/scripts/slurm/map-merge.sbatch")
say "resubmitted tasks 0 and 1 ($again0, $again1); merge $merge (afterok on tasks 2, 3 and both)"
# Task 2 requeued while it computes (what pre-emption with PreemptMode=REQUEUE does): SLURM stops
# it and runs the same task again, which resumes its shard.
wait_mid_shard 2 "$array"
before2=$(tile_stamps 2)
scontrol requeue "${array}_2"
# A requeued job waits some two minutes before it is eligible again; CI does not wait.
deadline=$(($(date +%s) + limit))
until [[ $(state_of "${array}_2") == PENDING ]]; do
    (($(date +%s) < deadline)) || fail "task ${array}_2 is $(state_of "${array}_2") after its requeue, not PENDING"
    sleep 0.2
done
scontrol update JobId="${array}_2" StartTime=now
say "task 2 requeued with $(echo "$before2" | wc -l) of $per_shard tiles saved"
wait_jobs "$array" "$again0" "$again1" "$merge"
restarts=$(scontrol -o show job "${array}_2" | sed -n 's/.* Restarts=\([0-9]*\).*/\1/p')
[[ $restarts == 1 ]] || fail "task ${array}_2 restarted $restarts times, expected once"
for j in "${array}_2" "${array}_3" "${again0}_0" "${again1}_1" "$merge"; do
    [[ $(state_of "$j") == COMPLETED ]] || fail "job $j ended $(state_of "$j")"
done
for i in 0 1 2; do
    before=before$i
    # Every tile saved before the interruption is still the same file (not computed again).
    [[ -z $(comm -23 <(echo "${!before}") <(tile_stamps $i)) ]] \
        || fail "shard $i computed again tiles it had saved before the interruption"
    (($(tiles_of $i) == per_shard)) || fail "shard $i holds $(tiles_of $i) of $per_shard tiles"
done
same_as_whole "$OUT"
say "2. cancelled, killed and requeued tasks resumed from their tiles; the merged map equals the unsharded run byte for byte"

# --- 3. basins: the array and the merge (which computes the probes and the metrics) ------------
# 12 x 12 cells at Fig 20b's drive, 4 tiles of 36 cells, 2 shards.
export THETA=-0.5:0.5:12 OMEGA=-1:1:12 F=3.2 IM=0.17 SHARDS=2 RUNS=$work/runs-basins OUT=$work/merged-basins
export BASINS_ARGS="--transient 200 --samples 64 --alpha-samples 10 --probe=-0.3,0.5 --tile 36"
basin_files=(attractor.npy label.npy mean_theta.npy amplitude.npy basins.png basins_figure.png)
# shellcheck disable=SC2086
"$bin" basins --theta "$THETA" --omega "$OMEGA" --f "$F" --im "$IM" $BASINS_ARGS --shard 0/2 --estimate
# shellcheck disable=SC2086
"$bin" basins --theta "$THETA" --omega "$OMEGA" --f "$F" --im "$IM" ${BASINS_ARGS% --tile *} --out "$work/whole-basins" --quiet >/dev/null
array=$(sbatch --parsable --array=0-1 --cpus-per-task=1 --time=10 "$here/scripts/slurm/basins-array.sbatch")
merge=$(sbatch --parsable --cpus-per-task=2 --dependency=afterok:"$array" "$here/scripts/slurm/basins-merge.sbatch")
say "submitted basins array $array (2 tasks) and merge $merge (afterok:$array)"
wait_jobs "$array" "$merge"
for j in "${array}_0" "${array}_1" "$merge"; do
    [[ $(state_of "$j") == COMPLETED ]] || fail "job $j ended $(state_of "$j")"
done
same_files "$work/whole-basins" "$OUT" "${basin_files[@]}"
# attractors.json: the same but for the metrics' wall time.
cmp -s <(grep -v wall_time_s "$work/whole-basins/attractors.json") <(grep -v wall_time_s "$OUT/attractors.json") \
    || fail "attractors.json of the merged basins differs from the unsharded run's"
say "3. 2 basins array tasks + merge: the merged picture equals the unsharded run byte for byte"

# --- 4. the GPU templates (--gres=gpu:1, --backend gpu), where a GPU adapter opens -------------
if ! "$bin" devices 2>/dev/null | grep -q '^ *[0-9]'; then
    say "4. skipped: no GPU adapter opens here (not even a software one) for the GPU templates"
else
    export F=2:6:4 IM=0.5:2:4 SHARDS=2 RUNS=$work/runs-gpu OUT=$work/merged-gpu MAP_ARGS="--transient 100 --samples 64 --tile 4"
    # shellcheck disable=SC2086
    "$bin" map --f "$F" --im "$IM" $MAP_ARGS --backend gpu --out "$work/whole-gpu" --quiet >/dev/null 2>&1
    array=$(sbatch --parsable --array=0-1 --cpus-per-task=1 --time=10 "$here/scripts/slurm/map-array-gpu.sbatch")
    merge=$(sbatch --parsable --dependency=afterok:"$array" "$here/scripts/slurm/map-merge.sbatch")
    export THETA=-0.5:0.5:4 OMEGA=-1:1:4 F=3.2 IM=0.17 RUNS=$work/runs-basins-gpu OUT=$work/merged-basins-gpu
    export BASINS_ARGS="--transient 100 --samples 64 --alpha-samples 2 --tile 8"
    # shellcheck disable=SC2086
    "$bin" basins --theta "$THETA" --omega "$OMEGA" --f "$F" --im "$IM" ${BASINS_ARGS% --tile *} --backend gpu --out "$work/whole-basins-gpu" --quiet >/dev/null 2>&1
    barray=$(sbatch --parsable --array=0-1 --cpus-per-task=1 --time=10 "$here/scripts/slurm/basins-array-gpu.sbatch")
    bmerge=$(sbatch --parsable --cpus-per-task=1 --dependency=afterok:"$barray" "$here/scripts/slurm/basins-merge-gpu.sbatch")
    say "submitted the GPU templates: map array $array + merge $merge, basins array $barray + merge $bmerge"
    wait_jobs "$array" "$merge" "$barray" "$bmerge"
    for j in "${array}_0" "${array}_1" "$merge" "${barray}_0" "${barray}_1" "$bmerge"; do
        [[ $(state_of "$j") == COMPLETED ]] || fail "job $j ended $(state_of "$j")"
    done
    same_files "$work/whole-gpu" "$work/merged-gpu" "${arrays[@]}"
    same_files "$work/whole-basins-gpu" "$OUT" "${basin_files[@]}"
    adapter=$("$bin" devices 2>/dev/null | grep -m1 '^ *[0-9]' | sed 's/^ *[0-9]* *//; s/  .*//')
    say "4. GPU templates (gres gpu:1, $adapter): merged map and basins equal the unsharded GPU runs byte for byte"
fi
say "passed"
