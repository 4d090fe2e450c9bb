"""The fast paths: upper-triangle assembly, dense/banded/SuperLU factorisations, tangent reuse,
stress stiffness, and the flat-state buckling analysis (docs/mechanics.md, "Folding paths")."""

import numpy as np
import pytest

from origami_core import Link, MiuraCell
from origami_core.mechanics import SingularStiffnessError, mesh_sheet, mgdcm
from origami_core.mechanics.elements import HINGE_BLOCKS, dihedral_angles, dihedral_blocks
from origami_core.mechanics.folding import (
    flat_buckling,
    folding_setup,
    folding_supports,
    rigid_velocity,
)
from origami_core.mechanics.linalg import factorize_data
from origami_core.stack import Stack

CELL = MiuraCell(0.04, 0.04, np.deg2rad(60))


def _folding_sheet(n):
    """An n x n-panel sheet pre-folded 5 deg with the paper's edge supports and unit -x
    folding loads on its i = n edge: (mesh, free mask, load (n_nodes, 3))."""
    m = mesh_sheet(CELL, n, n, theta=np.deg2rad(5.0))
    free, load_nodes = folding_supports(m)
    P = np.zeros((m.model.n_nodes, 3))
    P[load_nodes, 0] = -1.0
    return m, free, P


def _sheet_state(n=8):
    m = mesh_sheet(CELL, n, n, theta=np.deg2rad(20))
    rng = np.random.default_rng(3)
    x = m.model.X0 + 1e-5 * rng.normal(size=m.model.X0.shape)
    free = np.ones(m.model.n_dof, bool)
    free[[0, 1, 2, 4, 5, 8]] = False
    return m, x, free


def test_upper_triangle_assembly_equals_dense_element_sum():
    """Scatter of 3x3 upper node blocks = plain sum of the full 12x12 / 6x6 element matrices."""
    m, x, free = _sheet_state(4)
    M = m.model
    _, K = M.force_and_tangent(x, free)
    from origami_core.mechanics.elements import bar_lengths

    L, gL, hL = bar_lengths(x, M.bars, 2)
    phi, gp, hp = dihedral_angles(x, M.hinges, 2)
    sb = M.k_bar * (L - M.L0)
    sh = M.k_hinge * (np.mod(phi - M.phi0 + np.pi, 2 * np.pi) - np.pi)
    D = np.zeros((M.n_dof, M.n_dof))
    for dofs, k, g, s, H in ((M._bar_dofs, M.k_bar, gL, sb, hL),
                             (M._hinge_dofs, M.k_hinge, gp, sh, hp)):
        Ke = k[:, None, None] * g[:, :, None] * g[:, None, :] + s[:, None, None] * H
        np.add.at(D, (dofs[:, :, None], dofs[:, None, :]), Ke)
    D = D[np.ix_(free, free)]
    assert np.allclose(K.toarray(), D, atol=1e-12 * np.abs(D).max())


def test_dihedral_blocks_are_the_hessian_blocks():
    rng = np.random.default_rng(7)
    x = rng.normal(size=(40, 3))
    h = np.stack([rng.choice(40, 4, replace=False) for _ in range(15)])
    _, g, H = dihedral_angles(x, h, 2)
    phi, gT, blocks = dihedral_blocks(np.ascontiguousarray(x.T), h)
    assert np.allclose(gT.T, g)
    H5 = H.reshape(-1, 4, 3, 4, 3)
    for q, (p, r) in enumerate(HINGE_BLOCKS):
        assert np.allclose(np.moveaxis(blocks[q], -1, 0), H5[:, p, :, r, :], atol=1e-9)
    assert np.allclose(H5[:, 0, :, 3, :], 0.0)  # the wing-wing block vanishes


@pytest.mark.parametrize("method", ["dense", "banded", "superlu"])
def test_factorisations_agree_and_solve(method):
    m, x, free = _sheet_state(8)
    f, data, asm = m.model.force_and_tangent_data(x, free)
    data = data.copy()
    data[asm.rows == asm.cols] += 1.0  # the stress-free sheet is a mechanism: make K regular
    K = asm.csc(data)
    b = np.random.default_rng(0).normal(size=(asm.n_free, 2))
    fac = factorize_data(asm, data, method=method)
    u = fac.solve(b)
    assert np.abs(K @ u - b).max() < 1e-9 * np.abs(b).max()
    ref = factorize_data(asm, data, method="superlu").solve(b)
    assert np.allclose(u, ref, rtol=1e-6, atol=1e-9 * np.abs(ref).max())


def test_indefinite_tangent_falls_back_to_lu():
    m, x, free = _sheet_state(8)
    f, data, asm = m.model.force_and_tangent_data(x, free)
    data = data.copy()
    d = asm.rows == asm.cols
    data[d] += np.where(np.arange(d.sum()) % 7 == 0, -50.0, 1.0)
    for method in ("dense", "banded"):
        fac = factorize_data(asm, data, method=method)
        assert fac.positive_definite is False
        b = np.ones(asm.n_free)
        assert np.abs(asm.csc(data) @ fac.solve(b) - b).max() < 1e-8


@pytest.mark.parametrize("method", ["dense", "banded", "superlu"])
def test_unconstrained_mechanism_is_singular_for_every_method(method):
    m = mesh_sheet(CELL, 4, 4, theta=np.deg2rad(20))
    free = np.ones(m.model.n_dof, bool)
    _, data, asm = m.model.force_and_tangent_data(m.model.X0, free, geometric=False)
    with pytest.raises(SingularStiffnessError, match="not constrained"):
        factorize_data(asm, data, method=method)


def test_geometric_stiffness_is_tangent_minus_material():
    m, x, free = _sheet_state(4)
    M = m.model
    _, Kt = M.force_and_tangent(x, free)
    _, Km = M.force_and_tangent(x, free, geometric=False)
    from origami_core.mechanics.elements import bar_lengths

    sb = M.k_bar * (bar_lengths(x, M.bars)[0] - M.L0)
    phi = dihedral_angles(x, M.hinges)[0]
    sh = M.k_hinge * (np.mod(phi - M.phi0 + np.pi, 2 * np.pi) - np.pi)
    Ks = M.geometric_stiffness(x, free, sb, sh)
    assert abs(Kt - Km - Ks).max() < 1e-9 * abs(Kt).max()


def test_mgdcm_methods_give_the_same_path_and_reuse_the_tangent():
    """Dense, banded and SuperLU factorisations trace the same sheet path; one assembly per
    increment is saved by reusing the converged tangent as the next predictor's."""
    m, free, P = _folding_sheet(6)
    paths = [mgdcm(m.model, free, lambda x, dx: P.ravel(), n_steps=6, lam0=0.01,
                   tol=1e-7, method=meth) for meth in ("dense", "banded", "superlu")]
    for p in paths[1:]:
        assert np.allclose(p.x, paths[0].x, atol=1e-9) and np.allclose(p.lam, paths[0].lam)
    st = paths[1].stats
    assert st["assemblies"] == st["tangents"] + 1  # predictor tangents are reused
    assert st["cholesky"] == st["tangents"]  # a stable path: every tangent positive definite


def test_rigid_velocity_is_the_core_folding_direction():
    """At theta = 0 only the odd-j vertices move, along z (H = a sin(gamma) sin(theta))."""
    st = Stack.basic_assembly(CELL, Link(np.deg2rad(60), 0.02))
    s = folding_setup(st, theta0=0.0)
    V = rigid_velocity(s)
    ij = s.mesh.layer_vertex_ij[0]
    v = V[s.mesh.layer_vertex_nodes[0]]
    odd = ij[:, 1] % 2 == 1
    assert np.allclose(v[~odd], 0.0, atol=1e-4)
    assert np.allclose(np.abs(v[odd, 2]), CELL.a * np.sin(CELL.gamma), rtol=1e-4)
    assert np.allclose(v[odd, :2], 0.0, atol=1e-4)


def test_flat_state_buckles_first_into_a_non_miura_mode():
    """Why the exactly flat start does not fold as a Miura (docs/mechanics.md): the pure
    Miura folding field loses stability at a folding force ~5x the first buckling load of
    the flat assembly, whose mode is only partly Miura (we get lam1 = 0.37 N per load node,
    a Miura Rayleigh quotient of 1.86 N and an overlap of 0.70; the paper gives no number)."""
    st = Stack.basic_assembly(CELL, Link(np.deg2rad(60), 0.02))
    fb = flat_buckling(folding_setup(st, theta0=0.0, supports="edge"))
    assert fb.load_factor[0] > 0 and np.all(np.diff(fb.load_factor) > 0)
    assert fb.miura_load > 3.0 * fb.load_factor[0]
    assert fb.miura_overlap[0] < 0.9
    # the Miura field is a kinematically admissible mode: its Rayleigh quotient bounds lam1
    assert fb.miura_load >= fb.load_factor[0]


def test_mesh_refinement_trend_of_eta_star_and_K_star():
    """docs/mechanics.md, Mesh: refining the panels lowers K* monotonically (6.06e3, 5.54e3,
    4.31e3 N/m for refine 1, 2, 3) and moves eta* down (63.2, 62.0, 51.3 deg): the locked
    stiffness is not mesh-converged at the paper's mesh size."""
    from origami_core.mechanics.stiffness import eta_sweep, isotropic_point

    eta = np.deg2rad(np.arange(48.0, 68.0, 1.0))
    stars = []
    for r in (1, 2, 3):
        C = eta_sweep(CELL, eta, np.deg2rad(45.0), 0.02, refine=r)
        stars.append(isotropic_point(eta, 1 / C[:, 0, 0], 1 / C[:, 1, 1]))
    K = np.array([s.K for s in stars])
    e = np.rad2deg([s.eta for s in stars])
    assert np.all(np.diff(K) < 0) and np.all(np.diff(e) < 0)
    assert K[2] / K[0] < 0.8 and e[0] - e[2] > 5.0


def test_fast_force_equals_element_route():
    """model.force (the assembly's stacked kernel + sparse gather) = internal_force (the
    public element functions bar_lengths / dihedral_angles) on a stressed sheet."""
    m, x, _ = _sheet_state(6)
    f_fast = m.model.force(x)
    f_ref = m.model.internal_force(x)
    assert np.abs(f_fast - f_ref).max() < 1e-12 * np.abs(f_ref).max()


def test_reused_factorisation_buffers_are_per_slot():
    """factorize_data(reuse_buffer=slot): a factorisation stays valid while another slot is
    factorised, and a fresh one of the same slot replaces it (no stale solves)."""
    m, x, free = _sheet_state(8)
    _, data, asm = m.model.force_and_tangent_data(x, free)
    d1 = data.copy()
    d1[asm.rows == asm.cols] += 1.0
    d2 = data.copy()
    d2[asm.rows == asm.cols] += 3.0
    b = np.random.default_rng(1).normal(size=asm.n_free)
    for method in ("dense", "banded"):
        f1 = factorize_data(asm, d1, method=method, reuse_buffer="a")
        factorize_data(asm, d2, method=method, reuse_buffer="b")
        assert np.abs(asm.csc(d1) @ f1.solve(b) - b).max() < 1e-8 * np.abs(b).max()
        f2 = factorize_data(asm, d2, method=method, reuse_buffer="a")
        assert np.abs(asm.csc(d2) @ f2.solve(b) - b).max() < 1e-8 * np.abs(b).max()


def test_modified_corrector_follows_the_newton_path_with_fewer_factorisations():
    """corrector="modified" (chord steps on the factorisation in use, undone when they
    contract by less than refresh_rate) solves the same constraint as the Newton corrector:
    the same increments to within 100 tol (relative to the path's largest displacement),
    with fewer factorisations; and it traces the exact von Mises snap-through."""
    m, free, P = _folding_sheet(6)
    tol = 1e-8
    r = {c: mgdcm(m.model, free, lambda x, dx: P.ravel(), n_steps=20, lam0=0.01,
                  tol=tol, corrector=c) for c in ("newton", "modified")}
    newton, mod = r["newton"], r["modified"]
    assert mod.converged and mod.n_increments == newton.n_increments == 20
    u = np.abs(newton.x[-1] - newton.x[0]).max()
    assert np.abs(mod.x - newton.x).max() < 100 * tol * u
    assert np.abs(mod.lam - newton.lam).max() < 100 * tol * np.abs(newton.lam).max()
    assert mod.stats["tangents"] < newton.stats["tangents"] and mod.stats["forces"] > 0
    # the von Mises truss through its limit point: lam(y) = 2 k (L0 - L) y / L exactly
    from origami_core.mechanics import BarHingeModel

    k, h = 1e3, 0.3
    model = BarHingeModel(X0=np.array([[-1.0, 0, 0], [1.0, 0, 0], [0.0, h, 0]]),
                          bars=[[0, 2], [1, 2]], k_bar=[k, k], hinges=np.zeros((0, 4), int),
                          k_hinge=[], hinge_kind=[])
    free = np.zeros((3, 3), bool)
    free[2, 1] = True
    Pv = np.zeros(9)
    Pv[7] = -1.0
    res = mgdcm(model, free.ravel(), lambda x, dx: Pv, n_steps=80, lam0=5.0, tol=1e-10,
                corrector="modified")
    y = res.x[:, 2, 1]
    L = np.sqrt(1 + y**2)
    lam_exact = 2 * k * (np.sqrt(1 + h**2) - L) * y / L
    assert np.allclose(res.lam, lam_exact, atol=1e-8 * np.abs(lam_exact).max())
    assert y.min() < -0.1


def test_mgdcm_rejects_bad_corrector_options():
    m, _, free = _sheet_state(4)
    with pytest.raises(ValueError, match="corrector"):
        mgdcm(m.model, free, lambda x, dx: np.zeros(m.model.n_dof), corrector="chord")
    with pytest.raises(ValueError, match="refresh_rate"):
        mgdcm(m.model, free, lambda x, dx: np.zeros(m.model.n_dof), corrector="modified",
              refresh_rate=1.5)
