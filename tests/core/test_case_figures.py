"""Each kinematics case's figures show that case: no two cases write an identical figure."""

import hashlib
import itertools
from pathlib import Path

import pytest

from origami_core.cases import load_case
from origami_core.runner import run_case

ROOT = Path(__file__).resolve().parents[2]
KINEMATICS_CASES = sorted(p for p in (ROOT / "cases").glob("*.toml")
                          if load_case(p).pipeline == "kinematics" and not load_case(p).sweep)


@pytest.mark.slow
def test_every_kinematics_case_writes_its_own_figures(tmp_path):
    """basic_assembly, packing_d2a and packing_eta160 share the grids of their maps; each
    figure marks the case's own design point, so every figure of one case differs from the
    same figure of every other case (byte for byte)."""
    assert len(KINEMATICS_CASES) >= 3
    digests = {}
    for path in KINEMATICS_CASES:
        run = run_case(path, out=tmp_path, quick=True, progress=False,
                       params_override=dict(n_eta=19, n_d=6, n_gamma=6, n_theta=31))
        digests[path.stem] = {f.name: hashlib.sha256(f.read_bytes()).hexdigest()
                              for f in (run / "figures").glob("*.png")}
    for a, b in itertools.combinations(digests, 2):
        assert set(digests[a]) == set(digests[b])
        same = [n for n in digests[a] if digests[a][n] == digests[b][n]]
        assert not same, f"{a} and {b} write identical {same}"
