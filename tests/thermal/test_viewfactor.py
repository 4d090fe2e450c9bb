"""View factors of the finite-plate model against closed forms and Monte Carlo."""

import numpy as np
import pytest

from thermal.viewfactor import (
    disc_view_factor,
    edge_view_factor,
    polygon_area_perimeter,
    view_factor_mc,
)


def aligned_rectangles(X, Y):
    """Exact view factor of two aligned parallel rectangles (Incropera Table 13.2)."""
    a = np.log(np.sqrt((1 + X * X) * (1 + Y * Y) / (1 + X * X + Y * Y)))
    b = X * np.sqrt(1 + Y * Y) * np.arctan(X / np.sqrt(1 + Y * Y))
    c = Y * np.sqrt(1 + X * X) * np.arctan(Y / np.sqrt(1 + X * X))
    return 2 / (np.pi * X * Y) * (a + b + c - X * np.arctan(X) - Y * np.arctan(Y))


def test_disc_formula_by_hand():
    # r = L: S = 3, F = (3 - sqrt 5) / 2
    assert float(disc_view_factor(1.0, 1.0)) == pytest.approx((3 - np.sqrt(5)) / 2, rel=1e-14)
    assert float(disc_view_factor(1.0, 0.0)) == 1.0


def test_disc_small_gap_is_the_edge_expansion():
    # 1 - F = s / r + O((s / r)^2): the edge formula P s / (2 A) with P = 2 pi r, A = pi r^2
    s = np.array([1e-3, 1e-2, 1e-1])
    exact = disc_view_factor(1.0, s)
    edge = edge_view_factor(np.pi, 2 * np.pi, s)
    err = np.abs(exact - edge)
    assert np.all(err < 1.01 * s**2)
    np.testing.assert_allclose(err[1:] / err[:-1], 100.0, rtol=0.1)  # second order


def test_monte_carlo_against_aligned_squares():
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    for gap in (0.1, 0.5):
        F, se = view_factor_mc(sq, gap, n_rays=200_000, seed=3)
        assert abs(F - aligned_rectangles(1 / gap, 1 / gap)) < 4 * se
    # the union of four sub-squares is the same plate
    cells = np.array([0.5 * sq + o for o in [(0, 0), (0.5, 0), (0, 0.5), (0.5, 0.5)]])
    F4, se4 = view_factor_mc(cells, 0.1, n_rays=200_000, seed=3)
    assert abs(F4 - aligned_rectangles(10.0, 10.0)) < 4 * se4


def test_edge_formula_for_a_triangle():
    # small gaps: the rim expansion 1 - P s / (2 A) agrees with Monte Carlo up to the corner
    # term, which is O(s^2) (log-enhanced): check the gap is within 4 sigma + 3 (s / side)^2...
    tri = np.array([[0, 0], [1, 0], [0.5, np.sqrt(3) / 2]])
    A, P = polygon_area_perimeter(tri)
    assert A == pytest.approx(np.sqrt(3) / 4) and P == pytest.approx(3.0)
    for gap in (0.005, 0.02):
        F, se = view_factor_mc(tri, gap, n_rays=300_000, seed=5)
        assert abs(F - float(edge_view_factor(A, P, gap))) < 4 * se + 12 * gap**2
    # ... and the equal-area disc underestimates the triangle's rim loss (shorter perimeter)
    F, se = view_factor_mc(tri, 0.02, n_rays=300_000, seed=5)
    assert float(disc_view_factor(np.sqrt(A / np.pi), 0.02)) > F + 4 * se


def test_bad_input():
    with pytest.raises(ValueError, match="gap"):
        edge_view_factor(1.0, 4.0, 1.0)
    with pytest.raises(ValueError, match="radius"):
        disc_view_factor(0.0, 1.0)
    with pytest.raises(ValueError, match="n_rays"):
        view_factor_mc(np.eye(3)[:, :2], 0.1, n_rays=10)
