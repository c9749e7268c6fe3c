"""A small (f, I_m) periodicity map in the paper's palette, and the Floquet multipliers of the
periodic cells along one row of f: magpend from Python.

    pip install ./python matplotlib
    python examples/python/paper_map.py [OUT.png]

The map covers the period-2 and period-1 bands of the paper plane (1.4-3.8 Hz) on a coarse grid with
the adaptive transient cut at 120 s, so that it runs in seconds; for the paper's Figs 16 and 17 use
the defaults of ``magpend.map()`` (300 s, 64 samples) on the whole plane and a finer grid.
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402

import magpend  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else "paper_map.png"
plan = magpend.Plan(max_time=120.0, samples=32)

# The map: label per cell (row 0 = lowest I_m), shown with the palette of figure.png.
m = magpend.map(f=(1.4, 3.8, 12), im=(0.5, 4.5, 8), plan=plan)
labels = sorted(magpend.PALETTE)
colors = ListedColormap([np.array(magpend.PALETTE[k]) / 255 for k in labels])
names = {-1: "diverged", 0: "chaotic", 1: "P1", 2: "P2", 3: "P3", 4: "P4"}

# One row of f at I_m = 1 A: |μ|max of each periodic cell's cycle by Newton–shooting.
row = magpend.map(f=(1.4, 3.8, 12), im=(0.95, 1.05, 1), plan=plan, floquet=True)
mu = row.floquet["floquet_max"][0]

fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4))
extent = [1.4, 3.8, 0.5, 4.5]
ax.imshow(m.label - labels[0], origin="lower", extent=extent, aspect="auto", cmap=colors,
          vmin=-0.5, vmax=len(labels) - 0.5, interpolation="nearest")
ax.set(xlabel="f (Hz)", ylabel="$I_m$ (A)", title="periodicity map (charges model)")
present = sorted(set(m.label.ravel().tolist()))
ax.legend(handles=[plt.Rectangle((0, 0), 1, 1, color=np.array(magpend.PALETTE[k]) / 255,
                                 label=names.get(k, f"P{k}")) for k in present],
          loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
bx.plot(row.f, mu, "o-")
bx.axhline(1.0, color="grey", lw=0.8, ls="--")
bx.set(xlabel="f (Hz)", ylabel="$|\\mu|_{max}$", title="Floquet multipliers at $I_m$ = 1 A")
fig.tight_layout()
fig.savefig(out, dpi=100)
shares = {names.get(k, f"P{k}"): float(np.mean(m.label == k)) for k in present}
print(f"wrote {out}: {m.label.shape[1]}x{m.label.shape[0]} map in {m.report['wall_s']:.1f} s, "
      f"{shares}; {int(np.sum(np.isfinite(mu)))} periodic cells refined along f")
