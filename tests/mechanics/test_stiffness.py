"""Locked-state stiffness (Sec. Directional stiffness): what our model gives; the paper's
eta* and K* as strict xfails (not reproduced, see the claims), our own numbers as regression
pins (tests/data/pins.json)."""

import json

import numpy as np
import pytest

from origami_core import Link, MiuraCell, locked_stiffness
from origami_core.mechanics.stiffness import eta_sweep, isotropic_point
from tests.pins import pin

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


def test_stiffness_is_independent_of_the_load_magnitude():
    """K = F / Delta from loads of 0.01, 1 and 250 N (solved here by scipy's spsolve, not
    the suite's factorisation) equals 1 / compliance of locked_response, which applies
    1 N; the displacements scale with the load."""
    import scipy.sparse.linalg as spla

    from origami_core.mechanics.stiffness import locked_mesh, locked_response, locked_setup

    mesh = locked_mesh(CELL, Link(np.deg2rad(40), 0.02), TH)
    C = locked_response(mesh)[0]
    free, k, nodes = locked_setup(mesh, "axis", "a_line", 1e6)
    model = mesh.model.with_hinge_stiffness(k)
    Kf = model.stiffness(free)
    u_unit = None
    for F_total in (0.01, 1.0, 250.0):
        for a in range(3):
            F = np.zeros(model.n_dof)
            F[3 * nodes + a] = F_total / nodes.size
            u = np.zeros(model.n_dof)
            u[free] = spla.spsolve(Kf.tocsc(), F[free])
            delta = u.reshape(-1, 3)[nodes, a].mean()
            assert F_total / delta == pytest.approx(1 / C[a, a], rel=1e-8)
            if a == 0:
                if u_unit is None:
                    u_unit = u / F_total
                assert np.allclose(u / F_total, u_unit, rtol=1e-8, atol=1e-14)


def test_lock_factor_converges():
    """eta* changes by < 0.1 deg between lock factors 1e6 and 1e8 (a rigid lock)."""
    eta = np.deg2rad(np.arange(50.0, 76.0, 1.0))

    def star(lf):
        C = eta_sweep(CELL, eta, TH, 0.02, lock_factor=lf)
        return isotropic_point(eta, 1 / C[:, 0, 0], 1 / C[:, 1, 1])

    a, b = star(1e6), star(1e8)
    assert abs(np.rad2deg(a.eta - b.eta)) < 0.1 and abs(a.K / b.K - 1) < 1e-3


def _star_on_a_1_deg_grid():
    eta = np.deg2rad(np.arange(55.0, 72.0, 1.0))
    C = eta_sweep(CELL, eta, TH, 0.02)
    return isotropic_point(eta, 1 / C[:, 0, 0], 1 / C[:, 1, 1])


@pytest.mark.xfail(strict=True, reason="not reproduced (claim mechanics.eta_star): our "
                   "defaults give eta* = 63.2 deg; the paper's choices are unstated")
def test_eta_star_against_the_paper():
    """Paper (Sec. Directional stiffness): eta* = 56 deg, printed to the degree."""
    assert np.rad2deg(_star_on_a_1_deg_grid().eta) == pytest.approx(56.0, abs=0.5)


@pytest.mark.xfail(strict=True, reason="not reproduced (claim mechanics.K_star): our "
                   "model gives about 6e3 N/m")
def test_K_star_against_the_paper():
    """Paper: K* = 6.9 x 10^4 N/m, printed to two figures (+-0.05 x 10^4)."""
    assert _star_on_a_1_deg_grid().K == pytest.approx(6.9e4, abs=0.05e4)


def test_bad_choices_raise():
    with pytest.raises(ValueError, match="supports"):
        locked_stiffness(CELL, Link(1.0, 0.02), TH, supports="nowhere")
    with pytest.raises(ValueError, match="lock_factor"):
        locked_stiffness(CELL, Link(1.0, 0.02), TH, lock_factor=-1.0)


def test_stiffness_case_quick(quick_runs):
    run = quick_runs.run_dir("stiffness")  # the session's quick run (tests/conftest.py)
    s = json.loads((run / "summary.json").read_text())
    # regression pins of our own output (tests/data/pins.json), not validation
    assert s["eta_star_deg"] == pin("stiffness.quick.eta_star_deg")
    assert s["K_star_N_per_m"] == pin("stiffness.quick.K_star_N_per_m")
    assert s["coupling_at_eta_star"] < 1e-9
    assert (run / "figures" / "polar_stiffness.png").exists()
    # theta = 45 deg is past the locking angle for eta in (90, ~150) deg (locking angle
    # 0.26 deg at 90.001 deg, 35.3 at 120, 45.0 at 150): those states are flagged
    lo, hi = s["eta_unreachable_deg"]
    assert 90.0 < lo <= 95.0 and 145.0 <= hi < 150.0
    assert s["K_xy_max_reachable_N_per_m"] < s["K_xy_max_N_per_m"]
    # K* / max K_xy over all eta is the smaller ratio (the maximum is unreachable)
    assert s["K_star_over_K_xy_max"] < s["K_star_over_K_xy_max_reachable"]
    assert s["K_star_over_K_xy_max"] == pytest.approx(s["K_star_N_per_m"]
                                                      / s["K_xy_max_N_per_m"], rel=1e-12)
    # nearly rigid sheet panels (sensitivity only): K* rises ~4x (full run 2.36e4 N/m)
    stiff = s["sensitivity"]["sheet_bending_factor=1000"]["K_star_N_per_m"]
    assert 3.0 < stiff / s["K_star_N_per_m"] < 5.0
    # the readings table: the default row is the headline; rigid sheets reach the paper's
    # K* magnitude (full run 6.78e4 N/m, eta* 51.6 deg; docs/mechanics.md "Readings")
    rd = s["readings"]
    assert set(rd) == {"paper", "merlin", "rigid_sheets", "merlin_rigid_sheets",
                       "rigid_link_panels", "tied_link_panels"}
    assert rd["paper"]["eta_star_deg"] == s["eta_star_deg"]
    assert rd["paper"]["K_star_N_per_m"] == s["K_star_N_per_m"]
    assert rd["paper"]["exponent_t"] == s["exponent_t"]
    assert 6.0e4 < rd["rigid_sheets"]["K_star_N_per_m"] < 7.5e4
    assert 49.0 < rd["rigid_sheets"]["eta_star_deg"] < 54.0
    assert rd["merlin"]["K_star_N_per_m"] > s["K_star_N_per_m"]  # stiffer membrane bars
    assert rd["rigid_sheets"]["exponent_t"] is None  # quick: the default's exponents only


def test_folding_paths_case_quick(quick_runs):
    """Quick run (40 increments): the eta = 60 deg elastic path stays near the rigid one.
    Full run: max |beta - beta_rigid| = 8.0 deg up to theta = 70 deg (paper: 'no observable
    difference'); we do not reproduce that closeness, see docs/mechanics.md."""
    run = quick_runs.run_dir("folding_paths")  # the session's quick run (tests/conftest.py)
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
    # step control (issue 13): no runaway; every default-reading path converged on its branch
    assert s["eta90_transition_trend_with_E"] == "decreasing" and not s["eta90_flagged_E_factors"]
    for k in ("eta60", "eta120", "eta90", "eta90_E0.5E0", "eta90_E2E0"):
        assert s[f"{k}_converged"] and not s[f"{k}_left_branch"], k
    # readings: rigid sheets (x 100 on the paths) fold as the rigid design; merlin bars
    # alone change little (panel bending, not membrane stretch, sets the 8 deg)
    rd = s["readings"]
    assert rd["paper"]["eta60_max_beta_dev_deg"] == s["eta60_max_beta_dev_deg"]
    assert rd["rigid_sheets"]["eta60_max_beta_dev_deg"] < 0.2
    assert rd["rigid_sheets"]["eta120_max_beta_dev_deg"] < 0.2
    assert 5.0 < rd["merlin"]["eta60_max_beta_dev_deg"] < rd["paper"]["eta60_max_beta_dev_deg"]


def test_layered_assembly_meshes_and_softens_with_more_sheets():
    """stiffness.layered_assembly: n sheets of 2 x 3 panels, eight links per gap (staggered
    v from three sheets on: no coincident nodes); the locked K_x, K_y fall with every added
    gap (links and sheets in series between the locked base and the loaded top)."""
    from origami_core.mechanics.stiffness import layered_assembly, locked_mesh
    from origami_core.validation import ParameterError

    link = Link(np.deg2rad(56), 0.02)
    with pytest.raises(ParameterError, match="n_layers"):
        layered_assembly(CELL, link, 1)
    from origami_core.cases import CaseError, parse_params
    from origami_core.mechanics.pipelines import Stiffness, StiffnessParams

    for bad in (1, 9, 2.5):
        with pytest.raises(CaseError, match="n_layers"):
            parse_params(StiffnessParams, {"n_layers": bad})
    assert Stiffness().stack(parse_params(StiffnessParams, {"n_layers": 4})).n_layers == 4
    K = []
    for n in (2, 3, 4):
        m = locked_mesh(CELL, link, np.deg2rad(45), n_layers=n)
        assert m.counts["nodes"] == 12 * n + 32 * (n - 1)
        X = m.model.X0
        d = np.linalg.norm(X[:, None] - X[None], axis=2) + np.eye(X.shape[0])
        assert d.min() > 1e-6 * CELL.a
        K.append(list(locked_stiffness(CELL, link, np.deg2rad(45), n_layers=n))[:2])
    K = np.array(K)
    assert np.all(np.diff(K, axis=0) < 0)
