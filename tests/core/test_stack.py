"""Stacks: links are w x d rectangles joining parallel panels; states, sway, cuboid."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from origami_core import (
    Link,
    LinkSite,
    MiuraCell,
    Sheet,
    Stack,
    classify,
    packing_ratio,
    top_offset,
)
from origami_core.packing import block_volume

deg = np.deg2rad


def _plane_distance(pts, quad):
    """Distance of points from the plane of a (planar) quad."""
    n = np.cross(quad[1] - quad[0], quad[3] - quad[0])
    n /= np.linalg.norm(n)
    return np.abs((pts - quad[0]) @ n)


@settings(max_examples=60, deadline=None)
@given(gamma=st.floats(deg(10), deg(89)), eta=st.floats(deg(1), deg(179)),
       frac=st.floats(0.0, 1.0))
def test_links_are_rectangles_on_parallel_panels(gamma, eta, frac):
    cell = MiuraCell(0.04, 0.05, gamma)
    link = Link(eta, 0.03, w=0.002)
    stack = Stack.uniform(cell, link, 3, 4, 4)
    theta = frac * classify(cell, link).locking_angle
    s = stack.state(theta)
    lv = s.link_vertices
    o, p, q, r = lv[:, 0], lv[:, 1], lv[:, 2], lv[:, 3]
    np.testing.assert_allclose(np.linalg.norm(p - o, axis=1), 0.002, rtol=1e-10)
    np.testing.assert_allclose(np.linalg.norm(r - o, axis=1), 0.03, rtol=1e-10)
    np.testing.assert_allclose(q - p, r - o, atol=1e-15)  # a parallelogram ...
    np.testing.assert_allclose(np.einsum("ij,ij->i", p - o, r - o), 0.0, atol=1e-15)  # ... square
    # hinge ends on the lower panel, far ends on the upper panel (same panel, translated)
    for k, site in enumerate(stack.sites):
        for layer, pts in ((site.gap, lv[k, :2]), (site.gap + 1, lv[k, 2:])):
            verts = s.sheet_vertices[layer]
            ij = stack.sheets[layer].topology[0]
            quad_ids = [np.flatnonzero((ij == c).all(1))[0] for c in
                        ([site.i, site.j], [site.i + 1, site.j], [site.i + 1, site.j + 1],
                         [site.i, site.j + 1])]
            assert _plane_distance(pts, verts[quad_ids]).max() < 1e-12
    # every layer is a translate of the one below (Eq. Geometry_3)
    shift = s.sheet_vertices[1] - s.sheet_vertices[0]
    np.testing.assert_allclose(shift, np.broadcast_to(s.offsets[0], shift.shape), atol=1e-15)


def test_cuboid_matches_closed_form_block_volume():
    cell = MiuraCell(0.04, 0.04, deg(60))
    for eta, d in ((60, 0.08), (45, 0.02), (170, 0.08)):
        link = Link(deg(eta), d)
        stack = Stack.uniform(cell, link, 3, 8, 6)
        for th in (0.0, 0.4, min(1.48, classify(cell, link).locking_angle)):
            v = stack.state(th).volume
            assert abs(v - block_volume(cell, deg(eta), d, th, 8, 6, 3)) <= 1e-12 * v


def test_basic_assembly_layout():
    cell = MiuraCell(0.04, 0.04, deg(60))
    stack = Stack.basic_assembly(cell, Link(deg(60), 0.02))
    s = stack.state(deg(30))
    assert [len(v) for v in s.sheet_vertices] == [12, 12]  # 12 top-sheet nodes (Sec. 4.4)
    assert s.link_vertices.shape == (8, 4, 3)
    # symmetric about the s-s axis x = S: mirror the links, get the same set
    S = float(cell.geometry(deg(30)).S)
    mirrored = s.link_vertices.copy()
    mirrored[..., 0] = 2 * S - mirrored[..., 0]
    key = np.sort(np.round(s.link_vertices.reshape(8, -1), 12), axis=0)
    assert np.allclose(np.sort(np.round(mirrored.reshape(8, -1), 12), axis=0)[:, 2::3],
                       key[:, 2::3])


def test_heat_shield_sway_states_collapse_gaps():
    """eta = 90 deg: at theta = 0 each gap can sway; beta = 0 (or pi) collapses it."""
    cell = MiuraCell(1.0, 1.0, deg(60))
    link = Link(deg(90), 0.4, w=0.5, t=1e-3)
    sheets = [Sheet.triangle(8, 8) for _ in range(7)]
    stack = Stack(cell, link, sheets, [LinkSite(k, 4, 0) for k in range(6)])
    deployed = stack.state(0.0)
    np.testing.assert_allclose(deployed.gaps, 0.4)
    assert deployed.n_open_layers == 7
    swayed = stack.state(0.0, betas=[np.pi / 2] * 4 + [0.0, 0.0])
    assert swayed.collapsed.tolist() == [False] * 4 + [True] * 2
    assert swayed.n_open_layers == 5  # the paper's 5-layer state (Fig. Application(c))
    np.testing.assert_allclose(swayed.gaps[:4], 0.4)
    half = stack.state(0.0, betas=[np.pi / 4] * 6)
    np.testing.assert_allclose(half.gaps, 0.4 * np.sin(np.pi / 4))


def test_bad_states_and_sites():
    cell = MiuraCell(0.04, 0.04, deg(60))
    locking = Stack.uniform(cell, Link(deg(120), 0.02), 2, 2, 2)
    lock = classify(cell, Link(deg(120), 0.02)).locking_angle
    locking.state(lock)  # exactly at contact is allowed
    locking.state(lock + 0.01, check_contact=False)  # geometry past contact, on request
    with pytest.raises(ValueError, match="past the self-locking angle"):
        locking.state(lock + 0.01)
    ff = Stack.uniform(cell, Link(deg(60), 0.02), 2, 2, 2)
    with pytest.raises(ValueError, match=r"betas\[0\] .* not on the rigid path"):
        ff.state(0.0, betas=[0.3])
    with pytest.raises(ValueError, match="even j"):
        Stack(cell, Link(deg(60), 0.02), [Sheet.rect(2, 2)] * 2, [LinkSite(0, 0, 1)])
    with pytest.raises(ValueError, match="no panel"):
        Stack(cell, Link(deg(60), 0.02), [Sheet.rect(2, 2)] * 2, [LinkSite(0, 5, 0)])
    with pytest.raises(ValueError, match="leaves the panel"):
        Stack(cell, Link(deg(60), 0.02, w=0.05), [Sheet.rect(2, 2)] * 2, [LinkSite(0, 0, 0)])
    with pytest.raises(ValueError, match="gap must be"):
        Stack(cell, Link(deg(60), 0.02), [Sheet.rect(2, 2)] * 2, [LinkSite(1, 0, 0)])


def test_cross_section_of_plates_with_holes():
    cell = MiuraCell(0.05, 0.05, deg(60))
    link = Link(deg(60), 0.05)
    sheets = [Sheet.rect(2, n, j0=j0, hole_pitch=0.05, hole_diameter=0.008)
              for j0, n in ((2, 2), (0, 4), (0, 6))]
    stack = Stack(cell, link, sheets, [LinkSite(0, 0, 2), LinkSite(1, 0, 2)])
    cs = stack.state(0.0).cross_section(x=0.5 * float(cell.geometry(0.0).S))
    assert cs.layer == [0, 1, 2]
    for k, (poly, holes) in enumerate(zip(cs.polylines, cs.hole_centres, strict=True)):
        np.testing.assert_allclose(poly[:, 1], 0.05 * k)  # flat plates, spaced d
        length = poly[-1, 0] - poly[0, 0]
        assert abs(length - 0.05 * (2, 4, 6)[k]) < 1e-12
        assert len(holes) == round(length / 0.05)
    # folded: profile is the Miura zig-zag with amplitude H
    cs = stack.state(deg(40)).cross_section()
    g = cell.geometry(deg(40))
    dz = np.diff(cs.polylines[0][:, 1])
    np.testing.assert_allclose(np.abs(dz), float(g.H), rtol=1e-12)


@settings(max_examples=40, deadline=None)
@given(gamma=st.floats(deg(10), deg(80)), eta=st.floats(deg(1), deg(179)),
       frac=st.floats(0.0, 1.0), beta=st.floats(0.0, np.pi))
def test_layer_area_is_kept_by_folding_and_off_path_states(gamma, eta, frac, beta):
    """Rigid folding keeps each layer's area (n_panels a b sin gamma) and outline length;
    an off-path state (on_path=False) places the layers by top_offset at that beta."""
    cell = MiuraCell(0.04, 0.05, gamma)
    link = Link(eta, 0.03, w=0.002)
    stack = Stack(cell, link, [Sheet.rect(4, 4), Sheet.triangle(4, 4)],
                  [LinkSite(0, 0, 0, 0.5, 0.5)])
    theta = frac * classify(cell, link).locking_angle
    s = stack.state(theta)
    flat = stack.state(0.0)
    for k, sheet in enumerate(stack.sheets):
        area = sheet.mask.sum() * 0.04 * 0.05 * np.sin(gamma)
        np.testing.assert_allclose(s.layer_area(k), area, rtol=1e-12)
        np.testing.assert_allclose(s.layer_perimeter(k), flat.layer_perimeter(k), rtol=1e-12)
        seg = s.layer_outline(k)
        assert seg.shape[1:] == (2, 3)
    # a 4 x 4 rectangle's outline: 8 a-edges and 8 b-edges
    assert s.layer_outline(0).shape[0] == 16
    np.testing.assert_allclose(s.layer_perimeter(0), 8 * 0.04 + 8 * 0.05, rtol=1e-12)
    off = stack.state(theta, beta, check_contact=False, on_path=False)
    np.testing.assert_allclose(off.offsets[0], top_offset(cell, link, theta, beta), atol=1e-17)
    np.testing.assert_allclose(off.betas, [beta])
    if theta > 1e-3 and abs(beta - float(s.betas[0])) > 1e-6:
        with pytest.raises(ValueError, match="not on the rigid path"):
            stack.state(theta, beta)


def test_links_per_gap_and_packing_ratio_of_a_stack():
    cell = MiuraCell(0.04, 0.04, deg(60))
    link = Link(deg(60), 0.08)
    st_ = Stack.uniform(cell, link, 3, 8, 6, every=2)
    assert st_.links_per_gap.tolist() == [12, 12]
    assert Stack(cell, link, [Sheet.rect(2, 2)]).links_per_gap.tolist() == []
    # packing_ratio(stack) is the cuboid ratio of its two states; the uniform block's
    # closed form gives the same
    r = packing_ratio(st_)
    np.testing.assert_allclose(r, st_.state(0.0).volume / st_.state(deg(85)).volume, rtol=0)
    np.testing.assert_allclose(r, packing_ratio(cell, link, m=4, n=3, n_layers=3), rtol=1e-12)
    locking = Stack.uniform(cell, Link(deg(160), 0.08), 2, 8, 6)
    with pytest.raises(ValueError, match="self-locks"):
        packing_ratio(locking)
    lock = classify(cell, Link(deg(160), 0.08)).locking_angle
    np.testing.assert_allclose(packing_ratio(locking, allow_locking=True),
                               locking.state(0.0).volume / locking.state(lock).volume)
