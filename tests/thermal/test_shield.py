"""The heat-shield geometry comes from origami_core; the thermal models read it from states."""

import numpy as np
import pytest

from thermal import PAPER_SHIELD, paper_resistance
from thermal.models import ThermalSetup, paper_states, solve_states
from thermal.shield import (
    all_collapse_masks,
    corner_panels,
    heat_shield_stack,
    shield_state,
    sway_betas,
    top_collapse_masks,
)


@pytest.fixture(scope="module")
def stack():
    return heat_shield_stack()


def test_stack_is_the_papers_design(stack):
    assert stack.n_layers == 7
    assert stack.link.eta == pytest.approx(np.pi / 2)
    assert stack.link_class.double_branch  # eta = 90 deg: the sway mode exists
    gaps = [s.gap for s in stack.sites]
    assert np.bincount(gaps).tolist() == [3] * 6  # three corner links per gap
    corners = corner_panels(stack.sheets[0])
    assert {(s.i, s.j) for s in stack.sites} == set(corners)
    # two base corners and the apex
    assert corners[0][1] == corners[1][1] < corners[2][1]


def test_layer_area_and_gap_from_the_state(stack):
    ss = shield_state(stack.state(0.0, sway_betas(np.zeros(6, bool))))
    # the cell is scaled so that the flat layer has the paper's A; a flat panel is
    # a^2 sin(gamma), 54 panels in the 12 x 9 triangle
    assert ss.area == pytest.approx(249.75, rel=1e-12)
    assert ss.area == pytest.approx(54 * stack.cell.a**2 * np.sin(stack.cell.gamma), rel=1e-12)
    np.testing.assert_allclose(ss.clearance, 0.4, rtol=1e-12)
    assert ss.n_open == 7 and not ss.collapsed.any()
    assert ss.links.tolist() == [3] * 6


@pytest.mark.parametrize("beta", [0.0, np.pi])
def test_swayed_state_has_five_open_layers(stack, beta):
    # the paper's 5-layer state: the top two gaps swayed flat (beta = 0 or pi)
    mask = top_collapse_masks(6)[2]
    assert mask.tolist() == [False] * 4 + [True] * 2
    ss = shield_state(stack.state(0.0, sway_betas(mask, beta)))
    assert ss.collapsed.tolist() == mask.tolist()
    assert ss.n_open == 5 and ss.n_layers == 7
    R = paper_states([ss], ThermalSetup(sigma=5.7e-8), emissivity=0.05, conductivity=237.0)
    assert float(R[0, 0]) == pytest.approx(42.47, abs=0.005)  # Eq. Thermal_R, N = 5


def test_every_subset_state(stack):
    masks = all_collapse_masks(6)
    assert len(masks) == 63 and not masks.all(axis=1).any()
    opens = [shield_state(stack.state(0.0, sway_betas(m))).n_open for m in masks[:10]]
    assert opens == [7 - int(m.sum()) for m in masks[:10]]


def test_sway_betas_rejects_partial_sway():
    with pytest.raises(ValueError, match="swayed_beta"):
        sway_betas(np.array([True]), np.deg2rad(45))


def test_solve_states_equals_formula_and_hot_side_mirror(stack):
    dep = shield_state(stack.state(0.0, sway_betas(np.zeros(6, bool))))
    top = shield_state(stack.state(0.0, sway_betas(top_collapse_masks(6)[2])), dep)
    bottom = shield_state(stack.state(0.0, sway_betas(top_collapse_masks(6)[2][::-1])), dep)
    P = PAPER_SHIELD
    setup = ThermalSetup(emissivity=0.05, conductivity=237.0, sigma=P["sigma"])
    sol = solve_states([dep, top], setup)
    np.testing.assert_allclose(sol.R[:, 0], paper_resistance(np.array([7, 5]), 3, **P),
                               rtol=1e-10)
    # finite contact: sun on top with the bottom gaps collapsed mirrors sun at the bottom with
    # the top gaps collapsed
    a = solve_states([top], ThermalSetup(h_contact=10.0))
    b = solve_states([bottom], ThermalSetup(h_contact=10.0, hot_side="top"))
    assert float(b.R[0, 0]) == pytest.approx(float(a.R[0, 0]), rel=1e-12)
    np.testing.assert_allclose(b.T[0, 0], a.T[0, 0][::-1], rtol=1e-12)
    assert b.T[0, 0, -1] == 383.0
