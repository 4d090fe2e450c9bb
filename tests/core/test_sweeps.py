"""Sweeps: grids, resumption after a kill, process pool, dask LocalCluster, faults."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from origami_core.cases import CaseError, load_case
from origami_core.sweeps import run_sweep

ROOT = Path(__file__).resolve().parents[2]
PIPE = "tests.core.sweep_dummy:Slow"


def _case(tmp_path, sweep, delay=0.0, name="sw"):
    path = tmp_path / f"{name}.toml"
    path.write_text(f'[case]\nname = "{name}"\npipeline = "{PIPE}"\n'
                    f"[params]\ndelay = {delay}\n[sweep]\n{sweep}\n")
    return load_case(path)


@pytest.fixture(autouse=True)
def _importable(monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT))


def test_grid_dataset_and_resume(tmp_path):
    case = _case(tmp_path, "x = [1, 2, 3, 4, 5, 6]")
    run = run_sweep(case, out=tmp_path / "runs", workers=1, progress=False)
    ds = xr.open_dataset(run / "result.nc")
    np.testing.assert_allclose(ds["y"].values, np.arange(1, 7) ** 2)
    assert (run / "figures" / "sweep.png").is_file()
    with pytest.raises(FileExistsError, match="finished sweep"):
        run_sweep(case, out=tmp_path / "runs", workers=1, progress=False)
    for i in (1, 4):
        (run / "points" / f"{i}.json").unlink()
    (run / "result.nc").unlink()
    run_sweep(case, out=tmp_path / "runs", workers=1, progress=False)
    summary = json.loads((run / "summary.json").read_text())
    assert summary["computed_points"] == 2 and summary["reused_points"] == 4


def test_linspace_grid_in_process_pool(tmp_path):
    case = _case(tmp_path, "x = { start = 0.0, stop = 3.0, num = 4 }")
    run = run_sweep(case, out=tmp_path / "runs", workers=2, progress=False)
    np.testing.assert_allclose(xr.open_dataset(run / "result.nc")["y"], [0, 1, 4, 9])


def test_killed_sweep_keeps_finished_points(tmp_path):
    case = _case(tmp_path, "x = " + str(list(range(20))), delay=0.25)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "origami_core.cli", "run", str(case.path), "--out",
         str(tmp_path / "runs"), "--workers", "1", "--quiet"], cwd=ROOT, env=env)
    points = tmp_path / "runs" / "sw" / "points"
    deadline = time.time() + 60
    while time.time() < deadline and len(list(points.glob("*.json"))) < 3:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done = len(list(points.glob("*.json")))
    assert 3 <= done < 20
    run = run_sweep(case, out=tmp_path / "runs", workers=1, progress=False)
    summary = json.loads((run / "summary.json").read_text())
    assert summary["reused_points"] == done and summary["computed_points"] == 20 - done
    np.testing.assert_allclose(xr.open_dataset(run / "result.nc")["y"], np.arange(20) ** 2)


def test_dask_local_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        case = _case(tmp_path, "x = [1, 2, 3]")
        run = run_sweep(case, out=tmp_path / "runs", scheduler=cluster.scheduler_address,
                        progress=False)
    np.testing.assert_allclose(xr.open_dataset(run / "result.nc")["y"], [1, 4, 9])


def test_unreachable_scheduler_fails_fast(tmp_path):
    pytest.importorskip("distributed")
    case = _case(tmp_path, "x = [1, 2]")
    t0 = time.perf_counter()
    with pytest.raises(CaseError, match="tcp://127.0.0.1:9"):
        run_sweep(case, out=tmp_path / "runs", scheduler="tcp://127.0.0.1:9", progress=False)
    assert time.perf_counter() - t0 < 15


def test_bad_sweeps(tmp_path):
    with pytest.raises(CaseError, match="would run 0 points"):
        run_sweep(_case(tmp_path, "x = []"), out=tmp_path / "r")
    with pytest.raises(CaseError, match="did you mean 'x'"):
        run_sweep(_case(tmp_path, "xx = [1]"), out=tmp_path / "r")
    with pytest.raises(CaseError, match=r"\[sweep\] x = 500 is outside"):
        run_sweep(_case(tmp_path, "x = [1, 500]"), out=tmp_path / "r")
    big = _case(tmp_path, "x = { start = 0, stop = 1, num = 3000 }")
    with pytest.raises(CaseError, match="3000 points.*--yes"):
        run_sweep(big, out=tmp_path / "r")


def test_kinematics_sweep_is_one_vectorised_grid(tmp_path):
    """The kinematics pipeline evaluates a [sweep] at once; values match scalar calls."""
    from origami_core import Link, MiuraCell, classify

    path = tmp_path / "k.toml"
    path.write_text('[case]\nname = "k"\npipeline = "kinematics"\n[params]\n'
                    '[sweep]\neta_deg = [20.0, 45.0, 120.0]\nd = [0.02, 0.08]\n')
    run = run_sweep(load_case(path), out=tmp_path / "runs", progress=False)
    ds = xr.open_dataset(run / "result.nc")
    assert ds["locking_angle"].dims == ("eta_deg", "d")
    cell = MiuraCell(0.04, 0.04, np.deg2rad(60))
    for e in (20.0, 45.0, 120.0):
        for d in (0.02, 0.08):
            lock = classify(cell, Link(np.deg2rad(e), d)).locking_angle
            got = float(ds["locking_angle"].sel(eta_deg=e, d=d))
            assert abs(got - np.rad2deg(lock)) < 1e-9
    with pytest.raises(CaseError, match="sweeps only"):
        path.write_text('[case]\nname = "k2"\npipeline = "kinematics"\n[sweep]\n'
                        'n_theta = [10, 20]\n')
        run_sweep(load_case(path), out=tmp_path / "runs", progress=False)
