"""Issue 10: runs that never lose data (names, locks, staging, imports, faults, bounds)."""

import errno
import json
import os
import shutil
import stat
import subprocess
import sys
import tempfile
import time
import uuid
from pathlib import Path

import numpy as np
import pytest

from origami_core import runner
from origami_core.cases import CaseError, load_case
from origami_core.cli import main

ROOT = Path(__file__).resolve().parents[2]
# a kinematics case on small maps: these tests are about files, not about the maps
KIN = ('[case]\nname = "{name}"\npipeline = "kinematics"\n[params]\n'
       'n_eta = 7\nn_d = 3\nn_gamma = 3\n{params}\n')
QUICK = ["--quick", "--quiet"]


def _kin(tmp_path: Path, name: str = "k", params: str = "", file: str = "k.toml") -> Path:
    path = tmp_path / file
    path.write_text(KIN.format(name=name, params=params))
    return path


def _one_line_error(capsys, *needles: str) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for needle in needles:
        assert needle in err, err
    return err


def _tree(path: Path) -> set[str]:
    return {str(p.relative_to(path)) for p in path.rglob("*")}


# ---- names --------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["..", ".", "", "x/../../victim", "a/b", ".hidden", "-x",
                                  "a\\b", "x" * 101, "tab\tname", "é"])
@pytest.mark.parametrize("sweep", [False, True])
def test_unsafe_case_names_stop_before_any_compute(tmp_path, capsys, name, sweep):
    work = tmp_path / "work"
    out = work / "runs"
    out.mkdir(parents=True)
    (work / "keep.txt").write_text("mine")
    (out / "other").mkdir()
    body = KIN.format(name=name.replace("\\", "\\\\").replace("\t", "\\t"), params="")
    if sweep:
        body += "[sweep]\neta_deg = [30.0, 60.0]\n"
    case = work / "c.toml"
    case.write_text(body)
    before = _tree(tmp_path)
    assert main(["run", str(case), "--out", str(out), "--force", *QUICK]) == 2
    _one_line_error(capsys, "is not a safe run name")
    assert _tree(tmp_path) == before


def test_default_name_from_the_file_stem_is_checked(tmp_path, capsys):
    path = tmp_path / "bad name.toml"
    path.write_text('[case]\npipeline = "kinematics"\n')
    assert main(["run", str(path), "--out", str(tmp_path / "runs")]) == 2
    _one_line_error(capsys, "from the file name", "is not a safe run name")
    ok = tmp_path / "good.name-1.toml"
    ok.write_text('[case]\npipeline = "kinematics"\n')
    assert load_case(ok).name == "good.name-1"


def test_export_without_output_writes_inside_the_working_folder(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["export", str(_kin(tmp_path, name="geo")), "--frames", "2"]) == 0
    assert (tmp_path / "geo.fold").is_file()
    assert main(["export", str(_kin(tmp_path, name="../geo", file="bad.toml"))]) == 2
    _one_line_error(capsys, "not a safe run name")


# ---- locks --------------------------------------------------------------------------

def test_second_concurrent_run_is_refused_and_a_stale_lock_is_not(tmp_path, capsys):
    case = _kin(tmp_path)
    out = tmp_path / "runs"
    out.mkdir()
    with runner.run_lock(out, "k"):
        for extra in ([], ["--force"]):
            assert main(["run", str(case), "--out", str(out), *QUICK, *extra]) == 2
            _one_line_error(capsys, "being written by another run", str(os.getpid()))
        assert not (out / "k").exists()
    # a lock file left by a killed run (flock died with it) does not block
    (out / ".k.lock").write_text("999999\n")
    assert main(["run", str(case), "--out", str(out), *QUICK]) == 0
    assert (out / "k" / "summary.json").is_file() and not (out / ".k.lock").exists()


def test_concurrent_sweep_subprocess_holds_the_lock(tmp_path, capsys):
    case = tmp_path / "sw.toml"
    case.write_text('[case]\nname = "sw"\npipeline = "slow"\n[params]\ndelay = 0.3\n'
                    "[sweep]\nx = [1, 2, 3, 4, 5, 6, 7, 8]\n")
    out = tmp_path / "runs"
    spec = ["--import-pipeline", "tests.core.sweep_dummy:Slow"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-m", "origami_core.cli", "run", str(case),
                             "--out", str(out), "--workers", "1", "--quiet", *spec],
                            cwd=ROOT, env=env)
    try:
        deadline = time.time() + 60
        while time.time() < deadline and not list((out / "sw" / "points").glob("*.json")):
            time.sleep(0.05)
        sys.path.insert(0, str(ROOT))
        try:
            code = main(["run", str(case), "--out", str(out), "--workers", "1", "--quiet",
                         "--force", *spec])
        finally:
            sys.path.remove(str(ROOT))
            runner._IMPORTED.clear()
        assert code == 2
        _one_line_error(capsys, "being written by another run")
    finally:
        proc.wait(timeout=120)
    assert proc.returncode == 0
    assert json.loads((out / "sw" / "summary.json").read_text())["sweep_points"] == 8


# ---- staging, --force, filesystem faults ------------------------------------------

def test_staging_is_next_to_the_run_never_in_the_temp_folder(tmp_path, monkeypatch):
    """A first run into an --out on another file system than the temp folder."""
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "no-such-temp"))
    staged = []
    real = runner.stage_dir

    def spy(out, name):
        staged.append(real(out, name))
        return staged[-1]

    monkeypatch.setattr(runner, "stage_dir", spy)
    shm = Path("/dev/shm")
    other_fs = shm.is_dir() and os.access(shm, os.W_OK) and \
        shm.stat().st_dev != tmp_path.stat().st_dev
    out = shm / f"so-{uuid.uuid4().hex}" / "runs" if other_fs else tmp_path / "new" / "runs"
    try:
        assert main(["run", str(_kin(tmp_path)), "--out", str(out), *QUICK]) == 0
        assert (out / "k" / "result.nc").is_file()
        assert staged and all(s.parent == out for s in staged)
        assert sorted(p.name for p in out.iterdir()) == ["k"]
    finally:
        if other_fs:
            shutil.rmtree(out.parent.parent, ignore_errors=True)


def test_force_replaces_only_its_run_and_a_failed_write_keeps_the_old_one(tmp_path, capsys,
                                                                          monkeypatch):
    out = tmp_path / "runs"
    case = _kin(tmp_path)
    assert main(["run", str(case), "--out", str(out), *QUICK]) == 0
    (out / "other").mkdir()
    (out / "other" / "data.txt").write_text("keep")
    (tmp_path / "victim.txt").write_text("keep")
    old = (out / "k" / "summary.json").read_bytes()

    def full(path, ds):
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    monkeypatch.setattr(runner, "write_dataset", full)
    assert main(["run", str(case), "--out", str(out), *QUICK, "--force"]) == 2
    _one_line_error(capsys, "No space left on device")
    assert (out / "k" / "summary.json").read_bytes() == old
    assert sorted(p.name for p in out.iterdir()) == ["k", "other"]  # no staging left
    monkeypatch.undo()
    assert main(["run", str(case), "--out", str(out), *QUICK, "--force"]) == 0
    assert (out / "other" / "data.txt").read_text() == "keep"
    assert (tmp_path / "victim.txt").read_text() == "keep"
    assert sorted(p.name for p in out.iterdir()) == ["k", "other"]


def test_out_is_a_file_or_a_dangling_link(tmp_path, capsys):
    case = _kin(tmp_path)
    (tmp_path / "file").write_text("x")
    assert main(["run", str(case), "--out", str(tmp_path / "file"), *QUICK]) == 2
    _one_line_error(capsys, "is not a folder")
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere")
    assert main(["run", str(case), "--out", str(tmp_path / "dangling"), *QUICK]) == 2
    _one_line_error(capsys, "dangling symbolic link")
    assert (tmp_path / "file").read_text() == "x"


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_read_only_out(tmp_path, capsys):
    out = tmp_path / "ro"
    out.mkdir()
    out.chmod(0o555)
    try:
        assert main(["run", str(_kin(tmp_path)), "--out", str(out), *QUICK]) == 2
        _one_line_error(capsys, "ermission denied")
    finally:
        out.chmod(0o755)


@pytest.mark.parametrize("mask", [0o022, 0o002, 0o077])
def test_outputs_follow_the_umask(tmp_path, mask):
    old = os.umask(mask)
    try:
        assert main(["run", str(_kin(tmp_path)), "--out", str(tmp_path / "runs"), *QUICK]) == 0
    finally:
        os.umask(old)
    run = tmp_path / "runs" / "k"
    assert stat.S_IMODE(run.stat().st_mode) == 0o777 & ~mask
    assert stat.S_IMODE((run / "figures").stat().st_mode) == 0o777 & ~mask
    for f in ("result.nc", "summary.json", "figures/design_space.png"):
        assert stat.S_IMODE((run / f).stat().st_mode) == 0o666 & ~mask, f


# ---- code from case files -------------------------------------------------------------

@pytest.mark.parametrize("pipe", ["os:abort", "this:x", "tests.core.sweep_dummy:Slow",
                                  "builtins:exit"])
def test_a_case_file_imports_nothing(tmp_path, capsys, pipe):
    case = tmp_path / "c.toml"
    case.write_text(f'[case]\nname = "c"\npipeline = "{pipe}"\n')
    assert main(["run", str(case), "--out", str(tmp_path / "runs")]) == 2
    err = _one_line_error(capsys, "not a registered pipeline name", "--import-pipeline")
    assert "Beautiful is better" not in err + capsys.readouterr().out


def test_import_pipeline_option(tmp_path, capsys, monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT))
    monkeypatch.setattr(runner, "_IMPORTED", {})
    case = tmp_path / "c.toml"
    case.write_text('[case]\nname = "c"\npipeline = "slow"\n[params]\nx = 3.0\n')
    assert main(["run", str(case), "--out", str(tmp_path / "runs"), "--import-pipeline",
                 "tests.core.sweep_dummy:Slow"]) == 0
    assert json.loads((tmp_path / "runs" / "c" / "summary.json").read_text())["y"] == 9.0
    for spec, needle in [("os", "must be 'package.module:Class'"),
                         ("no_such_module_x:Y", "cannot import it"),
                         ("os:getcwd", "is not a pipeline class")]:
        assert main(["run", str(case), "--import-pipeline", spec]) == 2
        _one_line_error(capsys, needle)


# ---- malformed input -------------------------------------------------------------------

@pytest.mark.parametrize("body, needle", [
    (b"\x00\x81\xff\xfe binary", "is not UTF-8 text"),
    (b'[case]\npipeline = "kinematics"\n[params]\na = ' + b"[" * 3000 + b"]" * 3000,
     "nested too deeply"),
    (b'[case]\npipeline = "kinematics"\n[params]\na = inf\n', "[params] a = inf m is outside"),
    (b'[case]\npipeline = "kinematics"\n[params]\na = nan\n', "[params] a = nan m is outside"),
    (b'[case]\npipeline = "kinematics"\n[params]\na = 1e308\n', "a = 1e+308 m is outside"),
    (b'[case]\npipeline = "kinematics"\n[params]\nn_theta = 1e308\n', "n_theta = 1e+308"),
    (b'[case]\npipeline = "kinematics"\n[params]\nn_eta = 9223372036854775807\n', "n_eta = "),
    (b'[case]\npipeline = "kinematics"\nparams = 3\n', "unknown key 'params' in [case]"),
    (b'[case]\npipeline = "kinematics"\n[sweep]\nd = { start = "abc", stop = 1, num = 2 }\n',
     "d.start = 'abc' must be a finite number"),
    (b'[case]\npipeline = "heat_shield_trade"\n[params]\nT_cold = 0.0\n',
     "T_cold = 0 K is outside the allowed range (0, 100000] K"),
])
def test_malformed_input_is_one_line(tmp_path, capsys, body, needle):
    case = tmp_path / "c.toml"
    case.write_bytes(body)
    assert main(["run", str(case), "--out", str(tmp_path / "runs"), *QUICK]) == 2
    err = _one_line_error(capsys, needle)
    if b"binary" in body:
        assert str(case) in err
    assert not (tmp_path / "runs" / "c").exists()


def test_unbounded_params_are_all_bounded():
    """Every numeric parameter of every registered pipeline has a finite upper bound."""
    import dataclasses
    import typing

    missing = []
    for name, cls in runner.pipelines().items():
        hints = typing.get_type_hints(cls.Params)
        for f in dataclasses.fields(cls.Params):
            text = str(hints[f.name])
            numeric = ("float" in text or "int" in text) and f.metadata.get("choices") is None
            if numeric and f.metadata.get("hi") is None:
                missing.append(f"{name}.{f.name}")
    assert not missing, missing


def test_scheduler_option_errors_in_one_line(tmp_path, capsys):
    pytest.importorskip("distributed")
    path = tmp_path / "s.toml"
    path.write_text('[case]\nname = "s"\npipeline = "heat_shield"\n'
                    "[sweep]\nT_hot = [383.0, 390.0]\n")
    for address in ("tls://127.0.0.1:9", "http://x", "nonsense"):
        assert main(["run", str(path), "--out", str(tmp_path / "r"), "--scheduler", address,
                     "--quiet"]) == 2
        _one_line_error(capsys, "scheduler")


# ---- the crash sites the issue names ------------------------------------------------

def test_named_crash_sites():
    from acoustics.scenes import rigid_cylinder
    from acoustics.solve import solve_frequency
    from origami_core import Link, MiuraCell
    from origami_core.packing import packing_ratio
    from thermal.constants import PAPER_SHIELD
    from thermal.paper import paper_resistance

    with pytest.raises(ValueError, match="T_hot = 1e"):
        paper_resistance(7, 3, **{**PAPER_SHIELD, "T_hot": 1e100})
    with pytest.raises(ValueError, match="frequency = inf"):
        solve_frequency(rigid_cylinder(0.5), float("inf"))
    tiny = MiuraCell(1e-300, 1e-300, np.deg2rad(60))
    assert np.isfinite(packing_ratio(tiny, Link(np.deg2rad(60), 2e-300)))
    with pytest.raises(ValueError, match="packing ratio is not finite"):
        packing_ratio(tiny, Link(np.deg2rad(60), 0.02))


def test_heat_shield_trade_without_links_runs(tmp_path):
    case = tmp_path / "t.toml"
    case.write_text('[case]\nname = "t"\npipeline = "heat_shield_trade"\n[params]\n'
                    "n_max = 0\nN_max = 4\n")
    assert main(["run", str(case), "--out", str(tmp_path / "runs"), *QUICK]) == 0


def test_acoustic_mesh_guard_refuses_before_meshing(tmp_path, capsys):
    case = tmp_path / "a.toml"
    case.write_text('[case]\nname = "a"\npipeline = "acoustic_cloak"\n[params]\n'
                    "frequency = 5000.0\n")
    t0 = time.perf_counter()
    assert main(["run", str(case), "--out", str(tmp_path / "runs"), *QUICK]) == 2
    assert time.perf_counter() - t0 < 60
    _one_line_error(capsys, "DOF", "GB", "--yes")


def test_help_states_exit_codes(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    out = capsys.readouterr().out
    for code in ("0 ", "2 ", "3 ", "130"):
        assert code in out
    assert "--import-pipeline" in out and "RUNS that module's code" in out


def test_case_error_is_still_case_error():
    assert issubclass(CaseError, ValueError)
