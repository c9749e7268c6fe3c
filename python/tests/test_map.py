"""magpend.map against the CLI, parameters, refusals."""

import os
import re
import tempfile

import numpy as np
import pytest

import magpend
from conftest import PLAN, PLAN_FLAGS, ROOT, SMALL, SMALL_FLAGS, run_cli, same_array


def test_map_arrays_are_the_cli_files_byte_for_byte(cli, tmp_path):
    run_cli(cli, "map", *SMALL_FLAGS, *PLAN_FLAGS, "--out", str(tmp_path / "cli"))
    r = magpend.map(**SMALL, plan=PLAN)
    for name, got in [("label", r.label), ("mean_theta", r.mean_theta), ("lyapunov", r.lyapunov),
                      ("amplitude", r.theta_m), ("periods", r.periods)]:
        same_array(got, tmp_path / "cli" / f"{name}.npy")
    # Row 0 is the lowest I_m; the axes are the cell centres.
    assert r.label.shape == (4, 6) and r.label.dtype == np.int8
    assert np.allclose(r.im, 0.05 + 0.1 * (np.arange(4) + 0.5))
    assert np.allclose(r.f, 2.5 + 2 / 6 * (np.arange(6) + 0.5))
    assert len(set(r.label.ravel())) > 1, "a map of one label compares little"
    assert r.meta["command"] == "map"


def test_save_writes_what_the_command_writes(cli, tmp_path):
    run_cli(cli, "map", *SMALL_FLAGS, *PLAN_FLAGS, "--out", str(tmp_path / "cli"))
    r = magpend.map(**SMALL, plan=PLAN)
    r.save(tmp_path / "saved")
    for name in ["label.npy", "mean_theta.npy", "lyapunov.npy", "figure.png"]:
        assert (tmp_path / "saved" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    with pytest.raises(magpend.ArgumentError, match="not empty"):
        r.save(tmp_path / "saved")


@pytest.mark.skipif(
    os.environ.get("MAGPEND_REQUIRE_GPU") != "1" and not os.path.exists("/usr/share/vulkan/icd.d"),
    reason="no Vulkan driver here (set MAGPEND_REQUIRE_GPU=1 to require one)",
)
def test_gpu_map_is_the_cli_gpu_map(cli, tmp_path):
    plan = magpend.Plan(transient=20, samples=20)
    run_cli(cli, "map", "--f", "2:6:4", "--im", "0.5:3:3", "--transient", "20", "--samples", "20",
            "--backend", "gpu", "--out", str(tmp_path / "cli"))
    r = magpend.map(f=(2, 6, 4), im=(0.5, 3, 3), plan=plan, backend="gpu")
    same_array(r.label, tmp_path / "cli" / "label.npy")
    same_array(r.mean_theta, tmp_path / "cli" / "mean_theta.npy")


def test_edited_params_give_the_map_of_the_edited_toml(cli, tmp_path):
    paper = ROOT / "assets" / "params" / "paper.toml"
    beta = 3.1e-4
    edited = tmp_path / "edited.toml"
    edited.write_text(re.sub(r"(?m)^beta = \S+", f"beta = {beta}", paper.read_text()))
    run_cli(cli, "map", *SMALL_FLAGS, *PLAN_FLAGS, "--params", str(edited), "--out", str(tmp_path / "cli"))
    params = magpend.Params.load(paper).replace(beta=beta)
    assert params.beta == beta and params.J == magpend.Params.paper().J
    r = magpend.map(**SMALL, plan=PLAN, params=params)
    same_array(r.label, tmp_path / "cli" / "label.npy")
    same_array(r.mean_theta, tmp_path / "cli" / "mean_theta.npy")
    # The paper's damping gives another map: the comparison sees the edit.
    paper_map = magpend.map(**SMALL, plan=PLAN)
    assert paper_map.mean_theta.tobytes() != r.mean_theta.tobytes()


@pytest.mark.parametrize(
    "kwargs, named",
    [
        (dict(f=(1, 0, 8)), "f=(1, 0, 8)"),
        (dict(ensemble=0), "ensemble=0"),
        (dict(model="pendulum"), "model='pendulum'"),
        (dict(im=(0, 1)), "im=(0, 1)"),
        (dict(plan=magpend.Plan(samples=0)), "Plan(samples=0)"),
        (dict(backend="cpu", adapter="lavapipe"), "adapter="),
    ],
)
def test_bad_arguments_are_value_errors_naming_them_and_write_nothing(kwargs, named, tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    with pytest.raises(ValueError) as e:
        magpend.map(**kwargs, out=tmp_path / "out")
    assert isinstance(e.value, magpend.Error)
    assert str(e.value).startswith(named), str(e.value)
    assert "\n" not in str(e.value)
    assert not (tmp_path / "out").exists()
    with pytest.raises(ValueError):
        magpend.map(**kwargs)
    assert list((tmp_path / "tmp").iterdir()) == []


def test_a_cost_over_max_steps_is_refused_before_any_work(tmp_path):
    with pytest.raises(magpend.ArgumentError, match="instance-steps"):
        magpend.map(**SMALL, plan=PLAN, max_steps=1000, out=tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_params_load_reports_the_file_and_round_trips_through_toml(tmp_path):
    p = magpend.Params.paper()
    assert magpend.Params.from_toml(p.to_toml()) == p
    assert p.replace(beta=p.beta) == p
    with pytest.raises(magpend.ArgumentError, match="beta"):
        p.replace(beta=-1.0)
    with pytest.raises(magpend.ArgumentError, match="nothing.toml"):
        magpend.Params.load(tmp_path / "nothing.toml")
