"""Strain-energy shares of the locked stack: a second route to K and the reason for the
K* exponents (docs/mechanics.md, "Locked stiffness")."""

import numpy as np
import pytest

from origami_core import Link, MiuraCell
from origami_core.mechanics.stiffness import ENERGY_GROUPS, energy_shares, locked_stiffness

CELL = MiuraCell(0.04, 0.04, np.deg2rad(60.0))
TH = np.deg2rad(45.0)


@pytest.mark.parametrize("eta_deg", [30.0, 63.19, 120.0])
def test_energy_route_gives_the_stiffness_and_the_shares_sum_to_one(eta_deg):
    link = Link(np.deg2rad(eta_deg), 0.02)
    K = locked_stiffness(CELL, link, TH)
    for axis, k in enumerate(K):
        sh = energy_shares(CELL, link, TH, axis)
        assert sh["K"] == pytest.approx(k, rel=1e-9)  # 1 / (2 U) = 1 / compliance
        parts = np.array([sh[g] for g in ENERGY_GROUPS])
        assert np.all(parts >= 0) and parts.sum() == pytest.approx(1.0, abs=1e-12)
        assert sh["locks"] < 1e-3  # locks 1e6 x K_F barely rotate (z load: 5e-4, x, y: 0)


def test_sheet_bending_dominates_at_eta_star():
    """At eta* two thirds of the in-plane strain energy sits in the sheets' bending hinges
    and a fifth in the link bars: the compliance is the paperboard's, so K* barely
    follows the link thickness (exponent 0.2, paper 4/3)."""
    link = Link(np.deg2rad(63.19), 0.02)
    sx = energy_shares(CELL, link, TH, 0)
    bending = sx["bending_link_panels"] + sx["bending_plain_panels"]
    assert 0.6 < bending < 0.75
    assert 0.15 < sx["link_bars"] < 0.25
    assert sx["link_bending"] + sx["link_hinges"] < 0.05


def test_bad_axis():
    with pytest.raises(ValueError, match="axis"):
        energy_shares(CELL, Link(1.0, 0.02), TH, 3)


def test_nearly_rigid_panels_move_the_energy_into_the_link_bars():
    """Sensitivity check of docs/mechanics.md: with the sheets' K_B x 1000 the link bars
    hold most of the energy (60 %) and K rises about 4x."""
    link = Link(np.deg2rad(45.5), 0.02)
    soft = energy_shares(CELL, link, TH, 0)
    stiff = energy_shares(CELL, link, TH, 0, sheet_bending_factor=1000.0)
    assert stiff["bending_link_panels"] + stiff["bending_plain_panels"] < 0.02
    assert stiff["link_bars"] > 0.5
    assert 3.0 < stiff["K"] / soft["K"] < 6.0
    with pytest.raises(ValueError, match="sheet_bending_factor"):
        locked_stiffness(CELL, link, TH, sheet_bending_factor=0.0)
