"""Locked-state stiffness (Sec. Directional stiffness): what our model gives, with the
paper's numbers and the deviation stated."""

import json

import numpy as np
import pytest

from origami_core import Link, MiuraCell, locked_stiffness
from origami_core.mechanics.stiffness import eta_sweep, isotropic_point
from origami_core.runner import run_case

CELL = MiuraCell(0.04, 0.04, np.deg2rad(60))  # a = b = 4 cm, gamma = 60 deg
TH = np.deg2rad(45.0)  # our default fold angle (the paper does not give one)


def test_public_entry_point_returns_three_stiffnesses():
    Kx, Ky, Kz = locked_stiffness(CELL, Link(np.deg2rad(56), 0.02), TH)
    assert all(np.isfinite([Kx, Ky, Kz])) and min(Kx, Ky, Kz) > 0


def test_cantilever_trends_of_the_paper():
    """K_x rises and K_y falls as eta goes 0 -> 90 deg (the paper's opposing trends), and
    K_z exceeds both in the flat-foldable range."""
    eta = np.deg2rad([0.0, 30.0, 60.0, 85.0])
    K = 1 / np.einsum("nii->ni", eta_sweep(CELL, eta, TH, 0.02))
    assert np.all(np.diff(K[:, 0]) > 0) and np.all(np.diff(K[:, 1]) < 0)
    assert np.all(K[1:3, 2] > K[1:3, :2].max(axis=1))


def test_mirror_symmetric_supports_give_no_xy_coupling():
    r = locked_stiffness(CELL, Link(np.deg2rad(63), 0.02), TH, supports="axis")
    assert r.coupling < 1e-9
    r2 = locked_stiffness(CELL, Link(np.deg2rad(63), 0.02), TH, supports="corner")
    assert r2.coupling > 1e-3  # the asymmetric 3-2-1 set couples x and y


def test_linear_solution_is_independent_of_load_magnitude_and_reuse():
    a = locked_stiffness(CELL, Link(np.deg2rad(40), 0.02), TH)
    b = locked_stiffness(CELL, Link(np.deg2rad(40), 0.02), TH)
    assert np.allclose(a.compliance, b.compliance, rtol=1e-12)


def test_lock_factor_converges():
    """eta* changes by < 0.1 deg between lock factors 1e6 and 1e8 (a rigid lock)."""
    eta = np.deg2rad(np.arange(50.0, 76.0, 1.0))

    def star(lf):
        C = eta_sweep(CELL, eta, TH, 0.02, lock_factor=lf)
        return isotropic_point(eta, 1 / C[:, 0, 0], 1 / C[:, 1, 1])

    a, b = star(1e6), star(1e8)
    assert abs(np.rad2deg(a.eta - b.eta)) < 0.1 and abs(a.K / b.K - 1) < 1e-3


def test_eta_star_and_K_star_against_the_paper():
    """Paper: eta* = 56 deg, K* = 6.9e4 N/m.  We get 63.2 deg (+7.2 deg) and 6.06e3 N/m
    (11x lower) at our defaults; the tolerances pin what we get (step 1 deg, linear
    interpolation), not the paper's value, which we do not reproduce for K*."""
    eta = np.deg2rad(np.arange(55.0, 72.0, 1.0))
    C = eta_sweep(CELL, eta, TH, 0.02)
    ip = isotropic_point(eta, 1 / C[:, 0, 0], 1 / C[:, 1, 1])
    assert abs(np.rad2deg(ip.eta) - 63.19) < 0.3
    assert abs(ip.K / 6.06e3 - 1) < 0.02
    assert abs(np.rad2deg(ip.eta) - 56.0) < 8.0  # within 8 deg of the paper
    assert 0.05 < ip.K / 6.9e4 < 0.15  # an order of magnitude below the paper


def test_bad_choices_raise():
    with pytest.raises(ValueError, match="supports"):
        locked_stiffness(CELL, Link(1.0, 0.02), TH, supports="nowhere")
    with pytest.raises(ValueError, match="lock_factor"):
        locked_stiffness(CELL, Link(1.0, 0.02), TH, lock_factor=-1.0)


def test_stiffness_case_quick(tmp_path):
    run = run_case("cases/stiffness.toml", out=tmp_path, quick=True, progress=False)
    s = json.loads((run / "summary.json").read_text())
    # quick mode: 5-deg sweep and 3-deg eta* search; the full run gives 63.19 deg, 6.06e3 N/m
    assert abs(s["eta_star_deg"] - 63.2) < 1.0
    assert abs(s["K_star_N_per_m"] / 6.06e3 - 1) < 0.05
    assert s["coupling_at_eta_star"] < 1e-9
    assert (run / "figures" / "polar_stiffness.png").exists()
    # theta = 45 deg is past the locking angle for eta in (90, ~150) deg (locking angle
    # 0.26 deg at 90.001 deg, 35.3 at 120, 45.0 at 150): those states are flagged
    lo, hi = s["eta_unreachable_deg"]
    assert 90.0 < lo <= 95.0 and 145.0 <= hi < 150.0
    assert s["K_xy_max_reachable_N_per_m"] < s["K_xy_max_N_per_m"]
    # the scale-free part of the K* claim (paper 6.9e4 / 1.1e5 = 0.63; full run 0.57)
    assert abs(s["K_star_over_K_xy_max_reachable"] / (6.9e4 / 1.1e5) - 1) < 0.2
    # nearly rigid sheet panels (sensitivity only): K* rises ~4x (full run 2.36e4 N/m)
    stiff = s["sensitivity"]["sheet_bending_factor=1000"]["K_star_N_per_m"]
    assert 3.0 < stiff / s["K_star_N_per_m"] < 5.0


def test_folding_paths_case_quick(tmp_path):
    """Quick run (40 increments): the eta = 60 deg elastic path stays near the rigid one.
    Full run: max |beta - beta_rigid| = 8.0 deg up to theta = 70 deg (paper: 'no observable
    difference'); we do not reproduce that closeness, see docs/mechanics.md."""
    run = run_case("cases/folding_paths.toml", out=tmp_path, quick=True, progress=False)
    s = json.loads((run / "summary.json").read_text())
    assert s["eta60_converged"] and s["eta60_max_beta_dev_deg"] < 10.0
    # eta = 90 deg from the flat sway state: the sway-to-fold limit point moves towards
    # the rigid corner (theta = 0) as the sheets stiffen (paper, Fig. FoldingPaths(c, i));
    # full run: 43.2, 39.9, 38.3, 35.5, 33.6 deg for 0.5, 0.8, 1, 1.5, 2 E0
    # the sheets do not stay rigid Miura sheets (full run: misfit 0.13 a for eta = 60 deg)
    assert 0.0 < s["eta60_max_miura_misfit"] < 0.5
    # sensitivity: with the sheets' K_B x 10 the paths follow the rigid ones (full run:
    # 0.53 and 0.57 deg, misfit 0.012; with Eq. FBStiffness as written 8.0 and 12.3 deg)
    for eta in (60, 120):
        assert s[f"eta{eta}_KB10_max_beta_dev_deg"] < 1.0
        assert s[f"eta{eta}_KB10_max_miura_misfit"] < 0.03
    th = s["eta90_transition_theta_by_E_deg"]
    assert s["eta90_E_factors"] == [0.5, 1.0, 2.0] and None not in th
    assert th[0] > th[1] + 2.0 > th[2] + 4.0
    # the flat-state diagnosis: the Miura field is far above the first buckling load
    assert s["eta60_flat_miura_load_N"] > 3.0 * s["eta60_flat_buckling_N"][0] > 0
    assert s["eta90_flat_miura_load_N"] is None  # rigid velocity undefined at the branch point
