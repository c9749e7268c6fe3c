"""Shared helpers: the CLI binary the Python results are compared with, and small maps."""

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import magpend

ROOT = Path(__file__).resolve().parents[2]

#: A small map with period-2 and chaotic cells that computes in about two seconds on two cores.
SMALL = dict(f=(2.5, 4.5, 6), im=(0.05, 0.45, 4))
SMALL_FLAGS = ["--f", "2.5:4.5:6", "--im", "0.05:0.45:4"]
PLAN = magpend.Plan(transient=150, samples=20, lyapunov=True)
PLAN_FLAGS = ["--transient", "150", "--samples", "20", "--lyapunov"]


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `magpend` binary (``MAGPEND_BIN``, else target/release/magpend, which `cargo test
    --release` builds)."""
    path = Path(os.environ.get("MAGPEND_BIN", ROOT / "target" / "release" / "magpend"))
    if not path.exists():
        pytest.fail(f"no magpend binary at {path}: build it (cargo build --release) or set MAGPEND_BIN")
    return path


def run_cli(cli: Path, *args: str) -> None:
    """Runs the CLI, failing the test with its stderr."""
    done = subprocess.run([str(cli), *args, "--quiet"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def same_array(got: np.ndarray, path: Path) -> None:
    """`got` is the array of the .npy file at `path`: dtype, shape and every byte."""
    want = np.load(path)
    assert got.dtype == want.dtype and got.shape == want.shape, (got.dtype, got.shape, want.dtype, want.shape)
    assert got.tobytes() == want.tobytes(), f"{path.name} differs"
