"""Readings of Eqs. FBStiffness / BarArea: bar areas ("paper", "merlin") and sheets
("elastic", "rigid"), validated as options and checked against the continuum."""

import numpy as np
import pytest

import origami_core.mechanics.mesh as mesh_mod
from origami_core import Link, MiuraCell
from origami_core.cases import CaseError, parse_params
from origami_core.mechanics.materials import triangle_bar_stiffness
from origami_core.mechanics.model import HINGE_FOLD
from origami_core.mechanics.pipelines import StiffnessParams
from origami_core.mechanics.stiffness import locked_mesh, locked_stiffness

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
        parse_params(StiffnessParams, {"link_panel_mesh": "tied"})
    with pytest.raises(ValueError, match="link_panel_mesh"):
        locked_mesh(CELL, Link(np.deg2rad(56), 0.02), np.deg2rad(45), link_panel_mesh="tied")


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
