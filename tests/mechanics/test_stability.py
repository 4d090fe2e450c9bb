"""Stress tests of the mechanics near the singular configurations: eta -> 90 deg and the
flat state."""

import numpy as np
import pytest

from origami_core import Link, MiuraCell
from origami_core.mechanics import SingularStiffnessError
from origami_core.mechanics.folding import fold_path, folding_setup
from origami_core.mechanics.stiffness import locked_stiffness
from origami_core.stack import Stack

CELL = MiuraCell(0.04, 0.04, np.deg2rad(60.0))
TH = np.deg2rad(45.0)


def test_locked_stiffness_is_continuous_as_eta_approaches_90_from_the_flat_foldable_side():
    K90 = np.array(list(locked_stiffness(CELL, Link(np.pi / 2, 0.02), TH)))
    for d in (1e-3, 1e-6):
        K = np.array(list(locked_stiffness(CELL, Link(np.deg2rad(90.0 - d), 0.02), TH)))
        assert np.all(np.isfinite(K)) and np.all(K > 0)
        assert np.max(np.abs(K / K90 - 1)) < 1e-3
    # just above 90 deg the design self-locks at 0.26 deg (Stack past its locking angle at
    # theta = 45 deg): a different, interpenetrating state, flagged by the stiffness case
    K = np.array(list(locked_stiffness(CELL, Link(np.deg2rad(90.001), 0.02), TH)))
    assert np.all(np.isfinite(K)) and np.all(K > 0)


def test_locked_in_plane_stiffness_vanishes_as_theta_squared_near_flat():
    """A flat locked assembly has no first-order resistance to x loads: K_x ~ theta^2
    (measured log-slope 2.00); exactly flat is a mechanism and raises, naming it."""
    th = np.deg2rad([0.01, 0.1])
    Kx = np.array([locked_stiffness(CELL, Link(np.deg2rad(56.0), 0.02), t).K_x for t in th])
    slope = np.diff(np.log(Kx))[0] / np.diff(np.log(th))[0]
    assert abs(slope - 2.0) < 0.02
    with pytest.raises(SingularStiffnessError, match="not constrained"):
        locked_stiffness(CELL, Link(np.deg2rad(56.0), 0.02), 1e-6)


def test_locked_stiffness_stays_finite_near_the_flat_folded_state():
    K = [list(locked_stiffness(CELL, Link(np.deg2rad(56.0), 0.02), np.deg2rad(t)))
         for t in (89.9, 89.999)]
    assert np.all(np.isfinite(K)) and np.all(np.array(K) > 0)
    assert abs(K[1][2] / K[0][2] - 1) < 0.01  # K_z converges as theta -> 90 deg


@pytest.mark.parametrize("eta_deg", [89.9, 89.99, 90.1])
def test_folding_paths_next_to_the_double_branch_converge(eta_deg):
    st = Stack.basic_assembly(CELL, Link(np.deg2rad(eta_deg), 0.02, 0.01, 0.6e-3))
    fp = fold_path(folding_setup(st, theta0=np.deg2rad(2.0)), n_steps=60, lam0=0.2,
                   theta_max=np.deg2rad(40.0))
    assert fp.path.converged
    assert np.all(np.isfinite(fp.beta)) and np.all(np.isfinite(fp.lam))
    assert fp.theta[-1] > np.deg2rad(15.0)
