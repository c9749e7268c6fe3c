"""magpend from Python: the engine of the coil-driven magnetic pendulum of Nana et al. (MSSP 2024)
with numpy arrays out.

Each function is one product of the library (``magpend map``, ``simulate``, ``basins``,
``sweep``): it takes the same settings as the command (keyword arguments named as its flags, same
defaults and units), computes with the GIL released and returns a result whose arrays are the
``.npy`` files the command writes. Without ``out=`` the outputs go to a temporary folder removed
when the result is freed; with ``out=DIR`` they stay in ``DIR``, which a later call with the same
settings resumes (a map keeps its finished tiles when interrupted).

Ctrl-C stops a map between tiles (``KeyboardInterrupt``); ``progress=callable`` is called as
``progress(done, total)``, ``progress=True`` shows a tqdm bar (a line on stderr without tqdm).
Refusals raise :class:`ArgumentError` (a ``ValueError``), failures :class:`RunError` (a
``RuntimeError``), both :class:`Error`, with the library's one-line messages.

Units: SI throughout: f in Hz, I_m in A, θ in rad, ω in rad/s, t in s.
"""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import sys
import tempfile
import weakref
from pathlib import Path
from typing import Any, Callable, Dict, Optional

import numpy as np

from . import _magpend
from ._errors import ArgumentError, Error, RunError
from ._magpend import Params

__all__ = [
    "ArgumentError",
    "Error",
    "MapResult",
    "PALETTE",
    "Params",
    "Plan",
    "Result",
    "RunError",
    "SimulateResult",
    "basins",
    "map",
    "simulate",
    "sweep",
]

__version__ = _magpend.__version__

#: The map palette: label (−1 diverged, 0 chaotic, 1..10 period) → (r, g, b), 0..255 each, as in
#: ``figure.png`` and the paper's Figs 16 and 17.
PALETTE: Dict[int, tuple] = dict(_magpend.palette())

#: The names each choice accepts (``model``, ``current``, ``backend``, ``precision``,
#: ``direction``).
CHOICES: Dict[str, list] = dict(_magpend.choices())

_PLAN = _magpend.plan_defaults()


@dataclasses.dataclass(frozen=True)
class Plan:
    """How every instance is integrated and classified: the CLI's plan flags, same names and
    defaults.

    - ``transient``: a fixed transient of this many forcing periods instead of the adaptive one
      (``None``: adaptive, below);
    - ``min_periods``, ``max_periods``: the adaptive transient's least and most periods;
    - ``max_time``: its most simulated time per instance, s;
    - ``check_every``: periods between its period tests;
    - ``samples``: stroboscopic samples S in the classified window (periods up to S/2 detected);
    - ``tol_theta`` (rad), ``tol_omega`` (rad/s): the period test's tolerances;
    - ``lyapunov``: also compute the largest Lyapunov exponent, 1/s;
    - ``dt_max``: the largest RK4 step, s (N = max(min_steps, ⌈T/dt_max⌉) steps per period,
      rounded up to even); ``min_steps``: the least steps per period.
    """

    transient: Optional[int] = _PLAN["transient"]
    min_periods: int = _PLAN["min_periods"]
    max_periods: int = _PLAN["max_periods"]
    max_time: float = _PLAN["max_time"]
    check_every: int = _PLAN["check_every"]
    samples: int = _PLAN["samples"]
    tol_theta: float = _PLAN["tol_theta"]
    tol_omega: float = _PLAN["tol_omega"]
    lyapunov: bool = _PLAN["lyapunov"]
    dt_max: float = _PLAN["dt_max"]
    min_steps: int = _PLAN["min_steps"]

    def replace(self, **changes: Any) -> "Plan":
        """A copy with ``changes`` (``plan.replace(samples=32)``)."""
        return dataclasses.replace(self, **changes)


class Result:
    """What a product wrote: ``dir`` (its folder), ``meta`` (the dict of ``meta.json``),
    ``arrays`` (every ``.npy`` file by name, read once), ``report`` (what the run reported:
    wall time ``wall_s``, instance-steps, engine)."""

    def __init__(self, dir: Path, report: Dict[str, Any]):
        self.dir = Path(dir)
        self.report = report
        meta = self.dir / "meta.json"
        self.meta: Dict[str, Any] = json.loads(meta.read_text()) if meta.exists() else {}
        self.arrays: Dict[str, np.ndarray] = {
            p.stem: np.load(p) for p in sorted(self.dir.glob("*.npy"))
        }

    def save(self, dir: "os.PathLike[str] | str") -> Path:
        """Copies the folder (every file the command writes, its run marker included) to ``dir``,
        which must not exist or be empty; the copy is made beside it and renamed into place."""
        target = Path(dir)
        if target.exists() and (not target.is_dir() or any(target.iterdir())):
            raise ArgumentError(
                f"save({str(target)!r}): the folder exists and is not empty: expected a new or empty folder"
            )
        target.parent.mkdir(parents=True, exist_ok=True)
        part = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-", dir=target.parent))
        try:
            shutil.copytree(self.dir, part, dirs_exist_ok=True)
            if target.exists():
                target.rmdir()
            os.replace(part, target)
        except BaseException:
            shutil.rmtree(part, ignore_errors=True)
            raise
        return target

    def __repr__(self) -> str:
        arrays = ", ".join(f"{k}{list(v.shape)}" for k, v in self.arrays.items())
        return f"{type(self).__name__}(dir={str(self.dir)!r}, arrays=[{arrays}])"


class MapResult(Result):
    """A periodicity map (``magpend map``): arrays of shape (n_im, n_f), row 0 the lowest I_m, as
    the command's ``.npy`` files; ``f`` (Hz) and ``im`` (A) are the cell centres of the axes."""

    def __init__(self, dir: Path, report: Dict[str, Any]):
        super().__init__(dir, report)
        #: Frequency cell centres, Hz (the columns).
        self.f = np.asarray(report["f"], dtype=np.float64)
        #: Current amplitude cell centres, A (the rows).
        self.im = np.asarray(report["im"], dtype=np.float64)

    def _array(self, name: str) -> Optional[np.ndarray]:
        return self.arrays.get(name)

    @property
    def label(self) -> Optional[np.ndarray]:
        """int8: period 1..10, 0 chaotic, −1 diverged (``label.npy``)."""
        return self._array("label")

    @property
    def mean_theta(self) -> Optional[np.ndarray]:
        """float64: mean θ over the classified window, rad (``mean_theta.npy``)."""
        return self._array("mean_theta")

    @property
    def theta_m(self) -> Optional[np.ndarray]:
        """float64: amplitude θm over the window, rad (``amplitude.npy``)."""
        return self._array("amplitude")

    @property
    def periods(self) -> Optional[np.ndarray]:
        """uint32: forcing periods integrated, transient and window (``periods.npy``)."""
        return self._array("periods")

    @property
    def lyapunov(self) -> Optional[np.ndarray]:
        """float64: largest Lyapunov exponent, 1/s (``Plan(lyapunov=True)`` only)."""
        return self._array("lyapunov")

    @property
    def final_state(self) -> Optional[np.ndarray]:
        """float64 (n_im, n_f, 2): (θ, ω) at the end, rad and rad/s."""
        return self._array("final_state")

    @property
    def poincare(self) -> Optional[np.ndarray]:
        """float64 (n_im, n_f, 2): the last stroboscopic point (θ, ω), rad and rad/s."""
        return self._array("poincare")

    @property
    def ensemble(self) -> Dict[str, np.ndarray]:
        """The ensemble arrays (``ensemble=K``): label_mode, confidence, label_counts,
        settled_share, transient_limited."""
        names = ("label_mode", "confidence", "label_counts", "settled_share", "transient_limited")
        return {n: self.arrays[n] for n in names if n in self.arrays}

    @property
    def floquet(self) -> Dict[str, np.ndarray]:
        """The Floquet arrays (``floquet=True``): floquet_max (|μ|max, NaN where not periodic or
        Newton failed) and floquet ((n_im, n_f, 2, 2): re, im of both multipliers)."""
        return {n: self.arrays[n] for n in ("floquet_max", "floquet") if n in self.arrays}


class SimulateResult(Result):
    """One trajectory (``magpend simulate``): ``t`` (s), ``theta`` (rad), ``omega`` (rad/s) and
    ``current`` (A) over the recorded window at every RK4 step, ``dt`` (s), ``peaks`` (the
    dominant (frequency Hz, amplitude rad) of θ's spectrum, strongest first)."""

    def __init__(self, dir: Path, report: Dict[str, Any]):
        super().__init__(dir, report)
        self.t: np.ndarray = report["t"]
        self.theta: np.ndarray = report["theta"]
        self.omega: np.ndarray = report["omega"]
        self.current: np.ndarray = report["current"]
        self.dt: float = report["dt"]
        self.peaks = list(report["peaks"])


def _bar(progress: Any) -> tuple:
    """The callback for ``progress=`` and what closes it."""
    if progress is None or progress is False:
        return None, lambda: None
    if callable(progress):
        return progress, lambda: None
    if progress is True:
        try:
            from tqdm.auto import tqdm
        except ImportError:
            state = {"last": -1}

            def line(done: int, total: int) -> None:
                percent = 100 * done // max(total, 1)
                if percent != state["last"]:
                    state["last"] = percent
                    sys.stderr.write(f"\rmagpend: {done}/{total} ({percent}%)")
                    sys.stderr.flush()

            return line, lambda: sys.stderr.write("\n") if state["last"] >= 0 else None
        bar = tqdm(total=0, unit="cell")

        def update(done: int, total: int) -> None:
            bar.total = total
            bar.update(done - bar.n)

        return update, bar.close
    raise ArgumentError(f"progress={progress!r}: expected None, True or a callable progress(done, total)")


def _run(native: Callable, make: Callable, kwargs: Dict[str, Any]) -> Any:
    """Runs `native` into ``out`` (or a temporary folder removed with the result)."""
    out = kwargs.pop("out", None)
    callback, close = _bar(kwargs.get("progress"))
    kwargs["progress"] = callback
    try:
        if out is not None:
            return make(Path(out), native(dict(kwargs, out=os.fspath(out))))
        parent = tempfile.mkdtemp(prefix="magpend-")
        try:
            dir = Path(parent) / "out"
            result = make(dir, native(dict(kwargs, out=str(dir))))
        except BaseException:
            shutil.rmtree(parent, ignore_errors=True)
            raise
        weakref.finalize(result, shutil.rmtree, parent, True)
        return result
    finally:
        close()


def map(
    f: Any = None,
    im: Any = None,
    *,
    params: Any = None,
    model: str = "charges",
    current: str = "sine",
    duty: float = 0.5,
    ic: Any = (0.1, 0.0),
    plan: Optional[Plan] = None,
    backend: str = "cpu",
    precision: str = "f64",
    threads: Optional[int] = None,
    adapter: Optional[str] = None,
    ensemble: Optional[int] = None,
    perturb: float = 1e-6,
    min_confidence: float = 0.75,
    ics: int = 1,
    floquet: bool = False,
    overlay: Any = None,
    tile: Optional[int] = None,
    shard: Optional[str] = None,
    out: Any = None,
    force: bool = False,
    resume: bool = False,
    max_steps: Optional[int] = None,
    progress: Any = None,
) -> MapResult:
    """The (f, I_m) periodicity map of the paper's Figs 16 and 17 (``magpend map``).

    - ``f``: frequency axis ``(MIN, MAX, N)``, Hz, N cells (values at cell centres); default
      ``(0.2, 10, 48)``; ``im``: current amplitude axis, A; default ``(0, 5, 48)``;
    - ``params``: a :class:`Params` or a TOML file's path (default: Table 1); ``model``
      (``"charges"``, ``"fitted"``, ...), ``current`` (``"sine"``, ``"square"``; ``"dc"`` has no
      period to map), ``duty`` (square current's, in (0, 1)); ``ic``: (θ0 rad, ω0 rad/s) of
      every cell;
    - ``plan``: a :class:`Plan` (default ``Plan()``, the CLI's defaults);
    - ``backend``: ``"cpu"``, ``"gpu"`` (f32 WGSL through wgpu, software adapters allowed) or
      ``"auto"``; ``precision``: the CPU engine's ``"f64"`` (reference) or ``"f32"``;
      ``threads``: CPU threads; ``adapter``: a GPU adapter's index or name;
    - ``ensemble=K``: K runs per cell on a circle of radius ``perturb`` (rad, rad/s) around
      ``ic``, with the confidence arrays (cells below ``min_confidence`` are uncertain);
      ``ics=K``: K initial conditions per cell (a multistability map, in memory);
      ``floquet=True``: Newton–shooting refinement of every periodic cell and its Floquet
      multipliers; ``overlay``: a curves.json drawn over the figures;
    - ``tile``: cells per tile (the unit of checkpointing and of Ctrl-C); ``shard="I/N"``;
    - ``out``: the folder (resumed when it holds this run); ``force``: replace what another run
      wrote there; ``resume``: only continue a run already there; ``max_steps``: refuse a run of
      more instance-steps (default 1e13);
    - ``progress``: ``progress(done, total)`` after each tile (cells), or ``True`` for a bar.

    Returns a :class:`MapResult`. Raises :class:`ArgumentError` naming a refused argument
    (nothing is written then), ``KeyboardInterrupt`` on Ctrl-C (within one tile; with ``out=``
    the same call resumes), :class:`RunError` on a failure.
    """
    args = dict(locals())
    return _run(_magpend.run_map, MapResult, args)


def simulate(
    f: float = 3.2,
    im: float = 0.2,
    *,
    params: Any = None,
    model: str = "charges",
    current: str = "sine",
    duty: float = 0.5,
    ic: Any = (0.1, 0.0),
    transient: Optional[int] = None,
    periods: int = 100,
    dt_max: float = 2.5e-4,
    min_steps: int = 400,
    csv_rows_per_period: int = 200,
    out: Any = None,
    force: bool = False,
    max_steps: Optional[int] = None,
    progress: Any = None,
) -> SimulateResult:
    """One trajectory on the CPU f64 reference path (``magpend simulate``).

    ``f`` (Hz) and ``im`` (A): the forcing (for ``current="dc"``, ``im`` is the constant current
    and ``f`` the stroboscopic sampling frequency); ``ic``: (θ0 rad, ω0 rad/s); ``transient``:
    forcing periods integrated before recording (default: about the library's default transient
    time, at least 100 periods); ``periods``: periods recorded; ``dt_max`` (s) and ``min_steps``:
    the step rule; ``csv_rows_per_period``: rows per period of trajectory.csv.

    Returns a :class:`SimulateResult` (``t``, ``theta``, ``omega``, ``current`` at every step).
    """
    args = dict(locals())
    return _run(_magpend.run_simulate, SimulateResult, args)


def basins(
    theta: Any = (-0.5, 0.5, 64),
    omega: Any = (-1.0, 1.0, 64),
    *,
    f: float = 3.2,
    im: float = 0.17,
    params: Any = None,
    model: str = "charges",
    current: str = "sine",
    duty: float = 0.5,
    probes: Any = (),
    id_theta: Optional[float] = None,
    id_omega: Optional[float] = None,
    side: Optional[float] = None,
    box: Optional[int] = None,
    alpha_samples: Optional[int] = None,
    metrics_only: bool = False,
    plan: Optional[Plan] = None,
    backend: str = "cpu",
    precision: str = "f64",
    threads: Optional[int] = None,
    adapter: Optional[str] = None,
    out: Any = None,
    force: bool = False,
    max_steps: Optional[int] = None,
    progress: Any = None,
) -> Result:
    """Basins of attraction over a grid of initial conditions at (f Hz, im A) (``magpend
    basins``): ``theta`` (θ0 axis, rad, columns) and ``omega`` (ω0 axis, rad/s, rows) as
    ``(MIN, MAX, N)``; ``probes``: extra (θ0, ω0) runs; ``id_theta`` (rad), ``id_omega`` (rad/s),
    ``side`` (rad): attractor identity tolerances (the CLI's defaults when None); ``box``,
    ``alpha_samples``: the basin metrics' box side and samples; ``metrics_only``: no images.

    Returns a :class:`Result` whose ``arrays`` are the command's ``.npy`` files and ``meta`` its
    metrics and attractors.
    """
    args = {k: v for k, v in locals().items() if v is not None}
    return _run(_magpend.run_basins, Result, args)


def sweep(
    axis: str,
    *,
    f: Any = None,
    im: Any = None,
    direction: str = "both",
    ic: Any = (0.1, 0.0),
    params: Any = None,
    model: str = "charges",
    current: str = "sine",
    duty: float = 0.5,
    plan: Optional[Plan] = None,
    backend: str = "cpu",
    precision: str = "f64",
    threads: Optional[int] = None,
    adapter: Optional[str] = None,
    out: Any = None,
    force: bool = False,
    max_steps: Optional[int] = None,
    progress: Any = None,
) -> Result:
    """A bifurcation sweep (``magpend sweep``): ``axis`` is ``"im:MIN:MAX:N"`` (A) or
    ``"f:MIN:MAX:N"`` (Hz), N points with both ends; ``f`` (Hz) / ``im`` (A): the fixed values of
    the other parameter (a number or a list, one sweep each); ``direction``: ``"both"``, ``"up"``,
    ``"down"`` or ``"independent"`` (``CHOICES["direction"]``).

    Returns a :class:`Result` whose files are the command's (branch CSVs, figures, meta.json).
    """
    args = dict(locals())
    return _run(_magpend.run_sweep, Result, args)
