"""Type stubs of magpend (units: f Hz, I_m A, θ rad, ω rad/s, t s)."""

import os
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

__version__: str

Axis = Tuple[float, float, int]
"""(MIN, MAX, N): N cells, values at the cell centres."""
IC = Tuple[float, float]
"""(θ0 rad, ω0 rad/s)."""
PathLike = Union[str, "os.PathLike[str]"]
Progress = Union[None, bool, Callable[[int, int], Any]]

PALETTE: Dict[int, Tuple[int, int, int]]
CHOICES: Dict[str, List[str]]

class Error(Exception): ...
class ArgumentError(Error, ValueError): ...
class RunError(Error, RuntimeError): ...

class Params:
    """A parameter set (Table 1's units: SI)."""
    @staticmethod
    def paper() -> Params: ...
    @staticmethod
    def load(path: PathLike) -> Params: ...
    @staticmethod
    def from_toml(text: str) -> Params: ...
    def replace(self, **changes: Union[float, str, None]) -> Params: ...
    def to_toml(self) -> str: ...
    def to_dict(self) -> Dict[str, Union[float, str]]: ...
    @property
    def name(self) -> str: ...
    @property
    def J(self) -> float:
        """Moment of inertia, kg·m²."""
    @property
    def beta(self) -> float:
        """Viscous damping, N·m·s/rad."""
    @property
    def C(self) -> float:
        """Joint stiffness, N·m/rad."""
    @property
    def gamma(self) -> float:
        """m g ℓ1, N·m."""
    @property
    def Mc(self) -> float:
        """Coulomb friction, N·m."""
    @property
    def Ms(self) -> float:
        """Static friction, N·m."""
    @property
    def vs(self) -> float:
        """Stribeck velocity parameter, rad/s."""
    @property
    def chi(self) -> float:
        """tanh sharpness, s/rad."""
    @property
    def a(self) -> float:
        """Fitted-torque amplitude, N·m."""
    @property
    def b(self) -> float:
        """Fitted-torque width, rad."""
    @property
    def k(self) -> Optional[float]:
        """Coil charge per ampere, m."""
    @property
    def Q(self) -> Optional[float]:
        """Magnet's charge, A·m."""
    @property
    def r(self) -> Optional[float]:
        """Clearance, m."""
    @property
    def l(self) -> Optional[float]:
        """Pendulum length, m."""
    @property
    def sigma(self) -> float:
        """σ of eq. (3), N·m/A."""
    @property
    def epsilon(self) -> float:
        """ε of eq. (3)."""
    @property
    def natural_frequency(self) -> float:
        """Linear natural frequency, Hz."""

class Plan:
    transient: Optional[int]
    min_periods: int
    max_periods: int
    max_time: float
    check_every: int
    samples: int
    tol_theta: float
    tol_omega: float
    lyapunov: bool
    dt_max: float
    min_steps: int
    def __init__(
        self,
        transient: Optional[int] = ...,
        min_periods: int = ...,
        max_periods: int = ...,
        max_time: float = ...,
        check_every: int = ...,
        samples: int = ...,
        tol_theta: float = ...,
        tol_omega: float = ...,
        lyapunov: bool = ...,
        dt_max: float = ...,
        min_steps: int = ...,
    ) -> None: ...
    def replace(self, **changes: Any) -> Plan: ...

class Result:
    dir: Path
    meta: Dict[str, Any]
    arrays: Dict[str, np.ndarray]
    report: Dict[str, Any]
    def save(self, dir: PathLike) -> Path: ...

class MapResult(Result):
    f: np.ndarray
    im: np.ndarray
    @property
    def label(self) -> Optional[np.ndarray]: ...
    @property
    def mean_theta(self) -> Optional[np.ndarray]: ...
    @property
    def theta_m(self) -> Optional[np.ndarray]: ...
    @property
    def periods(self) -> Optional[np.ndarray]: ...
    @property
    def lyapunov(self) -> Optional[np.ndarray]: ...
    @property
    def final_state(self) -> Optional[np.ndarray]: ...
    @property
    def poincare(self) -> Optional[np.ndarray]: ...
    @property
    def ensemble(self) -> Dict[str, np.ndarray]: ...
    @property
    def floquet(self) -> Dict[str, np.ndarray]: ...

class SimulateResult(Result):
    t: np.ndarray
    theta: np.ndarray
    omega: np.ndarray
    current: np.ndarray
    dt: float
    peaks: List[Tuple[float, float]]

def map(
    f: Optional[Axis] = ...,
    im: Optional[Axis] = ...,
    *,
    params: Union[Params, PathLike, None] = ...,
    model: str = ...,
    current: str = ...,
    duty: float = ...,
    ic: IC = ...,
    plan: Optional[Plan] = ...,
    backend: str = ...,
    precision: str = ...,
    threads: Optional[int] = ...,
    adapter: Optional[str] = ...,
    ensemble: Optional[int] = ...,
    perturb: float = ...,
    min_confidence: float = ...,
    ics: int = ...,
    floquet: bool = ...,
    overlay: Optional[PathLike] = ...,
    tile: Optional[int] = ...,
    shard: Optional[str] = ...,
    out: Optional[PathLike] = ...,
    force: bool = ...,
    resume: bool = ...,
    max_steps: Optional[int] = ...,
    progress: Progress = ...,
) -> MapResult:
    """The (f, I_m) periodicity map (``magpend map``); f in Hz, im in A."""

def simulate(
    f: float = ...,
    im: float = ...,
    *,
    params: Union[Params, PathLike, None] = ...,
    model: str = ...,
    current: str = ...,
    duty: float = ...,
    ic: IC = ...,
    transient: Optional[int] = ...,
    periods: int = ...,
    dt_max: float = ...,
    min_steps: int = ...,
    csv_rows_per_period: int = ...,
    out: Optional[PathLike] = ...,
    force: bool = ...,
    max_steps: Optional[int] = ...,
    progress: Progress = ...,
) -> SimulateResult:
    """One trajectory, CPU f64 (``magpend simulate``); f in Hz, im in A."""

def basins(
    theta: Axis = ...,
    omega: Axis = ...,
    *,
    f: float = ...,
    im: float = ...,
    params: Union[Params, PathLike, None] = ...,
    model: str = ...,
    current: str = ...,
    duty: float = ...,
    probes: Sequence[IC] = ...,
    id_theta: Optional[float] = ...,
    id_omega: Optional[float] = ...,
    side: Optional[float] = ...,
    box: Optional[int] = ...,
    alpha_samples: Optional[int] = ...,
    metrics_only: bool = ...,
    plan: Optional[Plan] = ...,
    backend: str = ...,
    precision: str = ...,
    threads: Optional[int] = ...,
    adapter: Optional[str] = ...,
    out: Optional[PathLike] = ...,
    force: bool = ...,
    max_steps: Optional[int] = ...,
    progress: Progress = ...,
) -> Result:
    """Basins of attraction over (θ0 rad, ω0 rad/s) at (f Hz, im A) (``magpend basins``)."""

def sweep(
    axis: str,
    *,
    f: Union[float, Sequence[float], None] = ...,
    im: Union[float, Sequence[float], None] = ...,
    direction: str = ...,
    ic: IC = ...,
    params: Union[Params, PathLike, None] = ...,
    model: str = ...,
    current: str = ...,
    duty: float = ...,
    plan: Optional[Plan] = ...,
    backend: str = ...,
    precision: str = ...,
    threads: Optional[int] = ...,
    adapter: Optional[str] = ...,
    out: Optional[PathLike] = ...,
    force: bool = ...,
    max_steps: Optional[int] = ...,
    progress: Progress = ...,
) -> Result:
    """A bifurcation sweep along ``"im:MIN:MAX:N"`` (A) or ``"f:MIN:MAX:N"`` (Hz)."""
