"""Mesh of a Stack, N4B5 sheets, and the solvers against analytic solutions."""

import numpy as np
import pytest

from origami_core import Link, MiuraCell, sway_angle
from origami_core.mechanics import (
    BarHingeModel,
    ConvergenceError,
    SingularStiffnessError,
    mesh_sheet,
    mesh_stack,
    mgdcm,
    newton,
)
from origami_core.mechanics.solvers import solve_linear
from origami_core.stack import Stack

CELL = MiuraCell(0.04, 0.04, np.deg2rad(60))


def test_basic_assembly_mesh_counts():
    """Our mesh: 24 sheet + 32 link nodes (the paper: 60 nodes, 64 triangles; see docs)."""
    m = mesh_stack(Stack.basic_assembly(CELL, Link(np.deg2rad(60), 0.02)), 0.0)
    c = m.counts
    assert (c["nodes"], c["dof"], c["fold_hinges"], c["link_hinges"]) == (56, 168, 14, 16)
    assert c["triangles"] == 104  # 8 link panels x 10 + 4 plain x 2 + 8 links x 2


@pytest.mark.parametrize("eta_deg", [0.0, 30.0, 60.0, 90.0, 120.0, 150.0, 180.0])
def test_link_nodes_and_beta_come_from_the_core(eta_deg):
    st = Stack.basic_assembly(CELL, Link(np.deg2rad(eta_deg), 0.02))
    flat = mesh_stack(st, 0.0)
    for th in np.deg2rad([10.0, 35.0]):
        m = mesh_stack(st, th, check_contact=False)
        lv = st.state(th, check_contact=False).link_vertices
        assert np.allclose(m.model.X0[m.link_nodes], lv, atol=1e-14)
        beta = flat.link_angles(m.model.X0)
        assert np.allclose(beta, sway_angle(CELL, st.link, th), atol=1e-10)
        assert np.isclose(flat.fold_angle(m.model.X0), th, atol=1e-12)


@pytest.mark.parametrize("n,dof", [(20, 1323), (40, 5043)])
def test_n4b5_sheet_sizes_match_merlin(n, dof):
    m = mesh_sheet(CELL, n, n)
    assert m.model.n_dof == dof
    assert m.model.bars.shape[0] == 5 * n * n - (2 * n * n - 2 * n)  # 4 edges + 1 diagonal


def test_refined_mesh_is_consistent():
    m = mesh_stack(Stack.basic_assembly(CELL, Link(np.deg2rad(60), 0.02)), np.deg2rad(30),
                   refine=2)
    K = m.model.stiffness(np.ones(m.model.n_dof, bool)).toarray()
    w = np.linalg.eigvalsh(K)
    assert np.sum(np.abs(w) < 1e-9 * w.max()) == 6


def _von_mises(k=1e3, h=0.3):
    X0 = np.array([[-1.0, 0, 0], [1.0, 0, 0], [0.0, h, 0]])
    model = BarHingeModel(X0=X0, bars=[[0, 2], [1, 2]], k_bar=[k, k],
                          hinges=np.zeros((0, 4), int), k_hinge=[], hinge_kind=[])
    free = np.zeros((3, 3), bool)
    free[2, 1] = True
    return model, free.ravel()


def test_mgdcm_traces_the_von_mises_truss_snap_through():
    """Two-bar truss under a downward apex load: lam(y) = 2 k (L0 - L) y / L exactly,
    through the limit point and past y = 0 (load reversal)."""
    k, h = 1e3, 0.3
    model, free = _von_mises(k, h)
    P = np.zeros(9)
    P[7] = -1.0
    res = mgdcm(model, free, lambda x, dx: P, n_steps=80, lam0=5.0, tol=1e-10)
    y = res.x[:, 2, 1]
    L = np.sqrt(1 + y**2)
    lam_exact = 2 * k * (np.sqrt(1 + h**2) - L) * y / L
    assert np.allclose(res.lam, lam_exact, atol=1e-8 * np.abs(lam_exact).max())
    assert y.min() < -0.1  # went through the snap
    assert res.lam.max() > 0.9 * np.max(lam_exact) and res.lam.min() < 0


def test_newton_single_fold_against_analytic_rotation():
    """A fold of two triangles, one held: a z-force F at unit arm gives K alpha = F cos alpha."""
    X0 = np.array([[0.5, 1.0, 0], [0, 0, 0], [1, 0, 0], [0.5, -1.0, 0]])
    K_h = 2.0
    model = BarHingeModel(X0=X0, bars=[[0, 1], [0, 2], [1, 2], [1, 3], [2, 3]],
                          k_bar=np.full(5, 1e5), hinges=[[0, 1, 2, 3]], k_hinge=[K_h],
                          hinge_kind=[0])
    free = np.zeros((4, 3), bool)
    free[3] = True
    F = 1.5
    f = np.zeros(12)
    f[11] = F
    x, info = newton(model, free.ravel(), f, tol=1e-10)
    alpha = np.arctan2(x[3, 2], -x[3, 1])
    assert np.isclose(K_h * alpha, F * np.cos(alpha), rtol=1e-4)  # bars 1e5 N/m: strain ~1e-5
    assert info.iterations < 20 and info.residual < 1e-10 and alpha > 0.5


def test_unconstrained_structure_raises_singular():
    m = mesh_stack(Stack.basic_assembly(CELL, Link(np.deg2rad(60), 0.02)), np.deg2rad(30))
    with pytest.raises(SingularStiffnessError, match="not constrained"):
        solve_linear(m.model, np.ones(m.model.n_dof, bool), np.ones(m.model.n_dof))


def test_non_converging_step_raises_with_cause():
    model, free = _von_mises()
    P = np.zeros(9)
    P[7] = -1.0
    with pytest.raises(ConvergenceError, match="did not converge"):
        mgdcm(model, free, lambda x, dx: P, n_steps=5, lam0=50.0, max_iter=1, max_cuts=1, tol=1e-14)
    res = mgdcm(model, free, lambda x, dx: P, n_steps=5, lam0=50.0, max_iter=1, max_cuts=1,
                tol=1e-14,
                on_failure="stop")
    assert not res.converged and "did not converge" in res.message
    assert np.all(np.isfinite(res.x))


def test_negative_stiffness_rejected():
    with pytest.raises(ValueError, match="k_bar"):
        BarHingeModel(X0=np.eye(3), bars=[[0, 1]], k_bar=[-1.0], hinges=np.zeros((0, 4), int),
                      k_hinge=[], hinge_kind=[])


def test_three_layer_stack_meshes_without_coincident_nodes_and_folds():
    """Stack.uniform staggers the link sites by gap parity (v = 1/3, 2/3), so the links
    above and below the middle layer are embedded at distinct points: every node is
    distinct (3 x 49 lattice + 4 x 36 link nodes), the stress-free mesh has exactly the six
    rigid-body zero modes, and one MGDCM increment of the paper's folding set-up (bottom
    supports, -x loads on the i = nx edges of the bottom and top layers) converges and
    folds all three layers, the links staying near the rigid beta(theta)."""
    from scipy.spatial import cKDTree

    from origami_core.mechanics.folding import folding_setup

    st = Stack.uniform(CELL, Link(np.deg2rad(60), 0.02), 3, 6, 6)  # 3 x 3 cells per layer
    m = mesh_stack(st, 0.0)
    X = m.model.X0
    assert len(st.sites) == 36 and m.model.n_nodes == 3 * 49 + 4 * 36
    assert len(cKDTree(X).query_pairs(1e-6 * CELL.a)) == 0
    w = np.linalg.eigvalsh(m.model.stiffness(np.ones(m.model.n_dof, bool)).toarray())
    assert np.sum(np.abs(w) < 1e-9 * w.max()) == 6
    theta0 = np.deg2rad(5.0)
    s = folding_setup(st, theta0=theta0)
    r = mgdcm(s.mesh.model, s.free, s.load, n_steps=1, lam0=0.05, tol=1e-8)
    assert r.converged and r.residuals[-1] < 1e-8 and r.iterations[-1] <= 10
    x = r.x[-1]
    assert all(s.mesh.fold_angle(x, layer=k) > theta0 for k in range(3))
    beta_rigid = sway_angle(CELL, st.link, s.mesh.fold_angle(x))
    assert np.abs(s.mesh.link_angles(x) - beta_rigid).max() < np.deg2rad(1.0)
