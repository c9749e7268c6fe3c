#!/usr/bin/env bash
# Golden outputs: runs one small set of commands with two magpend binaries and compares every
# output file byte for byte (JSON after dropping what changes from run to run: wall times, rates,
# the command line in a folder's marker, the CPU engine's thread count).
#
#   scripts/golden-check.sh OLD_BINARY NEW_BINARY SCRATCH_DIR
#
# Each command runs in the same folder (SCRATCH_DIR/run) for both binaries, so paths written into
# the outputs agree; the outputs are then moved to SCRATCH_DIR/old and SCRATCH_DIR/new. Sizes are
# small (a few minutes per binary on 2 cores; `paper --quick` is most of it: GOLDEN_SKIP_PAPER=1
# leaves it out). The GPU cases use any adapter wgpu opens (Mesa lavapipe will do). Exit status 0
# when every file agrees, 1 otherwise (the differing files are listed).
set -euo pipefail

if [ $# -ne 3 ]; then
  echo "usage: $0 OLD_BINARY NEW_BINARY SCRATCH_DIR" >&2
  exit 2
fi
old=$(realpath "$1")
new=$(realpath "$2")
scratch=$(realpath -m "$3")
mkdir -p "$scratch"
rm -rf "$scratch/run" "$scratch/old" "$scratch/new" "$scratch"/old-* "$scratch"/new-*

q="--transient 100 --samples 32"
# name|arguments (run in SCRATCH/run; {curves} is a small hand-written curves.json)
cases=(
  "map-f64|map --f 1:5:5 --im 0:2:4 --lyapunov --quiet --out map-f64"
  "map-f32|map --f 1:5:5 --im 0:2:4 --precision f32 --quiet --out map-f32"
  "map-gpu|map --f 1:5:5 --im 0:2:4 --backend gpu --quiet --out map-gpu"
  "map-shard0|map --f 1:5:5 --im 0:2:4 --tile 4 --shard 0/2 --quiet --out shard0"
  "map-shard1|map --f 1:5:5 --im 0:2:4 --tile 4 --shard 1/2 --quiet --out shard1"
  "merge|merge shard0 shard1 --quiet --out merged"
  "map-ensemble|map --f 1:5:4 --im 0:2:3 --ensemble 3 $q --quiet --out map-ensemble"
  "map-floquet|map --f 2:4:3 --im 0:1:3 --floquet --quiet --out map-floquet"
  "map-ics|map --f 1:5:4 --im 0:2:3 --ics 3 $q --quiet --out map-ics"
  "map-overlay|map --f 1:5:4 --im 0:2:3 $q --overlay {curves} --quiet --out map-overlay"
  "overlay|overlay map-f64 {curves} --out overlay"
  "basins|basins --current square --f 3.2 --im 0.17 --theta=-0.5:0.5:8 --omega=-1:1:8 --probe=-0.3,0.5 $q --quiet --out basins"
  "basins-metrics-only|basins --f 3.2 --im 0.5 --theta=-0.5:0.5:6 --omega=-1:1:6 --metrics-only $q --quiet --out basins-mo"
  "sweep|sweep --axis im:0:1:8 --f 3.2 $q --quiet --out sweep"
  "sweep-f|sweep --axis f:2:4:5 --im 0.5,0.8 --direction independent $q --quiet --out sweep-f"
  "simulate|simulate --f 3.2 --im 0.2 --periods 20 --transient 50 --out simulate"
  "simulate-square|simulate --current square --duty 0.3 --f 1.3 --im 0.3 --periods 10 --out simulate-square"
  "statics|statics --i-range 0:1:11 --out statics"
  "hb|hb --im-range 0.01:1:5 --simulate --transient-seconds 10 --periods 10 --out hb"
  "hb-square|hb --current square --f 1.3 --im-range 0.01:1:4 --out hb-square"
)
if [ "${GOLDEN_SKIP_PAPER:-0}" != 1 ]; then
  cases+=("paper|paper --quick --out paper")
fi

curves_json='{"curves": [
  {"kind": "period-doubling", "period": 1, "points": [{"f": 1.5, "im": 0.2}, {"f": 3.0, "im": 1.0}, {"f": 4.5, "im": 1.8}]},
  {"kind": "fold", "period": 1, "points": [{"f": 2.0, "im": 1.5}, {"f": 4.0, "im": 0.5}]}
]}'

run_all() {
  local bin=$1 side=$2
  mkdir -p "$scratch/run"
  printf '%s\n' "$curves_json" > "$scratch/curves.json"
  for c in "${cases[@]}"; do
    local name=${c%%|*} args=${c#*|}
    args=${args//\{curves\}/$scratch/curves.json}
    mkdir -p "$scratch/$side-stdout"
    # shellcheck disable=SC2086
    if ! (cd "$scratch/run" && "$bin" $args >"$scratch/$side-stdout/$name" 2>"$scratch/$side-$name.err"); then
      echo "$side: $name failed: $(tail -1 "$scratch/$side-$name.err")" >&2
    fi
  done
  mv "$scratch/$side-stdout" "$scratch/run/stdout"
  mv "$scratch/run" "$scratch/$side"
}

run_all "$old" old
run_all "$new" new

python3 - "$scratch/old" "$scratch/new" <<'EOF'
import json, os, re, sys

old_root, new_root = sys.argv[1], sys.argv[2]
DROP = {"wall_s"}

def clean(v, marker=False):
    if isinstance(v, dict):
        out = {}
        for k, x in v.items():
            if k in DROP or k.endswith("wall_time_s") or k.endswith("_per_s") or (marker and k == "command"):
                continue
            if k == "threads":
                continue
            out[k] = clean(x)
        return out
    if isinstance(v, list):
        return [clean(x) for x in v]
    if isinstance(v, str):
        return re.sub(r"\(\d+ threads", "(N threads", v)
    return v

def files(root):
    found = set()
    for d, _, names in os.walk(root):
        for n in names:
            if n == ".magpend.lock":
                continue
            found.add(os.path.relpath(os.path.join(d, n), root))
    return found

a, b = files(old_root), files(new_root)
bad = []
for only, side in ((a - b, "old"), (b - a, "new")):
    bad += [f"{p}: only in {side}" for p in sorted(only)]
for p in sorted(a & b):
    x = open(os.path.join(old_root, p), "rb").read()
    y = open(os.path.join(new_root, p), "rb").read()
    if x == y:
        continue
    if p.startswith("stdout/"):
        # Times printed on stdout (basins' metrics) change from run to run.
        t = lambda z: re.sub(rb"\d+\.\d+ s\b", b"T s", z)
        if t(x) == t(y):
            continue
    if p.endswith(".json"):
        marker = os.path.basename(p) == ".magpend-dir.json"
        try:
            if clean(json.loads(x), marker) == clean(json.loads(y), marker):
                continue
        except ValueError:
            pass
    bad.append(f"{p}: differs")
print(f"{len(a & b)} files compared, {len(bad)} differences")
for line in bad:
    print("  " + line)
sys.exit(1 if bad else 0)
EOF
