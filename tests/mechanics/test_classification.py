"""Which elements belong to a link: all nodes in ONE link, not merely all link nodes.

Each link-carrying panel embeds the hinge nodes of two links, so the panel's Delaunay
triangulation has edges (and bending hinges) joining link nodes of two different links:
those are paperboard, part of the sheet (issue 12, the classification bug).
"""

import numpy as np
import pytest

from origami_core import Link, MiuraCell
from origami_core.mechanics.model import HINGE_BEND
from origami_core.mechanics.stiffness import energy_shares, locked_mesh

CELL = MiuraCell(0.04, 0.04, np.deg2rad(60))


def _edges(tris):
    e = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    return {tuple(sorted(x)) for x in e.tolist()}


@pytest.mark.parametrize("eta_deg", [30.0, 56.0, 120.0])
def test_link_bars_are_the_link_triangles_edges(eta_deg):
    """Independent route: a link bar is an edge of a link triangle (tri_layer -1)."""
    m = locked_mesh(CELL, Link(np.deg2rad(eta_deg), 0.02), np.deg2rad(45))
    link_edges = _edges(m.triangles[m.tri_layer == -1])
    ref = np.array([tuple(sorted(b)) in link_edges for b in m.model.bars.tolist()])
    assert np.array_equal(m.link_bars, ref)
    assert int(ref.sum()) == 5 * m.link_nodes.shape[0]  # 2 triangles: 5 edges per link
    # the old rule (every node a link node) also caught 24 paperboard bars
    old = (m.model.bars >= m.n_lattice_nodes).all(axis=1)
    assert int(old.sum()) - int(ref.sum()) == 24


@pytest.mark.parametrize("eta_deg", [30.0, 56.0, 120.0])
def test_sheet_bending_hinges_have_sheet_triangles_on_both_sides(eta_deg):
    """A sheet bending hinge's two wings lie in sheet triangles; 108 of the 116 bending
    hinges (the 8 others are the link diagonals)."""
    m = locked_mesh(CELL, Link(np.deg2rad(eta_deg), 0.02), np.deg2rad(45))
    h = m.model.hinges
    sheet_tris = {tuple(sorted(t)) for t in m.triangles[m.tri_layer >= 0].tolist()}
    both = np.array([tuple(sorted((w1, a, b))) in sheet_tris and tuple(sorted((w2, a, b)))
                     in sheet_tris for w1, a, b, w2 in h.tolist()])
    ref = (m.model.hinge_kind == HINGE_BEND) & both
    assert np.array_equal(m.sheet_bending, ref)
    assert int(ref.sum()) == 108 and int((m.model.hinge_kind == HINGE_BEND).sum()) == 116
    old = (m.model.hinge_kind == HINGE_BEND) & ~(h >= m.n_lattice_nodes).all(axis=1)
    assert int(ref.sum()) - int(old.sum()) == 8  # escaped sheet_bending_factor before


def test_sheet_bending_factor_reaches_every_panel_bending_hinge():
    m = locked_mesh(CELL, Link(np.deg2rad(56), 0.02), np.deg2rad(45))
    s = m.with_sheet_bending_factor(10.0)
    ratio = s.model.k_hinge / m.model.k_hinge
    assert np.allclose(ratio[m.sheet_bending], 10.0)
    assert np.allclose(ratio[~m.sheet_bending], 1.0)


def test_energy_shares_count_the_links_own_bars_only():
    sh = energy_shares(CELL, Link(np.deg2rad(56), 0.02), np.deg2rad(45))
    assert abs(sum(v for k, v in sh.items() if k != "K") - 1.0) < 1e-12
    # the old rule filed 8 panel hinges under "link bending" (2 % of the energy, docs
    # before the fix); the link diagonals alone hold < 0.1 %
    assert 0.0 < sh["link_bending"] < 1e-2
    assert 0.0 < sh["link_bars"] < sh["bending_link_panels"]
