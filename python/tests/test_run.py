"""Long calls: Ctrl-C between tiles and resuming, the GIL released, progress."""

import _thread
import threading
import time

import numpy as np
import pytest

import magpend

#: 48 cells in tiles of about 2 (blocks of 6 cells here): 8 tiles of a fraction of a second each.
LONG = dict(f=(2.0, 6.0, 8), im=(0.5, 3.0, 6), tile=2, plan=magpend.Plan(transient=100, samples=20))


def test_ctrl_c_stops_a_map_within_a_tile_and_out_resumes_it_identically(tmp_path):
    whole = magpend.map(**LONG)
    timer = threading.Timer(0.4, _thread.interrupt_main)
    started = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        magpend.map(**LONG, out=tmp_path / "run")
    stopped = time.perf_counter() - started - 0.4
    timer.join()
    assert stopped < 2.0, f"stopped {stopped:.2f} s after the interrupt"
    resumed = magpend.map(**LONG, out=tmp_path / "run")
    tiles = resumed.report["tiles"]
    assert 0 < resumed.report["resumed_tiles"] < tiles, resumed.report
    for name in ["label", "mean_theta", "amplitude", "periods", "final_state"]:
        assert resumed.arrays[name].tobytes() == whole.arrays[name].tobytes(), name


def test_other_threads_run_while_a_map_computes():
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    try:
        started = time.perf_counter()
        # Eight times LONG's transient: long enough (about a second or more) on an idle machine.
        magpend.map(**dict(LONG, tile=None, plan=magpend.Plan(transient=800, samples=20)))
        ended = time.perf_counter()
    finally:
        stop.set()
        counter.join()
    inside = [t for t in ticks if started + 0.05 < t < ended - 0.05]
    # A thread sleeping 1 ms a tick would tick hundreds of times; with the GIL held, never.
    assert ended - started > 0.3
    assert len(inside) > 50, f"{len(inside)} ticks in {ended - started:.2f} s"


def test_progress_counts_cells_up_to_the_total():
    seen = []
    r = magpend.map(**LONG, progress=lambda done, total: seen.append((done, total)))
    totals = {t for _, t in seen}
    dones = [d for d, _ in seen]
    assert totals == {48}
    assert dones == sorted(dones) and dones[-1] == 48
    assert len(dones) == r.report["tiles"] > 1


def test_an_exception_in_progress_stops_the_map_and_is_raised():
    calls = []

    def fail(done, total):
        calls.append(done)
        raise ZeroDivisionError("stop here")

    with pytest.raises(ZeroDivisionError, match="stop here"):
        magpend.map(**LONG, progress=fail)
    assert len(calls) == 1


def test_simulate_gives_the_trajectory_arrays():
    r = magpend.simulate(f=3.2, im=0.2, transient=50, periods=10)
    assert r.theta.dtype == np.float64 and r.theta.shape == r.t.shape == r.omega.shape
    assert np.allclose(np.diff(r.t), r.dt)
    assert (r.dir / "trajectory.csv").exists()
