"""basins and sweep: the command's outputs, and their refusals."""

import pytest

import magpend
from conftest import run_cli, same_array

PLAN = magpend.Plan(transient=30, samples=20)


def test_basins_arrays_are_the_cli_files(cli, tmp_path):
    run_cli(cli, "basins", "--theta=-0.5:0.5:6", "--omega=-1:1:5", "--transient", "30", "--samples", "20",
            "--out", str(tmp_path / "cli"))
    r = magpend.basins(theta=(-0.5, 0.5, 6), omega=(-1, 1, 5), plan=PLAN)
    assert r.arrays, "basins wrote no arrays"
    for name, got in r.arrays.items():
        same_array(got, tmp_path / "cli" / f"{name}.npy")
    assert r.meta["command"] == "basins"


def test_sweep_writes_what_the_cli_writes(cli, tmp_path):
    run_cli(cli, "sweep", "--axis", "im:0.1:0.3:4", "--f", "3.2", "--transient", "30", "--samples", "20",
            "--out", str(tmp_path / "cli"))
    r = magpend.sweep("im:0.1:0.3:4", f=3.2, plan=PLAN)
    csvs = sorted(p.name for p in (tmp_path / "cli").glob("*.csv"))
    assert csvs and csvs == sorted(p.name for p in r.dir.glob("*.csv"))
    for name in csvs:
        assert (r.dir / name).read_text() == (tmp_path / "cli" / name).read_text(), name


def test_sweep_and_basins_refuse_what_the_cli_refuses(tmp_path):
    with pytest.raises(magpend.ArgumentError, match="conflicts"):
        magpend.sweep("im:0.1:0.3:4", im=0.2, out=tmp_path / "s")
    with pytest.raises(magpend.ArgumentError, match="dc"):
        magpend.basins(current="dc", out=tmp_path / "b")
    assert not (tmp_path / "s").exists() and not (tmp_path / "b").exists()
