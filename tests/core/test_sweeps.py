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

from origami_core import runner
from origami_core.cases import CaseError, load_case
from origami_core.sweeps import run_sweep

ROOT = Path(__file__).resolve().parents[2]
SPEC = "tests.core.sweep_dummy:Slow"
PIPE = "slow"


def _case(tmp_path, sweep, delay=0.0, name="sw"):
    path = tmp_path / f"{name}.toml"
    path.write_text(f'[case]\nname = "{name}"\npipeline = "{PIPE}"\n'
                    f"[params]\ndelay = {delay}\n[sweep]\n{sweep}\n")
    return load_case(path)


@pytest.fixture(autouse=True)
def _importable(monkeypatch):
    """The test pipeline is imported explicitly, as --import-pipeline does."""
    monkeypatch.syspath_prepend(str(ROOT))
    monkeypatch.setattr(runner, "_IMPORTED", {})
    assert runner.import_pipeline(SPEC) == PIPE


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
         str(tmp_path / "runs"), "--workers", "1", "--quiet", "--import-pipeline", SPEC],
        cwd=ROOT, env=env)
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


# ---- issue 10: sweeps that never lose data -------------------------------------------

@pytest.mark.parametrize("content", ["{}", "[]", "null", '{"format": 1, "point": 2', "",
                                     "missing-key", "nan-time", "stale-params"])
def test_corrupted_point_is_recomputed_and_named(tmp_path, caplog, content):
    case = _case(tmp_path, "x = [1, 2, 3, 4]")
    run = run_sweep(case, out=tmp_path / "runs", workers=1, progress=False)
    point = run / "points" / "2.json"
    rec = json.loads(point.read_text())
    if content == "missing-key":
        del rec["values"]["y"]
        content = json.dumps(rec)
    elif content == "nan-time":
        content = json.dumps(rec).replace(
            f'"point_wall_time_s": {rec["values"]["point_wall_time_s"]}',
            '"point_wall_time_s": NaN')
    elif content == "stale-params":
        rec["params"]["x"] = 7.0
        content = json.dumps(rec)
    point.write_text(content)
    (run / "summary.json").unlink()  # an unfinished sweep: the rerun resumes
    with caplog.at_level("WARNING", logger="spaced_origami"):
        run_sweep(case, out=tmp_path / "runs", workers=1, progress=False)
    assert str(point) in caplog.text
    summary = json.loads((run / "summary.json").read_text())
    assert summary["computed_points"] == 1 and summary["reused_points"] == 3
    np.testing.assert_allclose(xr.open_dataset(run / "result.nc")["y"], [1, 4, 9, 16])


def test_force_recomputes_every_point_and_keeps_the_old_run_until_done(tmp_path, monkeypatch):
    from origami_core import sweeps

    case = _case(tmp_path, "x = [1, 2, 3]")
    run = run_sweep(case, out=tmp_path / "runs", workers=1, progress=False)
    (run / "points" / "0.json").write_text("{}")
    before = (run / "result.nc").read_bytes()

    def boom(*a, **k):
        raise RuntimeError("plotting failed")

    monkeypatch.setattr(sweeps, "_sweep_figures", boom)
    with pytest.raises(RuntimeError, match="plotting failed"):
        run_sweep(case, out=tmp_path / "runs", workers=1, progress=False, force=True)
    assert (run / "result.nc").read_bytes() == before  # the old run is intact
    assert sorted(p.name for p in (tmp_path / "runs").iterdir()) == ["sw"]  # no leftovers
    monkeypatch.undo()
    _importable_again(monkeypatch)
    run_sweep(case, out=tmp_path / "runs", workers=1, progress=False, force=True)
    summary = json.loads((run / "summary.json").read_text())
    assert summary["computed_points"] == 3 and summary["reused_points"] == 0


def _importable_again(monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT))
    monkeypatch.setattr(runner, "_IMPORTED", {})
    runner.import_pipeline(SPEC)


def test_crash_while_plotting_leaves_an_unfinished_sweep(tmp_path, monkeypatch):
    from origami_core import sweeps

    case = _case(tmp_path, "x = [1, 2]")
    real = sweeps._sweep_figures
    monkeypatch.setattr(sweeps, "_sweep_figures",
                        lambda *a: (_ for _ in ()).throw(RuntimeError("plot")))
    with pytest.raises(RuntimeError):
        run_sweep(case, out=tmp_path / "runs", workers=1, progress=False)
    run = tmp_path / "runs" / "sw"
    assert not (run / "result.nc").exists() and not (run / "summary.json").exists()
    assert len(list((run / "points").glob("*.json"))) == 2  # the points are kept
    monkeypatch.setattr(sweeps, "_sweep_figures", real)
    run_sweep(case, out=tmp_path / "runs", workers=1, progress=False)  # not "finished"
    assert json.loads((run / "summary.json").read_text())["reused_points"] == 2
    assert (run / "figures" / "sweep.png").is_file()


def test_one_value_keys_plot(tmp_path):
    case = _case(tmp_path, "x = [3.0]\ndelay = [0.0]")
    run = run_sweep(case, out=tmp_path / "runs", workers=1, progress=False)
    assert (run / "figures" / "sweep.png").is_file()
    path = tmp_path / "k.toml"
    path.write_text('[case]\nname = "k"\npipeline = "kinematics"\n[params]\n'
                    '[sweep]\ngamma_deg = [60.0]\neta_deg = [30.0, 60.0]\nd = [0.02]\n')
    run = run_sweep(load_case(path), out=tmp_path / "runs", progress=False)
    assert (run / "figures" / "sweep.png").is_file() and (run / "summary.json").is_file()


def test_grid_is_counted_before_any_array(tmp_path):
    t0 = time.perf_counter()
    with pytest.raises(CaseError, match="1000000000 points; at most"):
        run_sweep(_case(tmp_path, "x = { start = 0, stop = 1, num = 1000000000 }"),
                  out=tmp_path / "r")
    assert time.perf_counter() - t0 < 2
    with pytest.raises(CaseError, match=r"x.start = 'abc' must be a finite number"):
        run_sweep(_case(tmp_path, "x = { start = 'abc', stop = 1, num = 3 }"), out=tmp_path / "r")
    with pytest.raises(CaseError, match=r"x.num = True"):
        run_sweep(_case(tmp_path, "x = { start = 0, stop = 1, num = true }"), out=tmp_path / "r")
    with pytest.raises(CaseError, match=r"\[sweep\] x must be a number"):
        run_sweep(_case(tmp_path, "x = [[1, 2]]"), out=tmp_path / "r")


def test_scheduler_addresses_fail_in_one_line(tmp_path):
    pytest.importorskip("distributed")
    case = _case(tmp_path, "x = [1, 2]")
    for address in ("tls://127.0.0.1:9", "nonsense address"):
        with pytest.raises(CaseError, match="scheduler"):
            run_sweep(case, out=tmp_path / "runs", scheduler=address, progress=False)


def test_convergence_error_exit_3_names_case_and_point(tmp_path, capsys):
    from origami_core.cli import main

    case = _case(tmp_path, "x = [1, 2, 3]\ndiverge_above = [2.5]")
    code = main(["run", str(case.path), "--out", str(tmp_path / "runs"), "--workers", "1",
                 "--quiet", "--import-pipeline", SPEC])
    err = capsys.readouterr().err
    assert code == 3 and err.count("\n") == 1, err
    assert "case 'sw'" in err and "did not converge" in err and "'x': 3" in err


def test_pool_workers_die_with_a_killed_sweep(tmp_path):
    """kill -9 of the sweep process: no pool worker survives it."""
    case = _case(tmp_path, "x = " + str(list(range(40))), delay=0.5)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "origami_core.cli", "run", str(case.path), "--out",
         str(tmp_path / "runs"), "--workers", "2", "--quiet", "--import-pipeline", SPEC],
        cwd=ROOT, env=env)
    points = tmp_path / "runs" / "sw" / "points"
    deadline = time.time() + 60
    while time.time() < deadline and len(list(points.glob("*.json"))) < 2:
        time.sleep(0.05)
    children = _children(proc.pid)
    assert children, "the sweep started no pool workers"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    deadline = time.time() + 5
    while time.time() < deadline and any(_alive(c) for c in children):
        time.sleep(0.05)
    assert not [c for c in children if _alive(c)]


def _children(pid: int) -> list[int]:
    out = []
    for status in Path("/proc").glob("[0-9]*/status"):
        try:
            text = status.read_text()
        except OSError:
            continue
        if f"\nPPid:\t{pid}\n" in text:
            out.append(int(status.parent.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/status").read_text().split("State:")[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"


def test_ctrl_c_stops_a_pool_sweep_within_2_s_and_keeps_finished_points(tmp_path):
    """SIGINT to the CLI during a pool sweep: exit 130 within 2 s, every finished point
    kept (valid point files), no worker left running.  The first 6 points take 0.1 s, the
    other 12 take 30 s: the running 30 s points are terminated, not waited for."""
    from origami_core.sweeps import load_point

    case = _case(tmp_path, "delay = [0.1, 30.0]\nx = [0, 1, 2, 3, 4, 5]")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "origami_core.cli", "run", str(case.path), "--out",
         str(tmp_path / "runs"), "--workers", "2", "--quiet", "--import-pipeline", SPEC],
        cwd=ROOT, env=env, stderr=subprocess.PIPE, text=True)
    points = tmp_path / "runs" / "sw" / "points"
    deadline = time.time() + 60
    while time.time() < deadline and len(list(points.glob("*.json"))) < 6:
        time.sleep(0.02)
    time.sleep(0.3)  # both workers are now inside 30 s points
    children = _children(proc.pid)
    assert len(children) >= 2, "the sweep started no pool workers"
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    elapsed = time.monotonic() - t0
    assert proc.returncode == 130, err
    assert elapsed < 2.0, f"exited {elapsed:.2f} s after SIGINT"
    assert "interrupted" in err
    files = sorted(points.glob("*.json"), key=lambda f: int(f.stem))
    assert [int(f.stem) for f in files] == list(range(6))
    for f in files:  # every kept point is a complete, valid point file
        i = int(f.stem)
        values = load_point(f, i, {"delay": 0.1, "x": i})
        assert values is not None and values["y"] == i**2
    time.sleep(0.3)
    assert not [c for c in children if _alive(c)], "a pool worker outlived the sweep"


def test_assembled_sweep_keeps_units_and_long_names(tmp_path):
    """Variables assembled from points carry the pipeline dataset's units and long name
    (or the unit their name ends in), coordinates the Params field's unit and meaning;
    reused points keep them."""
    case = _case(tmp_path, "x = [1, 2, 3]")
    run = run_sweep(case, out=tmp_path / "runs", workers=1, progress=False)
    ds = xr.open_dataset(run / "result.nc")
    assert ds["y"].attrs == {"units": "m2", "long_name": "x squared"}
    assert ds["delay_s"].attrs["units"] == "s"
    assert ds["point_wall_time_s"].attrs["units"] == "s"
    assert ds["x"].attrs["long_name"] == "input" and ds["x"].attrs["units"] == "1"
    (run / "points" / "1.json").unlink()  # rerun: two points reused, one computed
    (run / "summary.json").unlink()
    run_sweep(case, out=tmp_path / "runs", workers=1, progress=False)
    ds = xr.open_dataset(run / "result.nc")
    assert ds["y"].attrs["units"] == "m2"
    assert list(ds.data_vars)[0] == "y"  # the pipeline's order, not alphabetical


def test_categorical_coordinate_has_a_long_name():
    from origami_core.sweeps import _assemble

    rows = [{"y": 1.0}, {"y": 2.0}]
    ds = _assemble(rows, ["model"], {"model": ["a", "b"]}, (2,))
    assert ds["model"].attrs["long_name"] == "model" and "units" not in ds["model"].attrs


def test_sweep_plot_picks_varying_outputs_with_units(tmp_path, monkeypatch):
    """The generic plot draws the outputs that vary (not echoed inputs or constants), one
    column per value of a third swept key, labels with units."""
    from origami_core.sweeps import _sweep_figures, _sweep_outputs

    g = {"u": [0.0, 1.0, 2.0], "v": [1.0, 2.0], "w": [10.0, 20.0, 30.0]}
    shape = (3, 2, 3)
    base = np.arange(18.0).reshape(shape)
    ds = xr.Dataset(
        {"n_layers": (list(g), np.full(shape, 7.0), {"units": "1"}),
         "R": (list(g), base, {"units": "m2 K W-1", "long_name": "resistance"}),
         "flag": (list(g), base > 3),
         "point_wall_time_s": (list(g), base, {"units": "s"})},
        coords={k: (k, v, {"units": "m"}) for k, v in g.items()})
    assert _sweep_outputs(ds, list(g)) == ["R"]
    import matplotlib.pyplot as plt

    figs = []
    real = plt.subplots

    def spy(*a, **k):
        figs.append(real(*a, **k))
        return figs[-1]

    monkeypatch.setattr(plt, "subplots", spy)
    _sweep_figures(ds, list(g), tmp_path)
    fig, axes = figs[0]
    assert axes.shape == (1, 3)  # one output, three slices of w
    assert [ax.get_title() for ax in axes[0]] == ["w = 10 m", "w = 20 m", "w = 30 m"]
    assert axes[0][0].get_xlabel() == "u [m]"
    assert any("resistance [m2 K W-1]" in a.get_ylabel() for a in fig.axes)
    assert (tmp_path / "sweep.png").is_file()
