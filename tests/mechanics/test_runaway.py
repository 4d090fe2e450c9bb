"""The runaway elastic paths of issue 13: the eta = 90 deg path with the sheets at 0.5 E0
jumped, 168 increments in, from the snapped-back state (beta ~ 24 deg) to the upright-link
branch (beta ~ 82 deg) in one 22-iteration corrector and then unfolded back through flat
into negative folding forces (-197 N).  The branch-jump check of the step control
(mgdcm max_jump, folding.MAX_JUMP) rejects such an increment and halves the step; a path
that still leaves the branch or stops short is flagged."""

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
import xarray as xr

from origami_core import Link, MiuraCell
from origami_core.mechanics import mgdcm
from origami_core.mechanics.figures import folding_paths_figure, load_displacement_figure
from origami_core.mechanics.folding import FoldPath, fold_path, folding_setup
from origami_core.mechanics.materials import MYLAR, PAPERBOARD
from origami_core.stack import Stack

CELL = MiuraCell(0.04, 0.04, np.deg2rad(60.0))


@pytest.fixture(scope="module")
def soft_sheet_paths():
    st = Stack.basic_assembly(CELL, Link(np.pi / 2, 0.02, 0.01, 0.6e-3))
    setup = folding_setup(st, sheet=PAPERBOARD.scaled(0.5), link=MYLAR, supports="edge",
                          perturb="edges_bottom", beta0=np.deg2rad(88.0))
    kw = dict(n_steps=200, lam0=0.05, theta_max=np.deg2rad(70.0))
    return fold_path(setup, max_jump=None, **kw), fold_path(setup, **kw)


def test_unchecked_step_control_jumps_branch_and_is_flagged(soft_sheet_paths):
    old, _ = soft_sheet_paths
    assert old.left_branch()
    assert np.rad2deg(np.abs(np.diff(old.beta)).max()) > 40.0  # the jump of issue 13
    assert not old.ok


def test_branch_jump_check_keeps_the_path_on_its_branch(soft_sheet_paths):
    old, new = soft_sheet_paths
    assert new.path.converged and not new.left_branch() and new.ok
    assert new.path.stats["jumps"] >= 1  # the jumping increment was rejected and halved
    assert np.rad2deg(np.abs(np.diff(new.beta)).max()) < 5.0
    assert new.lam[1:].min() > 0.0
    # the limit point (what the E study reports) is the same on both
    assert new.transition_increment() == old.transition_increment()
    k = new.transition_increment()
    assert new.theta[k] == pytest.approx(old.theta[k], abs=1e-12)


def test_negative_force_is_leaving_the_branch(soft_sheet_paths):
    fp = soft_sheet_paths[1]
    lam = fp.lam.copy()
    lam[-1] = -1.0
    flipped = FoldPath(theta=fp.theta, beta=fp.beta, beta_spread=fp.beta_spread,
                       beta_rigid=fp.beta_rigid, lam=lam, delta=fp.delta, path=fp.path)
    assert flipped.left_branch() and not flipped.ok


def test_max_jump_is_validated():
    with pytest.raises(ValueError, match="max_jump"):
        mgdcm(None, np.ones(9, bool), lambda x, dx: np.zeros(9), max_jump=0.0)


def test_flagged_paths_are_drawn_grey_and_dashed():
    n = 5
    ds = xr.Dataset(
        {v: (("path", "step"), np.tile(np.linspace(0, 1, n), (2, 1)))
         for v in ("theta", "beta", "beta_rigid", "force", "delta")},
        coords={"path": ["ok", "bad"], "step": np.arange(n)})
    ds["converged"] = ("path", [True, False])
    ds["left_branch"] = ("path", [False, True])
    for fig in (folding_paths_figure(ds), load_displacement_figure(ds)):
        lines = {ln.get_label(): ln for ln in fig.axes[0].get_lines()}
        bad = [ln for lab, ln in lines.items() if lab.startswith("bad")]
        good = [ln for lab, ln in lines.items() if lab.startswith("ok")]
        assert bad and "not converged, left branch" in bad[0].get_label()
        assert bad[0].get_linestyle() == "--" and bad[0].get_color() == "0.6"
        assert good[0].get_linestyle() == "-"
