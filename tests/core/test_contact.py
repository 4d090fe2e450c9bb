"""Contact along the rigid path (Eq. Condition_Contact): the margin's V-shaped minima.

The margin ``dz - H tri(dy / L)`` has a kink wherever the offset crosses a ridge of
the lower profile (``|dy| = m L``, m odd); its penetration windows there can be far
narrower than any fold-angle sampling.  The checks here are independent of the
closed form of :func:`ridge_crossings`: fine brute-force sampling and root finding on
:func:`top_offset` itself.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from origami_core import Link, MiuraCell, classify, contact_margin, contact_margin_min, top_offset
from origami_core.kinematics import link_grid, locking_angle_grid, ridge_crossings

from .strategies import etas, gammas, thetas

deg = np.deg2rad
GAMMA_GRID = np.linspace(deg(2), deg(88), 45)  # the pipeline's design-space gammas


@pytest.mark.parametrize("eta, gamma_index, minimum", [
    (9, 37, -0.012382),   # gamma = 74.32 deg
    (24, 41, -0.032184),  # gamma = 82.14 deg
    (62, 44, -0.006163),  # gamma = 88 deg
])
def test_narrow_penetration_windows_lock(eta, gamma_index, minimum):
    """Designs the 0.25 deg sampling called flat-foldable at d = 2a: the margin is
    negative in windows 0.03-0.17 deg wide around a ridge crossing."""
    a = 0.04
    cell = MiuraCell(a, a, GAMMA_GRID[gamma_index])
    link = Link(deg(eta), 2 * a)
    m_min, th_min = contact_margin_min(cell, link.eta, link.d)
    assert abs(m_min / a - minimum) < 1e-6
    # brute force: the margin on 0.0005 deg steps around the minimum reaches the same depth
    th = th_min + deg(np.linspace(-0.5, 0.5, 2001))
    brute = contact_margin(cell, link, th)
    assert brute.min() >= m_min - 1e-12 * a
    assert brute.min() < m_min + 1e-6 * a
    window = th[brute < 0]
    assert 0.0 < np.rad2deg(window[-1] - window[0]) < 0.2
    c = classify(cell, link)
    assert c.kind == "self-locking"
    # the locking angle is the first contact: the margin is >= 0 before it, < 0 just after
    before = np.linspace(0.0, c.locking_angle, 4001)[:-1]
    assert contact_margin(cell, link, before).min() >= -1e-12 * link.d
    assert contact_margin(cell, link, c.locking_angle + 1e-9) < 0.0


@settings(max_examples=150, deadline=None)
@given(gamma=gammas, eta=etas, r=st.floats(0.05, 4.0), m=st.sampled_from([1, 3, 5, 9, 21]))
def test_ridge_crossing_is_where_dy_reaches_m_L(gamma, eta, r, m):
    """At theta_m the offset's |dy| / L equals m; |dy| / L rises with theta."""
    cell = MiuraCell(1.0, 0.7, gamma)
    link = link_grid(eta, r)
    theta, exists = ridge_crossings(cell, link, m)
    th = np.linspace(0.0, np.pi / 2, 2001)
    u = np.abs(top_offset(cell, link, th)[..., 1]) / cell.geometry(th).L
    assert np.all(np.diff(u) >= -1e-9 * (1.0 + u[1:]))
    if not exists:
        assert u[-1] <= m * (1 + 1e-6) or abs(eta - np.pi / 2) < 1e-12
        return
    off = top_offset(cell, link, theta)
    assert abs(abs(off[1]) / cell.geometry(theta).L - m) < 1e-9 * m
    assert u[0] < m <= u[-1] * (1 + 1e-9)


def _batch(draws):
    """(cell_grid, link_grid, *columns) of a list of design tuples (gamma, eta, r, ...):
    the designs of one example in one broadcast call (the per-call cost dominates)."""
    from origami_core.kinematics import cell_grid

    cols = [np.array(c) for c in zip(*draws, strict=True)]
    return cell_grid(1.0, 1.0, cols[0]), link_grid(cols[1], cols[2]), *cols


# 150 designs in batches of up to 15 (one call per batch, not per design)
@settings(max_examples=15, deadline=None)
@given(st.lists(st.tuples(gammas, etas, st.floats(0.05, 3.0), thetas), min_size=5,
                max_size=15))
def test_exact_minimum_is_below_the_margin_anywhere(designs):
    """contact_margin_min is a lower bound of the margin at any fold angle, and is attained."""
    cell, link, _, eta, r, theta = _batch(designs)
    m_min, th_min = contact_margin_min(cell, eta, r)
    tol = 1e-12 * (1.0 + r)
    assert np.all(contact_margin(cell, link, theta) >= m_min - tol)
    assert np.all(np.abs(contact_margin(cell, link, th_min) - m_min) <= tol)


# 100 designs in batches of up to 15
@settings(max_examples=10, deadline=None)
@given(st.lists(st.tuples(gammas, etas, st.floats(0.05, 3.0)), min_size=5, max_size=15))
def test_flat_foldable_means_no_penetration(designs):
    """locking_angle_grid and contact_margin_min agree: a flat-foldable design's exact
    minimum margin (up to 1e-11 rad from the flat state) is not a penetration."""
    cell, link, _, eta, r = _batch(designs)
    lock = locking_angle_grid(cell, eta, r)
    m_min, _ = contact_margin_min(cell, eta, r, theta_max=np.pi / 2 - 1e-11)
    # zero gap on Path (ii) at eta = 90 deg: flat-foldable by the paper's reading
    perpendicular = np.abs(eta - np.pi / 2) < 1e-12
    assert np.all(lock[perpendicular] == np.pi / 2)
    flat = ~perpendicular & (lock == np.pi / 2)
    assert np.all(m_min[flat] >= -1e-12 * r[flat])
    locks = ~perpendicular & ~flat
    after = contact_margin(cell, link, np.minimum(lock + 1e-9, np.pi / 2))
    assert np.all(after[locks] < 0.0)


def test_locking_grid_is_vectorised_like_scalar_calls():
    """A grid call gives the scalar calls' values (one code path, broadcast)."""
    cell = MiuraCell(0.04, 0.04, deg(82.1))
    eta = deg(np.array([9.0, 24.0, 62.0, 100.0]))
    d = np.array([0.02, 0.08])
    grid = locking_angle_grid(cell, eta[:, None], d[None, :])
    for i, e in enumerate(eta):
        for j, dd in enumerate(d):
            assert grid[i, j] == float(locking_angle_grid(cell, e, dd))


SINGULAR_ETAS = [0.0, 1e-12, np.pi / 2 - 1e-12, np.pi / 2, np.pi / 2 + 1e-9, np.pi - 1e-9, np.pi]
# next to 0 and 90 deg (89.94 deg: ~2000 ridges at d = 4a; the ridge count grows as
# 1 / cos(gamma), so 90 deg - 1e-6 rad would take seconds per design)
grid_gammas = st.one_of(gammas, st.sampled_from([1e-6, 1e-3, np.pi / 2 - 1e-2,
                                                 np.pi / 2 - 1e-3]))
grid_etas = st.one_of(etas, st.sampled_from(SINGULAR_ETAS))


@settings(max_examples=10, deadline=None)
@given(gamma=st.lists(grid_gammas, min_size=1, max_size=3),
       eta=st.lists(grid_etas, min_size=1, max_size=3), r=st.floats(0.05, 4.0),
       theta_max=thetas, rows=st.sampled_from([4, 4096]))
def test_gamma_grid_equals_one_call_per_gamma(gamma, eta, r, theta_max, rows):
    """A cell_grid broadcasts gamma with eta: the same locking angles (and flat-foldable
    mask, and minimum margins up to theta_max, near 0 and 90 deg too) as one call per
    gamma, whichever designs share a pass (ROWS_PER_PASS)."""
    from unittest import mock

    from origami_core import kinematics
    from origami_core.kinematics import cell_grid, flat_foldable_grid

    g, e = np.array(gamma), np.array(eta)
    loop = np.stack([locking_angle_grid(MiuraCell(1.0, 0.8, gi), e, r) for gi in g], axis=-1)
    m_loop = np.stack([contact_margin_min(MiuraCell(1.0, 0.8, gi), e, r, theta_max)[0]
                       for gi in g], axis=-1)
    cells = cell_grid(1.0, 0.8, g[None, :])
    with mock.patch.object(kinematics, "ROWS_PER_PASS", rows):
        grid = locking_angle_grid(cells, e[:, None], r)
    flat = flat_foldable_grid(cells, e[:, None], r)
    m_grid, _ = contact_margin_min(cells, e[:, None], r, theta_max)
    assert grid.shape == loop.shape == flat.shape
    np.testing.assert_allclose(grid, loop, rtol=0, atol=1e-12)
    assert np.array_equal(flat, loop >= np.pi / 2)
    np.testing.assert_allclose(m_grid, m_loop, rtol=0, atol=1e-12 * r)
    # the margin itself, at fold angles next to 0 and 90 deg
    th = np.array([0.0, 1e-9, theta_max, np.pi / 2 - 1e-9, np.pi / 2])
    lk = link_grid(e[:, None, None], r)
    by_gamma = np.stack([contact_margin(MiuraCell(1.0, 0.8, gi), lk, th)[:, 0] for gi in g],
                        axis=1)
    np.testing.assert_allclose(contact_margin(cell_grid(1.0, 0.8, g[None, :, None]), lk, th),
                               by_gamma, rtol=0, atol=1e-12 * r)
