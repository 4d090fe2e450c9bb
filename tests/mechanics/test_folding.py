"""Folding paths of the double-branch design (eta = 90 deg) from its flat sway state."""

import numpy as np
import pytest

from origami_core import Link, MiuraCell
from origami_core.mechanics.folding import fold_path, folding_setup, miura_misfit
from origami_core.mechanics.materials import MYLAR, PAPERBOARD
from origami_core.stack import Stack

CELL = MiuraCell(0.04, 0.04, np.deg2rad(60.0))
ST90 = Stack.basic_assembly(CELL, Link(np.pi / 2, 0.02, 0.01, 0.6e-3))


def test_sway_start_is_stress_free_and_on_the_sway_branch():
    """At theta = 0 every beta is a rigid state (Special Case 3): the mesh built there has
    zero internal force, and its links stand at beta0."""
    setup = folding_setup(ST90, beta0=np.deg2rad(80.0))
    m = setup.mesh
    f = m.model.internal_force(m.model.X0)
    assert np.max(np.abs(f)) < 1e-12
    assert np.allclose(np.rad2deg(m.link_angles(m.model.X0)), 80.0, atol=1e-9)
    assert m.fold_angle(m.model.X0) < 1e-12


def test_scaling_both_moduli_scales_the_load_and_keeps_the_path():
    """Exact similarity: every stiffness of Eqs. FBStiffness/BarArea is proportional to E,
    so scaling both materials by s (and the load step with it) gives the same states at
    s times the load.  Hence the paper's E dependence (Fig. FoldingPaths(c, i)) cannot come
    from scaling both moduli together; the case scales the sheets only."""
    paths = []
    for s in (1.0, 2.0):
        setup = folding_setup(ST90, sheet=PAPERBOARD.scaled(s), link=MYLAR.scaled(s),
                              beta0=np.deg2rad(88.0))
        paths.append(fold_path(setup, n_steps=40, lam0=0.05 * s, theta_max=np.deg2rad(60)))
    a, b = paths
    assert a.theta.size == b.theta.size == 41
    assert np.max(np.abs(a.theta - b.theta)) < 1e-7
    assert np.max(np.abs(a.beta - b.beta)) < 1e-7
    assert np.allclose(b.lam[1:], 2.0 * a.lam[1:], rtol=1e-7)


def test_transition_is_the_force_peak_before_the_links_lie_down():
    setup = folding_setup(ST90, beta0=np.deg2rad(88.0))
    fp = fold_path(setup, n_steps=260, lam0=0.05, theta_max=np.deg2rad(60))
    tr = fp.transition()
    assert tr is not None
    theta_c, force_c = tr
    k = int(np.argmax(fp.beta < np.pi / 4))
    assert force_c == pytest.approx(fp.lam[: k + 1].max())
    # full-run value 38.3 deg (docs/mechanics.md): far from the rigid corner at 0 deg
    assert 30.0 < np.rad2deg(theta_c) < 45.0
    assert fp.beta[0] == pytest.approx(np.deg2rad(88.0))


@pytest.mark.parametrize("kw, match", [
    (dict(beta0=np.deg2rad(88.0), theta0=np.deg2rad(2.0)), "needs theta0 = 0"),
    (dict(beta0=0.0), r"must be in \(0, 180\)"),
    (dict(beta0=np.pi), r"must be in \(0, 180\)"),
])
def test_bad_sway_start_is_refused(kw, match):
    with pytest.raises(ValueError, match=match):
        folding_setup(ST90, **kw)


def test_sway_start_needs_a_double_branch_design():
    st = Stack.basic_assembly(CELL, Link(np.deg2rad(60.0), 0.02, 0.01, 0.6e-3))
    with pytest.raises(ValueError, match="eta = 0, 90 or 180"):
        folding_setup(st, beta0=np.deg2rad(88.0))


def test_miura_misfit_is_zero_for_any_rigid_placement_of_a_rigid_state():
    """Second route: the misfit is invariant to rotation/translation and vanishes on the
    core's rigid states at any fold angle; 1 mm of noise gives about 1 mm / a."""
    from scipy.spatial.transform import Rotation

    st = Stack.basic_assembly(CELL, Link(np.deg2rad(60.0), 0.02))
    rng = np.random.default_rng(3)
    for th in np.deg2rad([5.0, 33.0, 71.0]):
        m = folding_setup(st, theta0=th).mesh
        R = Rotation.random(random_state=rng).as_matrix()
        X = m.model.X0 @ R.T + rng.normal(size=3)
        assert miura_misfit(m, X) < 1e-7
        assert miura_misfit(m, X, layer=1) < 1e-7
    noisy = m.model.X0 + rng.normal(0.0, 1e-3, m.model.X0.shape)
    assert 0.5e-3 / 0.04 < miura_misfit(m, noisy) < 1.8e-3 / 0.04


def test_miura_misfit_rejects_a_missing_layer():
    m = folding_setup(ST90, beta0=np.deg2rad(88.0)).mesh
    with pytest.raises(ValueError, match="layer = 2"):
        miura_misfit(m, m.model.X0, layer=2)
