"""The paper's kinematic claims (Tu & Filipov Sec. 4.1, 4.3) as tests with tolerances.

Where a number does not reproduce, the test pins what the definitions give and
says why (see also ../shared/PAPER_NOTES.md).
"""

import numpy as np
import pytest

from origami_core import (
    Link,
    MiuraCell,
    classify,
    is_double_branch,
    packing_ratio,
    sway_angle,
    sway_branches,
)
from origami_core.kinematics import locking_angle_grid
from origami_core.kinematics_pipeline import design_fraction, flat_foldable_lower_edge
from origami_core.packing import packing_ratio_grid

deg = np.deg2rad
CELL = MiuraCell(0.04, 0.04, deg(60))  # Sec. 4.1: a = b = 4 cm, gamma = 60 deg
D = 0.02  # d = 2 cm, w = 1 cm


@pytest.mark.parametrize("eta", [30, 35, 45, 60, 75, 85, 89.9])
def test_blue_cluster_is_flat_foldable(eta):
    """Sec. 4.1: eta in [30, 90) deg is flat-foldable (Fig. Kinematics, blue)."""
    assert classify(CELL, Link(deg(eta), D)).kind == "flat-foldable"


@pytest.mark.parametrize("eta", [0.5, 10, 20, 29.9, 90.1, 100, 120, 150, 179.5])
def test_gray_clusters_self_lock(eta):
    """Sec. 4.1: eta in (0, 30) or (90, 180) deg self-locks before the flat state."""
    c = classify(CELL, Link(deg(eta), D))
    assert c.kind == "self-locking" and 0 < c.locking_angle < np.pi / 2


def test_double_branches():
    """Sec. 4.1: eta = 0 and 180 deg double-branch with locking; 90 deg double-branch, flat."""
    for eta, kind in ((0, "self-locking"), (180, "self-locking"), (90, "flat-foldable")):
        c = classify(CELL, Link(deg(eta), D))
        assert c.double_branch and c.kind == kind, (eta, c)
    assert not is_double_branch(Link(deg(60), D))
    br = sway_branches(CELL, Link(deg(90), D))
    assert br.shared_beta == 0.0 and np.all(br.fold_beta == 0.0)
    np.testing.assert_allclose(br.sway_beta[[0, -1]], [0, np.pi])
    with pytest.raises(ValueError, match="single branch"):
        sway_branches(CELL, Link(deg(60), D))


def test_lower_boundary_is_exactly_2gamma_minus_90():
    """The blue cluster starts at 30 deg exactly, not a rounded value: the limiting
    link direction at theta -> 90 deg becomes parallel to the panel slope
    (derivation in docs/kinematics.md), so eta_min = 2 gamma - 90 deg for d < a."""
    for gamma, d in ((60, 0.02), (60, 0.039), (50, 0.01), (70, 0.03)):
        cell = MiuraCell(0.04, 0.04, deg(gamma))
        edge = np.rad2deg(flat_foldable_lower_edge(cell, d))
        assert abs(edge - (2 * gamma - 90)) < 1e-6, (gamma, d, edge)


def test_endpoints_of_paths():
    """theta = 0 gives beta = 90 deg (Special Case 2); theta -> 90 deg gives beta -> 0
    for eta < 90 and -> 180 for eta > 90 (PAPER_NOTES: not 90 as the text says)."""
    th = np.array([0.0, np.pi / 2])
    np.testing.assert_allclose(sway_angle(CELL, Link(deg(60), D), th), [np.pi / 2, 0.0],
                               atol=1e-12)
    np.testing.assert_allclose(sway_angle(CELL, Link(deg(160), D), th), [np.pi / 2, np.pi],
                               atol=1e-12)
    # eta = gamma: links stay vertical, beta = 90 deg - theta (independent geometric fact)
    t = np.linspace(0, np.pi / 2, 19)
    np.testing.assert_allclose(sway_angle(CELL, Link(deg(60), D), t), np.pi / 2 - t, atol=1e-12)


def _infinite_sheet_bound(gamma, d, a):
    """Sec. 4.3 with infinite sheets at eta = gamma (vertical links): in-plane area
    ratio 1/cos(85 deg), height ratio d / (H + d)."""
    H = a * np.sin(gamma) * np.sin(deg(85))
    return d / (H + d) / np.cos(deg(85))


def test_packing_ratio_eta60_d2a():
    """Paper: 'a packing ratio of 9' at gamma = eta = 60 deg, d = 2a (Fig. PackRatio(c)(i)).

    NOT reproduced with the paper's definition (circumscribed cuboid, 85 deg):
    the infinite-sheet value is 11.47 d / (H + d) = 8.01, an upper bound that a
    finite 4 x 3 x 2 block (6.55: the V offset and the finite width add volume)
    approaches from below as the block grows."""
    a = 0.04
    bound = _infinite_sheet_bound(deg(60), 2 * a, a)
    assert abs(bound - 8.01) < 0.01
    link = Link(deg(60), 2 * a)
    block = packing_ratio(CELL, link, m=4, n=3, n_layers=2)
    assert 6.4 < block < bound < 9.0
    big = packing_ratio(CELL, link, m=400, n=400, n_layers=2)
    assert abs(big - bound) / bound < 0.01


def test_packing_ratio_eta160_d2a_self_locks():
    """Paper: 'almost twice this value' (~18) at eta = 160 deg, d = 2a.

    NOT reproduced: by the contact condition (Eq. Condition_Contact) eta = 160 deg
    self-locks at d = 2a (at ~65.5 deg); the flat-foldable window above it opens
    just below 161 deg, where the 4 x 3 x 2 ratio is ~10, not 18."""
    link = Link(deg(160), 0.08)
    c = classify(CELL, link)
    assert c.kind == "self-locking"
    with pytest.raises(ValueError, match="self-locks"):
        packing_ratio(CELL, link)
    # the window edge, by bisection on the classification
    lo, hi = deg(160), deg(161)
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if locking_angle_grid(CELL, mid, 0.08) < np.pi / 2 else (lo, mid)
    assert 160.5 < np.rad2deg(hi) < 161.0
    r = packing_ratio(CELL, Link(hi + 1e-6, 0.08))
    assert 9.0 < r < 11.0


def test_design_space_fractions():
    """Paper Sec. 4.3: ~1/3 of the eta-gamma space is flat-foldable at d = 0.5a,
    ~3/4 at d = 2a.

    The eta < 90 deg part follows in closed form from the lower edge
    max(0, 2 gamma - 90) for d < a: area (45*90 + 45*45)/(90*180) = 0.375 of the
    whole space.  The computed total is larger (~0.50) because for small gamma the
    shallow Miura (H = a sin(gamma) sin(theta)) also lets many eta > 90 deg designs
    fold flat.  The paper's 1/3 is close to the eta < 90 deg part only; its 3/4 at
    d = 2a is not reached (~0.67 over gamma in (0, 90), as PAPER_NOTES's independent
    model finds, 0.666; its 0.56 is the gamma in [40, 80] subrange).  The locking test
    is exact at the ridge crossings, where d = 2a has penetration windows narrower than
    the sampling (tests/core/test_contact.py).
    """
    gam = np.linspace(deg(1), deg(89), 45)
    eta = np.linspace(0, np.pi, 181)
    ff, frac = design_fraction(0.04, 0.04, gam, eta, 0.02)
    lower = ff[eta < np.pi / 2].sum() / ff.size
    expected_lower = np.mean([(90 - max(0.0, 2 * np.rad2deg(g) - 90)) / 180 for g in gam])
    assert abs(lower - expected_lower) < 0.01
    assert abs(expected_lower - 0.375) < 0.01
    assert 0.45 < frac < 0.55
    _, frac2 = design_fraction(0.04, 0.04, gam, eta, 0.08)
    assert frac < frac2 < 0.75  # grows with d (paper), but stays below 3/4


def test_packing_grid_matches_scalar():
    eta = deg(np.array([40.0, 60.0, 80.0]))
    r, ok = packing_ratio_grid(CELL, eta, 0.02)
    assert ok.all()
    for e, ri in zip(eta, r, strict=True):
        assert abs(packing_ratio(CELL, Link(e, 0.02)) - ri) < 1e-12
