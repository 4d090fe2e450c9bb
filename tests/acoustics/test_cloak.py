"""The cloak geometry from the origami Stack, its scenes, cracks and the ideal-medium check."""

import numpy as np
import pytest

from acoustics.cloak import (
    SceneLayout,
    cloak_scene,
    derive_design,
    ground_scene,
    object_scene,
    plate_polylines,
)
from acoustics.constants import wavenumber
from acoustics.metrics import cloak_metric, observation_points
from acoustics.sampling import probe_matrix
from acoustics.scenes import point_in_polygon
from acoustics.solve import HelmholtzSystem, SolverOptions, mesh_for


@pytest.fixture(scope="module")
def design():
    return derive_design()


def _s(scene, ppw=8.0, h_plate=0.025):
    f = 300.0
    k = wavenumber(f)
    o = SolverOptions(ppw=ppw, h_plate=h_plate)
    system = HelmholtzSystem(mesh_for(scene, f, o), o, k)
    sol = system.solve(k)
    x, y = observation_points(scene.observation, 0.05)
    P, valid = probe_matrix(system, x, y)
    assert valid.all()
    return cloak_metric(P @ sol.u[:, 0], scene.background(x, y, k) - scene.incident(x, y, k)), \
        system, sol


def test_stack_matches_the_paper(design):
    st = design.stack
    assert st.n_layers == 9  # "nine plates of different lengths"
    assert len(st.sites) == 80  # "80 sparsely mounted links"
    assert np.rad2deg(st.link.eta) == pytest.approx(60.0)  # "eta = 60 deg"
    assert st.link_class.kind == "flat-foldable"
    lengths = [s.mask.shape[1] for s in st.sheets]
    assert len(set(lengths)) == 9  # all different
    lines, holes, state = plate_polylines(design)
    n = len(lines) // 2
    cs = state.cross_section()
    assert all(d == pytest.approx(8e-3) for d in cs.hole_diameter)  # "holes of diameter 8 mm"
    for ln in lines[:n]:  # "tilted 23.1 deg with the ground"
        v = ln[-1] - ln[0]
        assert np.rad2deg(-np.arctan2(v[1], v[0])) == pytest.approx(23.1, abs=1e-9)
    off = np.array([ln.mean(axis=0) @ design.n for ln in lines[:n]])
    np.testing.assert_allclose(np.diff(off), 0.05, atol=1e-12)  # "evenly spaced d = 5 cm"
    for h, ln in zip(holes[:n], lines[:n], strict=True):  # holes "at an interval d"
        np.testing.assert_allclose(np.linalg.norm(np.diff(h, axis=0), axis=1), 0.05)
        e = ln[-1] - ln[0]
        assert np.allclose(e[0] * (h - ln[0])[:, 1] - e[1] * (h - ln[0])[:, 0], 0.0, atol=1e-12)


@pytest.fixture(scope="module")
def chevron():
    return derive_design(arrangement="chevron")


def test_chevron_is_the_papers_count(design, chevron):
    """"nine perforated plates with 80 sparsely mounted links": one Stack, nine
    chevron plates continuous across the axis (mirrored: the Stack placed twice)."""
    st = chevron.stack
    assert st.n_layers == 9 and len(st.sites) == 80
    assert st.links_per_gap.tolist() == [10] * 8
    lines, holes, _ = plate_polylines(chevron)
    assert len(lines) == 9 and len(plate_polylines(design)[0]) == 18
    u, cm = chevron.u, chevron.cmap
    for k, ln in enumerate(lines):
        # continuous at x = 0: exactly one vertex on the axis, left of it the mirror
        # image of a plate sloping down at the tilt, right of it the plate itself
        on_axis = np.flatnonzero(np.abs(ln[:, 0]) < 1e-12)
        assert on_axis.size == 1
        left, right = ln[: on_axis[0] + 1], ln[on_axis[0]:]
        assert left[0, 0] < 0.0 < right[-1, 0]
        for arm, direction in ((right, u), (left[::-1], u * [-1.0, 1.0])):
            steps = np.diff(arm, axis=0)
            np.testing.assert_allclose(steps / np.linalg.norm(steps, axis=1)[:, None],
                                       np.broadcast_to(direction, steps.shape), atol=1e-12)
        # the apex lies on layer k's line (normal offset), between object and outer surface
        assert ln[on_axis[0]] @ chevron.n == pytest.approx(chevron.offsets[k], abs=1e-12)
        assert cm.H1 < ln[on_axis[0], 1] < cm.H2
        # the unfolded length is the sheet's: whole panels of a
        length = np.linalg.norm(np.diff(ln, axis=0), axis=1).sum()
        assert length == pytest.approx(st.sheets[k].mask.shape[1] * chevron.spec.a, rel=1e-12)
        # holes "at an interval d" along the whole sheet, across the apex: pitch/2 + j pitch
        assert holes[k].shape[0] == int(np.ceil(length / chevron.spec.hole_pitch - 0.5))
    # "mirrored" (default) is one Stack in the right half and its mirror image
    lines_m, _, _ = plate_polylines(design)
    for a, b in zip(lines_m[:9], lines_m[9:], strict=True):
        np.testing.assert_array_equal(b, a * [-1.0, 1.0])
        assert a[:, 0].min() > 0.0


def test_chevron_folds_at_the_axis_while_deploying(chevron):
    th = np.deg2rad(30.0)
    flat, _, _ = plate_polylines(chevron)
    lines, _, _ = plate_polylines(chevron, th)
    for ln, ln0 in zip(lines, flat, strict=True):
        # the apex is a material point: the arc length to it is the flat one
        arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(ln, axis=0), axis=1))])
        arc0 = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(ln0, axis=0), axis=1))])
        i, i0 = (np.flatnonzero(np.abs(q[:, 0]) < 1e-12) for q in (ln, ln0))
        assert i.size == 1 and arc[i[0]] == pytest.approx(arc0[i0[0]], rel=1e-12)
        assert arc[-1] == pytest.approx(arc0[-1], rel=1e-12)  # rigid panels keep their length
    # each layer slides along its own line: the folded plates stay clear of the object
    # (Scene checks every plate against the obstacle)
    assert len(cloak_scene(chevron, SceneLayout(), "impedance", theta=th).plates) == 9


def test_arrangement_is_validated():
    from acoustics.cloak import CloakSpec

    with pytest.raises(ValueError, match="arrangement"):
        CloakSpec(arrangement="stacked")


def test_plates_inside_the_cloak_and_clear_of_the_object(design):
    lines, _, _ = plate_polylines(design)
    cm = design.cmap
    for k, ln in enumerate(lines):
        side = +1 if k < len(lines) // 2 else -1
        pts = np.linspace(ln[0], ln[-1], 50)
        assert point_in_polygon(pts[:, 0], pts[:, 1], cm.half_polygon(side)).all()
        assert not point_in_polygon(pts[:, 0], pts[:, 1], cm.object_polygon()).any()


def test_packing_ratio_closed_form(design):
    """StackState.volume vs the cuboid closed form for flat-deployed, vertical links
    (eta = gamma: offsets (0, 0, d) at every theta)."""
    st = design.stack
    cell = st.cell
    g0, g85 = cell.geometry(0.0), cell.geometry(np.deg2rad(85))
    j0 = min(s.j0 for s in st.sheets)
    j1 = max(s.j0 + s.mask.shape[1] for s in st.sheets)
    nx, gaps, d = design.spec.nx, st.n_gaps, st.link.d

    def vol(g):
        return (nx * g.S) * ((j1 - j0) * g.L + g.V) * (gaps * d + g.H)

    ratio = st.state(0.0).volume / st.state(np.deg2rad(85)).volume
    assert ratio == pytest.approx(float(vol(g0) / vol(g85)), rel=1e-9)
    # PAPER_NOTES: only the in-plane 1/cos(85 deg) = 11.47 times d/(H + d) is available
    assert ratio < 11.47


def test_ground_scene_is_exact_and_costs_nothing(design):
    s, system, sol = _s(ground_scene(design, SceneLayout()))
    assert s == 0.0 and not np.any(sol.u)


def test_ideal_medium_cancels_the_scattering(design):
    lay = SceneLayout()
    s_obj, _, _ = _s(object_scene(design, lay))
    s_ideal, _, _ = _s(cloak_scene(design, lay, "ideal"))
    assert s_obj > 1.0  # the object scatters strongly
    assert s_ideal < 0.01 * s_obj


def test_cracks_pair_up(design):
    scene = cloak_scene(design, SceneLayout(), "impedance")
    sm = mesh_for(scene, 300.0, SolverOptions(ppw=8, h_plate=0.025))
    assert len(sm.plate_pairs) == 18
    m = sm.mesh
    for fp, fm in sm.plate_pairs:
        assert fp.size == fm.size and not np.intersect1d(fp, fm).size
        lp = np.linalg.norm(np.diff(m.p[:, m.facets[:, fp]], axis=1), axis=0)
        lm = np.linalg.norm(np.diff(m.p[:, m.facets[:, fm]], axis=1), axis=0)
        np.testing.assert_allclose(lp, lm)


def test_scene_bad_input(design):
    lay = SceneLayout()
    with pytest.raises(ValueError, match="model"):
        cloak_scene(design, lay, "magic")
    with pytest.raises(ValueError, match="deployed"):
        cloak_scene(design, lay, "homogenised", theta=0.3)
    with pytest.raises(ValueError, match="theta"):
        plate_polylines(design, np.deg2rad(95))


@pytest.mark.slow
def test_literal_slits_match_their_transfer_impedance(design):
    """Resolved 8 mm openings in zero-thickness plates vs cracks with the slit inertance."""
    from acoustics.design import slit_inertance

    lay = SceneLayout()
    s_lit, _, _ = _s(cloak_scene(design, lay, "literal_slit"), ppw=10, h_plate=0.008)
    ell = slit_inertance(0.0, 8e-3, 0.05)
    s_imp, _, _ = _s(cloak_scene(design, lay, "impedance", plate_volume=False, ell=ell), ppw=10)
    assert s_lit == pytest.approx(s_imp, rel=0.03)
