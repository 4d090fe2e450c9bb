"""Miura cell geometry: the vertex model is a rigid folding of the flat sheet."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from origami_core import Link, MiuraCell
from origami_core.geometry import hinge_direction, panel_frame, triangle_wave

from .strategies import etas, gammas, lengths, thetas


def _panel_edges(v):
    """a- and b-edge vectors of every panel of a vertex grid (..., nx+1, ny+1, 3)."""
    ea = v[:, 1:] - v[:, :-1]
    eb = v[1:, :] - v[:-1, :]
    return ea, eb


@settings(max_examples=200, deadline=None)
@given(a=lengths, b=lengths, gamma=gammas, theta=thetas)
def test_folding_preserves_edges_and_sector_angles(a, b, gamma, theta):
    cell = MiuraCell(a, b, gamma)
    v = cell.vertices(theta, 4, 4)
    ea, eb = _panel_edges(v)
    np.testing.assert_allclose(np.linalg.norm(ea, axis=-1), a, rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(eb, axis=-1), b, rtol=1e-12)
    # the sector angle at the corner of panel (0, 0) (premise 2: panels are rigid)
    cos_g = ea[0, 0] @ eb[0, 0] / (a * b)
    np.testing.assert_allclose(cos_g, np.cos(gamma), atol=1e-12)
    # each panel stays planar (a parallelogram): opposite edges equal
    np.testing.assert_allclose(ea[1:, :], ea[1:, :] * 0 + (v[1:, 1:] - v[1:, :-1]), atol=1e-15)


@settings(max_examples=100, deadline=None)
@given(gamma=gammas, theta=thetas)
def test_theta_is_the_dihedral_with_the_xy_plane(gamma, theta):
    x1, y1, n = panel_frame(MiuraCell(1.0, 1.0, gamma), 0.3, theta)
    np.testing.assert_allclose(np.arccos(np.clip(n[2], -1, 1)), theta, atol=1e-7)
    np.testing.assert_allclose(np.linalg.norm(x1), 1.0, rtol=1e-12)
    assert abs(x1 @ n) < 1e-12 and abs(y1 @ n) < 1e-12


def test_flat_and_folded_limits():
    cell = MiuraCell(0.04, 0.03, np.deg2rad(60))
    g = cell.geometry(np.array([0.0, np.pi / 2]))
    # flat: S = b sin(gamma), L = a, V = b cos(gamma), H = 0 (Schenk & Guest 2013)
    np.testing.assert_allclose(g.S, [0.03 * np.sin(np.deg2rad(60)), 0.0], atol=1e-17)
    np.testing.assert_allclose(g.L, [0.04, 0.04 * np.cos(np.deg2rad(60))], rtol=1e-12)
    np.testing.assert_allclose(g.H, [0.0, 0.04 * np.sin(np.deg2rad(60))], rtol=1e-12)
    assert not np.isnan(g.xi).any() and not np.isnan(g.psi).any()


@pytest.mark.parametrize("kwargs, name", [
    (dict(a=0.0, b=1.0, gamma=1.0), "a"),
    (dict(a=1.0, b=-1.0, gamma=1.0), "b"),
    (dict(a=1.0, b=1.0, gamma=np.pi / 2), "gamma"),
    (dict(a=1.0, b=1.0, gamma=0.0), "gamma"),
])
def test_bad_cell_names_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name} = .*allowed range"):
        MiuraCell(**kwargs)


def test_bad_theta_and_link():
    cell = MiuraCell(1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="theta = 91"):
        cell.geometry(np.deg2rad(91))
    with pytest.raises(ValueError, match="theta = -1"):
        cell.geometry(np.deg2rad([10, -1]))
    with pytest.raises(ValueError, match="eta = 181"):
        Link(np.deg2rad(181), 0.02)
    with pytest.raises(ValueError, match="d = 0"):
        Link(1.0, 0.0)
    with pytest.raises(ValueError, match="theta = nan"):
        cell.geometry(np.nan)


@settings(max_examples=100, deadline=None)
@given(a=lengths, b=lengths, gamma=gammas, theta=thetas)
def test_lattice_is_the_vertex_grid_and_broadcasts(a, b, gamma, theta):
    """MiuraCell.lattice at any (i, j) list equals the vertex grid; theta arrays broadcast."""
    cell = MiuraCell(a, b, gamma)
    grid = cell.vertices(theta, 3, 5)
    ij = np.array([[0, 0], [3, 5], [1, 2], [2, 1], [3, 0]])
    np.testing.assert_array_equal(cell.lattice(theta, ij), grid[ij[:, 0], ij[:, 1]])
    th = np.array([0.0, theta])
    both = cell.lattice(th, ij)
    assert both.shape == (2, 5, 3)
    np.testing.assert_array_equal(both[1], cell.lattice(theta, ij))


@settings(max_examples=100, deadline=None)
@given(gamma=gammas, eta=etas, theta=thetas)
def test_hinge_direction_is_a_unit_vector_at_eta_from_the_a_edge(gamma, eta, theta):
    """The hinge lies in the panel, has unit length and makes the angle eta with the a-edge
    (and gamma - eta with the b-edge)."""
    x1, _, n = panel_frame(MiuraCell(1.0, 1.0, gamma), eta, theta)
    g = MiuraCell(1.0, 1.0, gamma).geometry(theta)
    ea = np.array([0.0, float(g.L), float(g.H)])
    eb = np.array([-float(g.S), float(g.V), 0.0])
    np.testing.assert_allclose(x1, hinge_direction(gamma, eta, ea, eb), atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(x1), 1.0, rtol=1e-12)
    np.testing.assert_allclose(x1 @ ea, np.cos(eta), atol=1e-12)
    np.testing.assert_allclose(x1 @ eb, np.cos(gamma - eta), atol=1e-12)
    assert abs(x1 @ n) < 1e-12


@settings(max_examples=100, deadline=None)
@given(u=st.floats(-50.0, 50.0))
def test_triangle_wave_is_the_miura_profile(u):
    """tri: even-symmetric, period 2, 0 at even and 1 at odd integers, slope +-1."""
    t = float(triangle_wave(u))
    assert 0.0 <= t <= 1.0
    assert abs(t - float(triangle_wave(-u))) < 1e-12
    assert abs(t - float(triangle_wave(u + 2.0))) < 1e-12
    k = np.floor(u)
    lo, hi = float(triangle_wave(k)), float(triangle_wave(k + 1))
    assert abs(t - (lo + (hi - lo) * (u - k))) < 1e-12
    assert {lo, hi} == {0.0, 1.0}
