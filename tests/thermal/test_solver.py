"""Coupled per-layer solver: equal to Eq. Thermal_R with constants, independent checks beyond it,
stress cases that must converge (or say why) and never return NaN."""

import numpy as np
import pytest
import scipy.integrate as si
import scipy.optimize as so
from hypothesis import given, settings
from hypothesis import strategies as st

from thermal import (
    AL1100,
    AL6061_T6,
    PAPER_SHIELD,
    ConvergenceError,
    PowerLawEmissivity,
    paper_resistance,
    solve_layers,
)
from thermal.radiation import grey_gap
from thermal.solver import _evaluate

P = PAPER_SHIELD
GEOM = dict(area=P["area"], link_length=P["link_length"], link_width=P["link_width"],
            link_thickness=P["link_thickness"])
BC = dict(T_hot=P["T_hot"], T_cold=P["T_cold"])
C3 = 3 * P["link_width"] * P["link_thickness"] / (P["link_length"] * P["area"])  # n w t/(d A)


def paper_kw(**over):
    kw = dict(**GEOM, **BC, emissivity=P["emissivity"], conductivity=P["conductivity"],
              sigma=P["sigma"])
    kw.update(over)
    return kw


# ----------------------------------------------------------- equal to the formula

@pytest.mark.parametrize("eps", [1e-3, 0.05, 1.0])
def test_constant_properties_equal_paper_formula(eps):
    # with constant eps, k the gap fluxes telescope to Eq. Thermal_R (DESIGN.md ladder, rung 1)
    N = np.arange(2, 21)[:, None]
    n = np.arange(0, 101)[None, :]
    sol = solve_layers(N, links=n[..., None], **paper_kw(emissivity=eps))
    R = paper_resistance(N, n, **paper_kw(emissivity=eps))
    np.testing.assert_allclose(sol.R, R, rtol=1e-10)
    # every gap carries the same flux, and the link share is the formula's
    q = sol.q_gap[-1, 50]
    np.testing.assert_allclose(q, q[0], rtol=1e-10)
    qs = P["sigma"] * (383.0**4 - 36.0**4) / (2 / eps - 1)
    ql = 50 * C3 / 3 * P["conductivity"] * 347.0
    assert sol.link_share[-1, 50] == pytest.approx(ql / (qs + ql), rel=1e-10)


def test_N_200_equals_formula():
    sol = solve_layers(np.array([2, 50, 200]), links=3, **paper_kw())
    np.testing.assert_allclose(sol.R, paper_resistance(np.array([2, 50, 200]), 3, **paper_kw()),
                               rtol=1e-10)


def test_layer_temperatures_by_sequential_root_finding():
    # independent route: each gap carries q = dT / R; march from the hot side solving
    # sigma' (T_{i-1}^4 - T_i^4) + C k (T_{i-1} - T_i) = q for T_i with brentq
    N = 7
    q = 347.0 / paper_resistance(N, 3, **paper_kw())
    s_eff = P["sigma"] / (2 / P["emissivity"] - 1)
    ck = C3 * P["conductivity"]
    T = [383.0]
    for _ in range(N - 2):
        Ta = T[-1]
        T.append(so.brentq(lambda x, Ta=Ta: s_eff * (Ta**4 - x**4) + ck * (Ta - x) - q,
                           1.0, Ta, xtol=1e-14, rtol=1e-15))
    T.append(36.0)
    sol = solve_layers(N, links=3, **paper_kw())
    np.testing.assert_allclose(sol.T, T, rtol=1e-11)


def test_per_gap_emissivity_series_radiation():
    # no links, emissivities (0.05, 0.5, 1) per gap: radiative resistances in series,
    # q = sigma (T1^4 - T2^4) / sum_g (2/e_g - 1)
    eps = np.array([0.05, 0.5, 1.0])
    sol = solve_layers(4, links=0, **paper_kw(emissivity=eps))
    q = P["sigma"] * (383.0**4 - 36.0**4) / np.sum(2 / eps - 1)
    assert sol.q_cold == pytest.approx(q, rel=1e-11)
    np.testing.assert_allclose(sol.q_gap, q, rtol=1e-11)


# ------------------------------------------------------------------ beyond the paper

def _independent_residual(T, eps_model, k_model, C, sigma):
    """Energy balance of each inner layer written directly (quadrature for the links)."""
    e = eps_model(T)
    res = []
    for i in range(1, len(T) - 1):
        def gap(a, b):
            rad = sigma * e[a] * e[b] * (T[a]**4 - T[b]**4) / (e[a] + e[b] - e[a] * e[b])
            cond = C * si.quad(lambda x: float(k_model(x)), T[b], T[a], epsabs=0,
                               epsrel=1e-12, limit=200)[0]
            return rad + cond
        res.append(gap(i - 1, i) - gap(i, i + 1))
    return np.array(res)


@pytest.mark.parametrize("k_model", [AL1100, AL6061_T6])
def test_temperature_dependent_properties_satisfy_direct_balance(k_model):
    eps = PowerLawEmissivity(0.05, 300.0, 0.5)
    sol = solve_layers(7, links=3, **paper_kw(emissivity=eps, conductivity=k_model))
    r = _independent_residual(sol.T, eps, k_model, C3, P["sigma"])
    assert np.max(np.abs(r)) < 1e-8 * sol.q_cold
    # and scipy's bounded least squares from a linear profile lands on the same temperatures
    T0 = np.linspace(383.0, 36.0, 7)

    def f(x):
        return _independent_residual(np.concatenate([[383.0], x, [36.0]]), eps, k_model, C3,
                                     P["sigma"])

    x = so.least_squares(f, T0[1:-1], bounds=(36.0, 383.0), xtol=1e-15, ftol=1e-15,
                         gtol=1e-15).x
    np.testing.assert_allclose(x, sol.T[1:-1], rtol=1e-8)
    # eps(T) rises with T: the hot gaps radiate better than the paper's constant eps at 300 K
    assert sol.R != pytest.approx(paper_resistance(7, 3, **paper_kw()), rel=1e-3)


def test_jacobian_against_central_differences():
    # the Newton Jacobian of every model term: eps(T), k(T), rim losses, contact, radiating face
    eps = PowerLawEmissivity(0.05, 300.0, 0.5)
    sol = solve_layers(6, links=3, **paper_kw(emissivity=eps, conductivity=AL1100),
                       contact=np.array([False, True, False, False, False]), h_contact=50.0,
                       view_factor=0.9, cold_boundary="radiating")
    import thermal.solver as S

    captured = {}
    orig = S._newton

    def spy(T, g, *a, **k):
        captured["g"], captured["T"] = g, T
        return orig(T, g, *a, **k)

    S._newton = spy
    try:
        solve_layers(6, links=3, **paper_kw(emissivity=eps, conductivity=AL1100),
                     contact=np.array([False, True, False, False, False]), h_contact=50.0,
                     view_factor=0.9, cold_boundary="radiating")
    finally:
        S._newton = orig
    g = captured["g"]
    T = sol.T.reshape(1, -1) * (1 + 0.01 * np.sin(np.arange(6)))  # off the solution
    T[0, 0] = 383.0
    F, (sub, diag, sup), _ = _evaluate(T, g, eps, AL1100, P["sigma"])
    J = np.diag(diag[0]) + np.diag(sub[0, 1:], -1) + np.diag(sup[0, :-1], 1)
    h = 1e-6 * T[0]
    Jfd = np.zeros((6, 6))
    for j in range(6):
        Tp, Tm = T.copy(), T.copy()
        Tp[0, j] += h[j]
        Tm[0, j] -= h[j]
        Jfd[:, j] = (_evaluate(Tp, g, eps, AL1100, P["sigma"], False)[0][0]
                     - _evaluate(Tm, g, eps, AL1100, P["sigma"], False)[0][0]) / (2 * h[j])
    free = g.free_b[0]
    np.testing.assert_allclose(J[free], Jfd[free], rtol=1e-6, atol=1e-9 * np.abs(J).max())


def test_grey_gap_against_radiosity_linear_solve():
    # three-surface enclosure (plate a, plate b, black space) solved as a linear system
    rng = np.random.default_rng(1)
    for _ in range(20):
        ea, eb, F = rng.uniform(0.01, 1.0, 3)
        Ta, Tb, Te = 300 * rng.random(3) + 3
        s = 5.670374419e-8
        Ea, Eb, Ee = s * Ta**4, s * Tb**4, s * Te**4
        # J_i = e_i E_i + (1 - e_i) (F J_j + (1 - F) Ee)
        M = np.array([[1.0, -(1 - ea) * F], [-(1 - eb) * F, 1.0]])
        rhs = np.array([ea * Ea + (1 - ea) * (1 - F) * Ee, eb * Eb + (1 - eb) * (1 - F) * Ee])
        Ja, Jb = np.linalg.solve(M, rhs)
        qa = Ja - (F * Jb + (1 - F) * Ee)  # radiosity out minus irradiation in
        qb = Jb - (F * Ja + (1 - F) * Ee)
        ex = grey_gap(np.array(Ea - Ee), np.array(Eb - Ee), np.array(ea), np.array(eb),
                      np.array(F))
        assert ex.qa == pytest.approx(qa, rel=1e-10, abs=1e-12)
        assert ex.qb == pytest.approx(qb, rel=1e-10, abs=1e-12)


def test_rim_losses_balance():
    # finite plates: heat in at the hot side = heat out at the cold side + what each gap's
    # rim lets escape to space (from the linear radiosity solve of each gap)
    sol = solve_layers(5, links=3, **paper_kw(), view_factor=0.93, T_env=2.7)
    T = sol.T
    s, e, F, Ee = P["sigma"], P["emissivity"], 0.93, P["sigma"] * 2.7**4
    lost = 0.0
    for a in range(4):
        M = np.array([[1.0, -(1 - e) * F], [-(1 - e) * F, 1.0]])
        rhs = (e * s * T[[a, a + 1]]**4 + (1 - e) * (1 - F) * Ee)
        J = np.linalg.solve(M, rhs)
        lost += (1 - F) * (J.sum() - 2 * Ee)  # radiosity leaving through the rim, net
    assert sol.q_hot - sol.q_cold == pytest.approx(lost, rel=1e-9)
    assert sol.q_cold < sol.q_hot


def test_radiating_cold_face_closed_form():
    # n = 0, constant eps, infinite plates: sigma (T1^4 - Tc^4) / R_tot = e_o sigma (Tc^4 - Te^4)
    R_tot = 6 * (2 / 0.05 - 1)
    e_o, Te = 0.8, 2.7
    Tc4 = (383.0**4 / R_tot + e_o * Te**4) / (1 / R_tot + e_o)
    sol = solve_layers(7, links=0, **paper_kw(), cold_boundary="radiating",
                       emissivity_outer=e_o, T_env=Te)
    assert sol.T_cold == pytest.approx(Tc4**0.25, rel=1e-12)


def test_contact_converges_to_merged_layers_as_one_over_h():
    contact = np.array([False, False, False, False, True, True])
    merged = solve_layers(7, links=3, **paper_kw(), contact=contact, h_contact=np.inf)
    assert int(merged.n_effective) == 5
    assert merged.R == pytest.approx(paper_resistance(5, 3, **paper_kw()), rel=1e-12)
    h = np.array([1e2, 1e3, 1e4, 1e5])
    err = np.array([float(solve_layers(7, links=3, **paper_kw(), contact=contact,
                                       h_contact=v).R) - float(merged.R) for v in h])
    assert np.all(err > 0)
    # error ~ 1/h: each decade of h cuts it tenfold (within 2 %)
    np.testing.assert_allclose(err[:-1] / err[1:], 10.0, rtol=0.02)
    # leading order: the two contacts lift the cold end of the merged 5-layer chain by 2 q / h,
    # so dR = -R_m (dq_m / dT_cold) 2 / h, with dq_m / dT_cold by central differences
    dT = 1e-3

    def q_m(Tc):
        return float(solve_layers(7, links=3, **paper_kw(T_cold=Tc), contact=contact).q_cold)

    dq = (q_m(36.0 + dT) - q_m(36.0 - dT)) / (2 * dT)
    assert err[-1] == pytest.approx(-float(merged.R) * dq * 2 / h[-1], rel=1e-3)


def test_contact_h_to_zero_is_a_gap_without_links():
    contact = np.array([False, True, False])
    a = solve_layers(4, links=3, **paper_kw(), contact=contact, h_contact=1e-12)
    b = solve_layers(4, links=np.array([3, 0, 3]), **paper_kw())
    assert a.R == pytest.approx(float(b.R), rel=1e-9)


def test_merged_temperatures_map_back_to_layers():
    contact = np.array([False, True, False, True])
    sol = solve_layers(5, links=3, **paper_kw(), contact=contact)
    assert sol.T[1] == sol.T[2] and sol.T[3] == sol.T[4] == 36.0
    assert sol.T.shape == (5,)


# ------------------------------------------------------------------------- stress

@pytest.mark.parametrize("T_cold", [1e-6, 0.0])
@pytest.mark.parametrize("eps", [0.05, PowerLawEmissivity(0.05)])
@pytest.mark.parametrize("n", [0, 3])
def test_cold_side_to_zero_kelvin(T_cold, eps, n):
    sol = solve_layers(7, links=n, **paper_kw(T_cold=T_cold, emissivity=eps,
                                               conductivity=AL1100))
    assert np.all(np.isfinite(sol.T)) and not np.isnan(sol.R)
    assert np.all(np.diff(sol.T) <= 0)  # heat flows from hot to cold
    if n == 0 and T_cold == 0.0 and not isinstance(eps, float):
        assert sol.R == np.inf  # eps(0 K) = 0: nothing can be absorbed at 0 K
    else:
        assert 0 < sol.R < np.inf


@pytest.mark.parametrize("eps", [1e-3, 1.0])
def test_emissivity_extremes_and_200_layers(eps):
    N = np.array([2, 7, 50, 200])
    sol = solve_layers(N, links=3, **paper_kw(emissivity=eps, conductivity=AL1100))
    assert np.all(np.isfinite(sol.R)) and np.all(np.diff(sol.R) > 0)
    sol2 = solve_layers(N, links=3, **paper_kw(emissivity=PowerLawEmissivity(eps) if eps < 1
                                               else eps, conductivity=AL6061_T6))
    assert np.all(np.isfinite(sol2.R))


def test_contact_conductance_sweep():
    h = np.logspace(-3, 6, 28)
    contact = np.array([False, False, False, False, True, True])
    # constant eps (k(T) links): more contact, less resistance, down to the merged limit
    a = solve_layers(7, links=3, **paper_kw(conductivity=AL1100), contact=contact,
                     h_contact=h[:, None])
    assert np.all(np.isfinite(a.R)) and np.all(np.diff(a.R) < 0)
    # eps(T) rising with T: a contact that lets the top layers warm up also raises their
    # emissivity, so R has a minimum at h_c ~ 1 W/m^2/K below its merged limit
    b = solve_layers(7, links=3, **paper_kw(emissivity=PowerLawEmissivity(0.05),
                                             conductivity=AL1100),
                     contact=contact, h_contact=h[:, None])
    assert np.all(np.isfinite(b.R))
    k = int(np.argmin(b.R))
    assert 0 < k < len(h) - 1 and b.R[k] < 0.95 * b.R[-1] and 1e-1 < h[k] < 1e2


def test_nonconvergence_says_why():
    with pytest.raises(ConvergenceError, match="did not converge in max_iter = 1"):
        solve_layers(200, links=3, **paper_kw(emissivity=PowerLawEmissivity(0.05),
                                               conductivity=AL1100), view_factor=0.9,
                     max_iter=1)


@settings(max_examples=30, deadline=None)
@given(N=st.integers(2, 30), n=st.integers(0, 60), eps=st.floats(0.01, 1.0))
def test_coupled_R_rises_with_N(N, n, eps):
    kw = paper_kw(emissivity=PowerLawEmissivity(eps, 300.0) if eps < 0.7 else eps,
                  conductivity=AL1100)
    sol = solve_layers(np.array([N, N + 1]), links=n, **kw)
    assert sol.R[1] > sol.R[0]


# ------------------------------------------------------------------------ bad input

@pytest.mark.parametrize("kw, name", [
    (dict(n_layers=1), "n_layers"), (dict(n_layers=3.5), "n_layers"), (dict(links=-1), "links"),
    (dict(links=1.5), "links"), (dict(T_cold=400.0), "T_cold"), (dict(emissivity=0.0),
                                                                 "emissivity"),
    (dict(emissivity=1.5), "emissivity"), (dict(h_contact=0.0), "h_contact"),
    (dict(view_factor=0.0), "view_factor"), (dict(view_factor=1.1), "view_factor"),
    (dict(area=-1.0), "area"), (dict(link_length=0.0), "link_length"),
    (dict(links=np.array([1, 2])), "links"), (dict(cold_boundary="warm"), "cold_boundary"),
    (dict(T_env=-1.0), "T_env"),
])
def test_solver_bad_input(kw, name):
    args = dict(n_layers=7, links=3, **paper_kw())
    args.update(kw)
    N = args.pop("n_layers")
    with pytest.raises(ValueError, match=name):
        solve_layers(N, **args)


def test_every_gap_merged_is_refused():
    with pytest.raises(ValueError, match="h_contact = inf in every gap"):
        solve_layers(3, links=3, **paper_kw(), contact=True, h_contact=np.inf)
