"""k-Wave cross-check (optional extra 'kwave').

The tests that need k-wave-python take the ``kwave`` fixture: it skips them where the
package is absent, or fails them when ``SPACED_ORIGAMI_REQUIRE_KWAVE=1`` (CI's second
environment, tools/ci_kwave.sh), so that environment cannot pass by skipping.
"""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from acoustics.kwave_check import available, slit_cloak_budget
from origami_core.validation import ParameterError

REQUIRE_ENV = "SPACED_ORIGAMI_REQUIRE_KWAVE"
ROOT = Path(__file__).resolve().parents[2]


def kwave_gate(found: bool, environ) -> tuple[str, str] | None:
    """What a k-Wave test does: None (run), ("skip", why) or ("fail", why)."""
    value = environ.get(REQUIRE_ENV, "")
    if value not in ("", "0", "1"):
        return "fail", f"{REQUIRE_ENV} = {value!r} is not one of '', '0', '1'"
    if found:
        return None
    if value == "1":
        return "fail", f"k-wave-python (extra 'kwave') is not installed and {REQUIRE_ENV}=1"
    return "skip", "k-wave-python (extra 'kwave') not installed"


@pytest.fixture
def kwave():
    verdict = kwave_gate(available(), os.environ)
    if verdict is not None:
        action, why = verdict
        if action == "fail":
            pytest.fail(why, pytrace=False)
        pytest.skip(why)


def test_kwave_gate():
    assert kwave_gate(True, {}) is None
    assert kwave_gate(True, {REQUIRE_ENV: "1"}) is None
    assert kwave_gate(False, {})[0] == "skip"
    assert kwave_gate(False, {REQUIRE_ENV: "0"})[0] == "skip"
    assert kwave_gate(False, {REQUIRE_ENV: "1"})[0] == "fail"
    action, why = kwave_gate(True, {REQUIRE_ENV: "yes"})
    assert action == "fail" and REQUIRE_ENV in why and "'yes'" in why


HIDE_KWAVE = """\
import importlib.util

_find_spec = importlib.util.find_spec


def find_spec(name, package=None):
    return None if name == "kwave" else _find_spec(name, package)


importlib.util.find_spec = find_spec
"""


@pytest.mark.slow  # a pytest subprocess, 5-18 s; CI's k-Wave environment runs it (-m "")
def test_require_switch_fails_where_kwave_is_missing(tmp_path):
    # a pytest run in which k-wave-python looks absent (a plugin hides it, so this works
    # in either environment): with the switch the k-Wave test errors instead of skipping
    (tmp_path / "hide_kwave.py").write_text(HIDE_KWAVE)
    env = {**os.environ, REQUIRE_ENV: "1",
           "PYTHONPATH": os.pathsep.join(filter(None, [str(tmp_path),
                                                       os.environ.get("PYTHONPATH")]))}
    node = "tests/acoustics/test_kwave.py::test_import_attempts_no_download"
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "hide_kwave",
                        "-p", "no:cacheprovider", node],
                       cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 1, r.stdout[-2000:] + r.stderr[-2000:]
    assert "1 error" in r.stdout and "skipped" not in r.stdout
    assert f"{REQUIRE_ENV}=1" in r.stdout


def test_slit_cloak_budget_counts():
    # the grid and step count written out from the FEM box of the slit design
    # (SceneLayout margins 1.9 m, 0.3 m pad, 0.6 m of ground, 20 PML cells)
    from acoustics.cloak import CloakSpec, derive_design
    from acoustics.constants import C0

    des = derive_design(CloakSpec(opening="slit", cell_model="formula"), build_stack=False)
    dx, cfl = 1e-3, 0.1
    r = slit_cloak_budget(dx, cfl, design=des, ns_per_cell_step=100.0)
    wx = 2 * (des.cmap.w + 1.9) + 2 * 0.3
    wy = (des.cmap.H2 + 1.9) + 0.6 + 2 * 0.3
    assert r["grid"] == (int(np.ceil(wx / dx)) + 41, int(np.ceil(wy / dx)) + 41)
    assert r["cells_per_slit"] == pytest.approx(8.0) and r["cells_per_plate"] == pytest.approx(3)
    assert r["dt"] == pytest.approx(cfl * dx / C0, rel=1e-12)
    # tone burst 8 tau = 8 * 1.5 / f0, then two transits of the padded grid's diagonal
    diag = np.hypot((r["grid"][0] - 1) * dx, (r["grid"][1] - 1) * dx)
    assert r["t_end"] == pytest.approx(8 * 1.5 / 300 + 2 * diag / C0, rel=1e-12)
    assert r["Nt"] == int(np.ceil(r["t_end"] / r["dt"]))
    assert all(n >= m for n, m in zip(r["fft_grid"], r["grid"], strict=True))
    assert r["fft_cells"] < 1.05 * r["cells"]
    assert r["estimate_s"] == pytest.approx(r["Nt"] * r["fft_cells"] * 100e-9)
    with pytest.raises(ParameterError, match="dx"):
        slit_cloak_budget(0.0)
    with pytest.raises(ParameterError, match="cfl"):
        slit_cloak_budget(1e-3, cfl=1.5)


@pytest.mark.requires_kwave
def test_import_attempts_no_download(kwave):
    # in a fresh interpreter with every socket refused, the guarded import still works
    code = (
        "import socket\n"
        "def refuse(*a, **k):\n"
        "    raise AssertionError('network access attempted')\n"
        "socket.socket.connect = refuse\n"
        "socket.create_connection = refuse\n"
        "from acoustics.kwave_check import import_kwave\n"
        "m = import_kwave()\n"
        "assert 'solver' in m\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]


@pytest.mark.requires_kwave
def test_step_time(kwave):
    from acoustics.kwave_check import step_time

    r = step_time((64, 48), dx=0.01, n_steps=5)
    assert r["n_steps"] == 5 and r["cells"] == 64 * 48
    assert 0 < r["step_s"] < 10 and np.isfinite(r["ns_per_cell_step"])
    with pytest.raises(ParameterError, match="shape"):
        step_time((30, 48))


@pytest.mark.requires_kwave
def test_cylinder_kwave_vs_fem(kwave):
    from acoustics.kwave_check import cylinder_check

    r = cylinder_check(ppw=8)
    assert r["incident_error"] < 0.01  # the same line sources in both solvers
    # dense inclusion (ratio 100) on an 8-points-per-wavelength grid: ~20 % (benchmarks)
    assert r["error"] < 0.3


@pytest.mark.requires_kwave
@pytest.mark.slow
def test_object_scene_kwave_vs_fem(kwave):
    from acoustics.kwave_check import object_check

    r = object_check(ppw=8)
    assert r["s_object_kwave"] == pytest.approx(r["s_object_fem"], rel=0.05)
    assert r["field_difference"] < 0.25
