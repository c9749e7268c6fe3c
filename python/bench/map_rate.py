"""Instance-steps per second of one map, computed by `magpend map` (the CLI, a subprocess) and by
`magpend.map` (this process), end to end: wall time from the call to the arrays in hand (the CLI:
to its exit, outputs written; Python: outputs written and read back as numpy arrays).

    python python/bench/map_rate.py [--f MIN:MAX:N] [--im MIN:MAX:N] [--repeat R] [--bin PATH]

Runs alternate (CLI, Python, CLI, ...) and the best and the median of each are reported, so that a
change of load on a shared machine hits both alike.
"""

import argparse
import subprocess
import tempfile
import time
from pathlib import Path

import magpend

ROOT = Path(__file__).resolve().parents[2]

ap = argparse.ArgumentParser()
ap.add_argument("--f", default="0.2:10:64")
ap.add_argument("--im", default="0:5:64")
ap.add_argument("--transient", type=int, default=200)
ap.add_argument("--samples", type=int, default=32)
ap.add_argument("--repeat", type=int, default=3)
ap.add_argument("--bin", default=str(ROOT / "target" / "release" / "magpend"))
a = ap.parse_args()
axis = lambda s: tuple(float(v) if i < 2 else int(v) for i, v in enumerate(s.split(":")))  # noqa: E731
plan = magpend.Plan(transient=a.transient, samples=a.samples)

cli, py, steps = [], [], None
for _ in range(a.repeat):
    with tempfile.TemporaryDirectory() as d:
        t = time.perf_counter()
        subprocess.run([a.bin, "map", "--f", a.f, "--im", a.im, "--transient", str(a.transient),
                        "--samples", str(a.samples), "--quiet", "--out", f"{d}/m"], check=True)
        cli.append(time.perf_counter() - t)
    t = time.perf_counter()
    r = magpend.map(f=axis(a.f), im=axis(a.im), plan=plan)
    _ = r.label, r.mean_theta
    py.append(time.perf_counter() - t)
    steps = r.report["instance_steps"]
    del r

best_cli, best_py = min(cli), min(py)
med_cli, med_py = sorted(cli)[len(cli) // 2], sorted(py)[len(py) // 2]
print(f"map f={a.f} im={a.im} transient={a.transient} samples={a.samples}: {steps:.3e} instance-steps")
print(f"CLI    {best_cli:6.2f} s  {steps / best_cli:.3e} instance-steps/s  (runs: {', '.join(f'{x:.2f}' for x in cli)})")
print(f"Python {best_py:6.2f} s  {steps / best_py:.3e} instance-steps/s  (runs: {', '.join(f'{x:.2f}' for x in py)})")
print(f"Python / CLI rate: {best_cli / best_py:.3f} (best), {med_cli / med_py:.3f} (median)")
