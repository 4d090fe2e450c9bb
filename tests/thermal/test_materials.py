"""eps(T) and k(T): the NIST fits, their continuation, the conductivity integral."""

import numpy as np
import pytest
import scipy.integrate as si

from thermal import AL1100, AL6061_T6, ConstantConductivity, PowerLawEmissivity
from thermal.materials import conductivity_model, emissivity_model


def test_nist_6061_fit_by_hand():
    # NIST 6061-T6 (UNS A96061): log10 k = sum c_m (log10 T)^m, evaluated by hand at 100 K
    c = [0.07918, 1.0957, -0.07277, 0.08084, 0.02803, -0.09464, 0.04179, -0.00571, 0.0]
    x = 2.0  # log10(100)
    hand = 10 ** sum(cm * x**m for m, cm in enumerate(c))
    assert float(AL6061_T6(100.0)) == pytest.approx(hand, rel=1e-14)
    assert 90 < hand < 105  # ~98 W/m/K: 6061-T6 at 100 K


def test_nist_1100_fit_by_hand():
    c = [23.39172, -148.5733, 422.1917, -653.6664, 607.0402, -346.152, 118.4276, -22.2781,
         1.770187]
    x = np.log10(300.0)
    hand = 10 ** sum(cm * x**m for m, cm in enumerate(c))
    # the alternating coefficients cancel (sum |c_m x^m| ~ 1.1e5 for a result of 2.3): Horner and
    # the power sum differ by up to ~1e5 eps_mach in log10 k, i.e. ~1e-11 in k
    assert float(AL1100(300.0)) == pytest.approx(hand, rel=1e-10)
    # commercially pure Al at room temperature: about 10 % below pure Al's 237 W/m/K
    assert 200 < hand < 237


@pytest.mark.parametrize("mat", [AL1100, AL6061_T6])
def test_continuation_is_continuous(mat):
    for T0 in (mat.T_lo, mat.T_hi):
        below, above = mat(np.array([T0 * (1 - 1e-9), T0 * (1 + 1e-9)]))
        assert below == pytest.approx(above, rel=1e-6)
    # below T_lo: k ~ T (impurity-limited electrons); above T_hi: constant
    assert float(mat(1.0)) == pytest.approx(float(mat(mat.T_lo)) / mat.T_lo, rel=1e-12)
    assert float(mat(383.0)) == float(mat(mat.T_hi))


@pytest.mark.parametrize("mat", [AL1100, AL6061_T6])
@pytest.mark.parametrize("T", [0.5, 4.0, 20.0, 36.0, 77.0, 150.0, 299.0, 383.0])
def test_conductivity_integral_against_quadrature(mat, T):
    K, dK = mat.integral(np.array(T))
    ref = si.quad(lambda x: float(mat(x)), 0.0, T, points=[mat.T_lo] if T > mat.T_lo else None,
                  epsabs=0, epsrel=1e-13, limit=400)[0]
    assert K == pytest.approx(ref, rel=1e-10)
    assert dK == pytest.approx(float(mat(T)), rel=1e-8)  # slope of the interpolant = k


def test_constant_conductivity_integral():
    K, dK = ConstantConductivity(237.0).integral(np.array([36.0, 383.0]))
    np.testing.assert_allclose(K, 237.0 * np.array([36.0, 383.0]))
    np.testing.assert_allclose(dK, 237.0)


def test_hagen_rubens_sqrt_scaling():
    e = PowerLawEmissivity(0.05, 300.0, 0.5)
    assert float(e(1200.0)) == pytest.approx(0.10, rel=1e-14)  # sqrt(4) = 2
    assert float(e(0.0)) == 0.0
    assert float(e(1e9)) == 1.0  # capped
    T = np.array([36.0, 150.0, 383.0])
    fd = (e(T * (1 + 1e-7)) - e(T * (1 - 1e-7))) / (2e-7 * T)
    np.testing.assert_allclose(e.slope(T), fd, rtol=1e-7)
    assert float(e.slope(1e9)) == 0.0


def test_model_factories_reject_unknown_names():
    with pytest.raises(ValueError, match="emissivity_model = 'grey'"):
        emissivity_model("grey", 0.05)
    with pytest.raises(ValueError, match="conductivity_model = 'copper'"):
        conductivity_model("copper", 400.0)
    with pytest.raises(ValueError, match="eps_ref"):
        PowerLawEmissivity(1.5)
