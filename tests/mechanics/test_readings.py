"""Readings of Eqs. FBStiffness / BarArea: bar areas ("paper", "merlin") and sheets
("elastic", "rigid"), validated as options and checked against the continuum."""

import numpy as np
import pytest

import origami_core.mechanics.mesh as mesh_mod
from origami_core import Link, MiuraCell
from origami_core.cases import CaseError, parse_params
from origami_core.mechanics.elements import bar_lengths, dihedral_angles
from origami_core.mechanics.materials import triangle_bar_stiffness
from origami_core.mechanics.model import HINGE_BEND, HINGE_FOLD, HINGE_TIE
from origami_core.mechanics.pipelines import StiffnessParams
from origami_core.mechanics.stiffness import energy_shares, locked_mesh, locked_stiffness
from origami_core.stack import Stack

CELL = MiuraCell(0.04, 0.04, np.deg2rad(60))
EQUILATERAL = np.array([[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, np.sqrt(3) / 2, 0.0]]])


def _plane_stress(E, nu, t):
    f = E * t / (1 - nu**2)
    return f * np.array([[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu) / 2]])


def _bar_membrane(p, k):
    """Homogenised in-plane stiffness (Voigt, per unit area) of a triangle's three bars:
    sum_e k_e L_e^2 (n n)(n n) / A, the affine response of a periodic lattice."""
    e = np.roll(p[0], -1, axis=0) - p[0]
    L = np.linalg.norm(e, axis=1)
    n = e[:, :2] / L[:, None]
    v = np.stack([n[:, 0]**2, n[:, 1]**2, n[:, 0] * n[:, 1]], 1)
    area = 0.5 * abs(np.cross(e[0], -e[2])[2])
    # eps_edge = c^2 eps_xx + s^2 eps_yy + c s gamma_xy: Voigt with engineering shear
    return np.einsum("e,ei,ej->ij", k[0] * L**2, v, v) / area


def test_merlin_bars_are_exact_on_an_equilateral_triangle_at_nu_one_third():
    E, nu, t = 2.0e9, 1 / 3, 1e-3
    k = triangle_bar_stiffness(EQUILATERAL, E, nu, t, "merlin")
    assert np.allclose(_bar_membrane(EQUILATERAL, k), _plane_stress(E, nu, t), rtol=1e-12)


@pytest.mark.parametrize("nu", [0.3, 1 / 3])
def test_in_plane_stiffness_of_the_two_bar_area_readings(nu):
    """Eq. BarArea as printed gives ~0.16 E t on an equilateral mesh; the merlin reading
    ~E t (PAPER_NOTES: 0.16 and 0.95 E t)."""
    E, t = 1.5e9, 0.8e-3
    out = {}
    for rule in ("paper", "merlin"):
        C = _bar_membrane(EQUILATERAL, triangle_bar_stiffness(EQUILATERAL, E, nu, t, rule))
        out[rule] = 1.0 / np.linalg.inv(C)[0, 0] / (E * t)  # E_eff t / (E t)
    assert out["paper"] == pytest.approx(0.16 if nu == 0.3 else 0.17, abs=0.005)
    assert out["merlin"] == pytest.approx(1.0, abs=0.05)


def test_bar_area_reading_is_validated():
    with pytest.raises(ValueError, match="bar_area"):
        triangle_bar_stiffness(EQUILATERAL, 1e9, 0.3, 1e-3, "continuum")
    with pytest.raises(CaseError, match="bar_area"):
        parse_params(StiffnessParams, {"bar_area": "merlin2"})
    with pytest.raises(CaseError, match="sheets"):
        parse_params(StiffnessParams, {"sheets": "stiff"})
    p = parse_params(StiffnessParams, {"bar_area": "merlin", "sheets": "rigid"})
    assert (p.bar_area, p.sheets) == ("merlin", "rigid")
    with pytest.raises(ValueError, match="sheets"):
        locked_mesh(CELL, Link(np.deg2rad(56), 0.02), np.deg2rad(45), sheets="stiff")
    with pytest.raises(CaseError, match="link_panel_mesh"):
        parse_params(StiffnessParams, {"link_panel_mesh": "glued"})
    assert parse_params(StiffnessParams, {"link_panel_mesh": "tied"}).link_panel_mesh == "tied"
    with pytest.raises(ValueError, match="link_panel_mesh"):
        locked_mesh(CELL, Link(np.deg2rad(56), 0.02), np.deg2rad(45), link_panel_mesh="glued")
    with pytest.raises(ValueError, match="tie_factor"):
        mesh_mod.mesh_stack(Stack.basic_assembly(CELL, Link(np.deg2rad(56), 0.02)),
                            np.deg2rad(45), link_panel_mesh="tied", tie_factor=0.5)


def test_rigid_link_panels_stiffen_exactly_the_panels_that_carry_links():
    """The 8 link-carrying panels of the basic assembly have 13 interior edges each (10
    Delaunay triangles through 4 link nodes): 104 of the 108 sheet bending hinges; the 4
    plain panels' diagonals, the creases and the links keep their stiffness."""
    el = locked_mesh(CELL, Link(np.deg2rad(56), 0.02), np.deg2rad(45))
    rg = locked_mesh(CELL, Link(np.deg2rad(56), 0.02), np.deg2rad(45),
                     link_panel_mesh="rigid")
    kr = rg.model.k_hinge / el.model.k_hinge
    stiff = np.isclose(kr, mesh_mod.RIGID_SHEET_FACTOR)
    assert int(stiff.sum()) == 104 and np.all(el.sheet_bending[stiff])
    assert np.allclose(kr[~stiff], 1.0)
    br = rg.model.k_bar / el.model.k_bar
    assert np.all(br >= 1.0) and np.allclose(br[el.link_bars & (br < 2)], 1.0)
    Ke = np.array(list(locked_stiffness(CELL, Link(np.deg2rad(56), 0.02), np.deg2rad(45)))[:2])
    Kr = np.array(list(locked_stiffness(CELL, Link(np.deg2rad(56), 0.02), np.deg2rad(45),
                                        link_panel_mesh="rigid"))[:2])
    assert np.all(Kr > Ke)


def test_rigid_sheets_stiffen_the_panels_only():
    el = locked_mesh(CELL, Link(np.deg2rad(56), 0.02), np.deg2rad(45))
    rg = locked_mesh(CELL, Link(np.deg2rad(56), 0.02), np.deg2rad(45), sheets="rigid")
    f = mesh_mod.RIGID_SHEET_FACTOR
    kr = rg.model.k_hinge / el.model.k_hinge
    kind = el.model.hinge_kind
    assert np.allclose(kr[el.sheet_bending], f)
    assert np.allclose(kr[kind == HINGE_FOLD], 1.0)  # creases fold as before
    assert np.allclose(kr[~el.sheet_bending & (kind != HINGE_FOLD)], 1.0)  # links' hinges
    br = rg.model.k_bar / el.model.k_bar
    sheet_tris = el.triangles[el.tri_layer >= 0]
    sheet_edges = {tuple(sorted(e)) for t in sheet_tris.tolist()
                   for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))}
    shared = np.array([tuple(sorted(b)) in sheet_edges for b in el.model.bars.tolist()])
    assert np.allclose(br[~el.link_bars], f)
    assert np.allclose(br[el.link_bars & ~shared], 1.0)  # the links' own bars
    assert int((el.link_bars & shared).sum()) == 2 * el.link_nodes.shape[0]  # o-p, q-r
    assert np.all(br[el.link_bars & shared] > 10.0)  # their sheet share is stiffened


def test_rigid_sheet_limit_is_converged(monkeypatch):
    """K_x, K_y of the rigid-sheet reading change < 0.1 % from 1e5 to 1e6 (the default
    factor 1e5 is the limit)."""
    link = Link(np.deg2rad(52), 0.02)
    K5 = np.array(list(locked_stiffness(CELL, link, np.deg2rad(45), sheets="rigid"))[:3])
    monkeypatch.setattr(mesh_mod, "RIGID_SHEET_FACTOR", 1e6)
    K6 = np.array(list(locked_stiffness(CELL, link, np.deg2rad(45), sheets="rigid"))[:3])
    assert np.allclose(K5[:2], K6[:2], rtol=1e-3)
    Ke = np.array(list(locked_stiffness(CELL, link, np.deg2rad(45)))[:3])
    assert np.all(K5[:2] > 5 * Ke[:2])  # the elastic panels carry most of the compliance


def test_tied_link_panels_are_plain_n4b5_panels_with_determinate_ties():
    """link_panel_mesh = "tied": every one of the 12 panels is 2 triangles with one bending
    hinge (N4B5), the 8 links 2 triangles each (40 triangles, 56 nodes, 168 DOF), and each
    of the 32 link nodes has exactly three tie constraints (two bars, one hinge) whose
    gradients in its own coordinates are independent: it follows its panel triangle and
    adds no redundant constraint (no stiffening) to the panel."""
    m = locked_mesh(CELL, Link(np.deg2rad(56), 0.02), np.deg2rad(45), link_panel_mesh="tied")
    M = m.model
    c = m.counts
    assert (c["nodes"], c["dof"], c["triangles"]) == (56, 168, 40)
    assert int(m.sheet_bending.sum()) == 12  # one diagonal per panel
    assert int(np.sum(M.hinge_kind == HINGE_BEND)) == 12 + 8  # + the link diagonals
    tie_h = np.flatnonzero(M.hinge_kind == HINGE_TIE)
    assert tie_h.size == 32 and int(m.tie_bars.sum()) == 64
    nodes = m.link_nodes.ravel()
    assert np.array_equal(np.sort(M.hinges[tie_h, 3]), np.sort(nodes))
    _, gL = bar_lengths(M.X0, M.bars[m.tie_bars], 1)
    _, gp = dihedral_angles(M.X0, M.hinges[tie_h], 1)
    for n in nodes:
        rows = [gL[k, 3 * list(b).index(n): 3 * list(b).index(n) + 3]
                for k, b in enumerate(M.bars[m.tie_bars]) if n in b]
        rows.append(gp[list(M.hinges[tie_h, 3]).index(n), 9:12] * 0.01)  # [1/m] -> ~1
        J = np.array(rows)
        assert J.shape == (3, 3)
        s_ = np.linalg.svd(J, compute_uv=False)
        assert s_[-1] > 1e-3 * s_[0]


def test_tied_link_panels_stiffness_is_converged_in_the_tie_factor(monkeypatch):
    """K_x, K_y with ties 1e3 x E1 t1 (default) within 0.1 % of 1e5; the ties hold < 0.1 %
    of the strain energy; the links then carry a larger share than with the embedded patch."""
    link = Link(np.deg2rad(56), 0.02)
    K3 = np.array(list(locked_stiffness(CELL, link, np.deg2rad(45), link_panel_mesh="tied")))
    monkeypatch.setattr(mesh_mod, "TIE_FACTOR", 1e5)
    K5 = np.array(list(locked_stiffness(CELL, link, np.deg2rad(45), link_panel_mesh="tied")))
    assert np.allclose(K3[:2], K5[:2], rtol=1e-3)
    monkeypatch.setattr(mesh_mod, "TIE_FACTOR", 1e3)
    sh = energy_shares(CELL, link, np.deg2rad(45), 0, link_panel_mesh="tied")
    assert sh["ties"] < 1e-3
    assert sh["K"] == pytest.approx(K3[0], rel=1e-9)  # energy route = compliance route
    el = energy_shares(CELL, link, np.deg2rad(45), 0)
    assert sh["link_bars"] > el["link_bars"]
    assert el["ties"] == 0.0


def test_tied_link_panels_fold_on_a_short_path(monkeypatch):
    """With the paths' tie factor (folding.TIE_FACTOR_PATHS) MGDCM converges to tol 1e-8;
    with the locked-stiffness factor 1e3 it cannot (residual floor ~1e-5, round-off)."""
    import origami_core.mechanics.folding as folding
    from origami_core.mechanics.folding import fold_path, folding_setup

    st = Stack.basic_assembly(CELL, Link(np.deg2rad(60), 0.02))
    s = folding_setup(st, theta0=np.deg2rad(2.0), perturb="edges_bottom",
                      link_panel_mesh="tied")
    fp = fold_path(s, n_steps=4, lam0=0.2, theta_max=np.deg2rad(70.0))
    assert fp.path.converged and fp.path.n_increments == 4
    monkeypatch.setattr(folding, "TIE_FACTOR_PATHS", mesh_mod.TIE_FACTOR)
    s3 = folding_setup(st, theta0=np.deg2rad(2.0), perturb="edges_bottom",
                       link_panel_mesh="tied")
    assert not fold_path(s3, n_steps=1, lam0=0.2, theta_max=np.deg2rad(70.0)).path.converged
    assert fp.theta[-1] > np.deg2rad(4.0)
    assert np.max(np.abs(fp.beta - fp.beta_rigid)) < np.deg2rad(3.4)  # full path: 3.32 deg
