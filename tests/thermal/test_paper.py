"""Eq. Thermal_R (Sec. "Adjustable heat shield") with the paper's printed inputs (the paper
prints no R), and bad input."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from origami_core.cases import CaseError
from thermal import PAPER_SHIELD, paper_fluxes, paper_link_share, paper_resistance
from thermal.claims import eq_thermal_r

P = PAPER_SHIELD


def test_paper_R_deployed_7_layers():
    # Eq. Thermal_R with the paper's printed inputs (sigma = 5.7e-8): R(N = 7, n = 3).  The
    # paper prints no R; 63.706 is our evaluation, checked against the hand evaluation of
    # thermal.claims (only round-off allowed)
    assert paper_resistance(7, 3, **P) == pytest.approx(eq_thermal_r(7, 3)[0], rel=1e-12)
    assert paper_resistance(7, 3, **P) == pytest.approx(63.706, abs=5e-4)


def test_paper_R_swayed_5_layers():
    # the 5-layer state after the top two gaps collapse (our evaluation, not printed)
    assert paper_resistance(5, 3, **P) == pytest.approx(eq_thermal_r(5, 3)[0], rel=1e-12)


def test_R_by_hand():
    # independent hand evaluation of the two terms (per gap):
    # q_sheets = 5.7e-8 (383^4 - 36^4) / (2/0.05 - 1); q_links = n w t k (T1 - T2) / (d A)
    q_sheets = 5.7e-8 * (383.0**4 - 36.0**4) / 39.0
    q_links = 3 * 0.5 * 1e-3 * 237.0 * 347.0 / (0.4 * 249.75)
    assert q_sheets == pytest.approx(31.44644, abs=1e-5)  # 5.7e-8 * 21515983105 / 39
    assert q_links == pytest.approx(1.234820, abs=1e-6)  # 3 * 41.1195 / 99.9
    assert paper_resistance(7, 3, **P) == pytest.approx(6 * 347.0 / (q_sheets + q_links),
                                                        rel=1e-14)


@pytest.mark.parametrize("n, paper_pct", [(3, 3.8), (12, 13.6), (48, 38.6)])
def test_link_share(n, paper_pct):
    # shares of the heat through the links (PAPER_NOTES: ~3.8 %, 13.6 %, 38.6 %), from the hand
    # terms above; the quoted values are rounded to 0.1 % -> abs tolerance 0.05 %
    q_sheets = 5.7e-8 * (383.0**4 - 36.0**4) / 39.0
    q_links = n * 0.5 * 1e-3 * 237.0 * 347.0 / (0.4 * 249.75)
    hand = q_links / (q_sheets + q_links)
    got = paper_link_share(7, n, **P)
    assert got == pytest.approx(hand, rel=1e-12)
    assert 100 * got == pytest.approx(paper_pct, abs=0.05)


def test_link_share_independent_of_N():
    shares = paper_link_share(np.arange(2, 21), 12, **P)
    assert np.ptp(shares) < 1e-15


def test_R_linear_in_N_minus_1():
    N = np.arange(2, 201)
    R = paper_resistance(N, 3, **P)
    np.testing.assert_allclose(R / (N - 1), R[0], rtol=1e-13)


def test_broadcasting_over_all_arguments():
    R = paper_resistance(np.arange(2, 6)[:, None, None], np.arange(3)[None, :, None],
                         **{**P, "emissivity": np.array([0.05, 0.5])})
    assert R.shape == (4, 3, 2)
    assert R[1, 2, 0] == pytest.approx(paper_resistance(3, 2, **P), rel=1e-15)
    assert np.ndim(paper_resistance(7, 3, **P)) == 0


def test_fluxes_sum_to_R():
    qs, ql = paper_fluxes(7, 12, **P)
    assert paper_resistance(7, 12, **P) == pytest.approx(347.0 / (qs + ql), rel=1e-15)


@given(N=st.integers(2, 500), n=st.integers(0, 1000))
def test_R_rises_with_N_and_falls_with_n(N, n):
    assert paper_resistance(N + 1, n, **P) > paper_resistance(N, n, **P)
    assert paper_resistance(N, n + 1, **P) < paper_resistance(N, n, **P)


@pytest.mark.parametrize("kw, name", [
    (dict(N=1), "N"), (dict(N=2.5), "N"), (dict(N=np.nan), "N"), (dict(n=-1), "n"),
    (dict(n=0.5), "n"), (dict(T_cold=383.0), "T_cold"), (dict(T_cold=400.0), "T_cold"),
    (dict(T_cold=-1.0), "T_cold"), (dict(T_hot=0.0), "T_hot"), (dict(emissivity=0.0), "emissivity"),
    (dict(emissivity=1.2), "emissivity"), (dict(area=0.0), "area"),
    (dict(link_length=-0.4), "link_length"), (dict(link_width=0.0), "link_width"),
    (dict(link_thickness=0.0), "link_thickness"), (dict(conductivity=-1.0), "conductivity"),
    (dict(sigma=0.0), "sigma"),
])
def test_bad_input_names_parameter_and_range(kw, name):
    args = {**P, "N": 7, "n": 3, **kw}
    N, n = args.pop("N"), args.pop("n")
    with pytest.raises(ValueError, match=rf"^{name} = .*(range|integer)") as err:
        paper_resistance(N, n, **args)
    assert isinstance(err.value, CaseError)


def test_bool_is_not_a_count():
    with pytest.raises(ValueError, match="n = True is not an integer"):
        paper_resistance(7, True, **P)


def test_emissivity_one_is_allowed():
    # eps = 1: black plates, 2/eps - 1 = 1
    R = paper_resistance(2, 0, **{**P, "emissivity": 1.0})
    assert R == pytest.approx(347.0 / (5.7e-8 * (383.0**4 - 36.0**4)), rel=1e-14)
