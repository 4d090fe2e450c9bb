"""k-Wave cross-check (optional extra 'kwave'; skipped where k-wave-python is absent)."""

import importlib.util
import subprocess
import sys

import pytest

pytestmark = [pytest.mark.requires_kwave,
              pytest.mark.skipif(importlib.util.find_spec("kwave") is None,
                                 reason="k-wave-python (extra 'kwave') not installed")]


def test_import_attempts_no_download():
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


def test_cylinder_kwave_vs_fem():
    from acoustics.kwave_check import cylinder_check

    r = cylinder_check(ppw=8)
    assert r["incident_error"] < 0.01  # the same line sources in both solvers
    # dense inclusion (ratio 100) on an 8-points-per-wavelength grid: ~20 % (benchmarks)
    assert r["error"] < 0.3


@pytest.mark.slow
def test_object_scene_kwave_vs_fem():
    from acoustics.kwave_check import object_check

    r = object_check(ppw=8)
    assert r["s_object_kwave"] == pytest.approx(r["s_object_fem"], rel=0.05)
    assert r["field_difference"] < 0.25
