"""Shared helpers: the CLI binary the Python results are compared with, and small maps."""

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import magpend

ROOT = Path(__file__).resolve().parents[2]

#: A small map with varied labels that computes in about a second on two cores.
SMALL = dict(f=(2.0, 6.0, 6), im=(0.5, 3.0, 4))
SMALL_FLAGS = ["--f", "2:6:6", "--im", "0.5:3:4"]
PLAN = magpend.Plan(transient=60, samples=20, lyapunov=True)
PLAN_FLAGS = ["--transient", "60", "--samples", "20", "--lyapunov"]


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
