"""Temperature-dependent emissivity eps(T) and conductivity k(T) of the shield materials.

Conductivity
------------
NIST cryogenic material property fits (Marquardt, Le & Radebaugh, "Cryogenic
material properties database", 11th International Cryocooler Conference, 2000;
NIST Cryogenics Technologies Group, https://trc.nist.gov/cryogenics/materials/):

    log10 k = a + b x + c x^2 + ... + i x^8,   x = log10(T / K),   k in W/(m K)

* aluminium 6061-T6 (UNS A96061): a..i = 0.07918, 1.0957, -0.07277, 0.08084,
  0.02803, -0.09464, 0.04179, -0.00571, 0; data 4-300 K, fit error 0.5 %.
* aluminium 1100 (UNS A91100): a..i = 23.39172, -148.5733, 422.1917,
  -653.6664, 607.0402, -346.152, 118.4276, -22.2781, 1.770187; data and
  equation range 4-300 K.

Outside the fitted range we continue (stated approximations, continuous in k):
below T_lo = 4 K with k proportional to T (the impurity-limited electronic
conduction of a metal, k ~ T at low T), above T_hi = 300 K with k constant
(pure Al varies by < 2 % between 300 and 400 K, Incropera & DeWitt Table A.1:
237 -> 240 W/m/K).  The link conduction needs the conductivity integral
K(T) = int_0^T k dT' (Fourier's law through a link whose ends sit at T_a and
T_b carries (w t / d) (K(T_a) - K(T_b))); it is tabulated once on a uniform
grid in ln T by Gauss-Legendre quadrature and evaluated by cubic Hermite
interpolation with the exact slopes, so K and dK/dT are evaluated in O(1)
per point without a search.

Emissivity
----------
The Hagen-Rubens relation for a metal (normal spectral emissivity
eps_lambda ~ 0.365 sqrt(r_e / lambda); integrated with Planck's law the total
emissivity goes as sqrt(r_e T), Parker & Abbott, "Theoretical and experimental
studies of the total emittance of metals", NASA SP-55 (1965); Siegel & Howell,
Thermal Radiation Heat Transfer, Sec. on radiative properties of metals) gives,
for a temperature-independent resistivity r_e, eps(T) = eps_ref sqrt(T / T_ref).
:class:`PowerLawEmissivity` takes the exponent as a parameter (0.5 by default;
1 for a pure metal whose r_e ~ T) and is calibrated to eps_ref at T_ref (the
paper's eps = 0.05 at 300 K by default), capped at 1.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from origami_core.validation import check_range

__all__ = [
    "ConstantEmissivity",
    "PowerLawEmissivity",
    "ConstantConductivity",
    "LogPolyConductivity",
    "AL1100",
    "AL6061_T6",
    "CONDUCTIVITIES",
    "emissivity_model",
    "conductivity_model",
]

Array = NDArray[np.float64]


# ----------------------------------------------------------------------- emissivity

@dataclass(frozen=True)
class ConstantEmissivity:
    """A grey surface of constant emissivity ``value`` in (0, 1]."""

    value: float

    def __post_init__(self) -> None:
        check_range("emissivity", self.value, 0.0, 1.0, lo_open=True)

    def __call__(self, T: ArrayLike) -> Array:
        return np.full(np.shape(T), float(self.value))

    def slope(self, T: ArrayLike) -> Array:
        """d eps / dT [1/K] (zero)."""
        return np.zeros(np.shape(T))


@dataclass(frozen=True)
class PowerLawEmissivity:
    """eps(T) = min(eps_ref (T / T_ref)^exponent, 1): Hagen-Rubens scaling of a metal.

    ``exponent`` 0.5: temperature-independent resistivity (alloys); 1: r_e ~ T
    (pure metals).  eps(0) = 0: a surface at 0 K absorbs nothing.

    >>> e = PowerLawEmissivity(0.05, 300.0)
    >>> round(float(e(383.0)), 5)
    0.05649
    """

    eps_ref: float
    T_ref: float = 300.0
    exponent: float = 0.5

    def __post_init__(self) -> None:
        check_range("eps_ref", self.eps_ref, 0.0, 1.0, lo_open=True)
        check_range("T_ref", self.T_ref, 0.0, lo_open=True, unit="K")
        check_range("exponent", self.exponent, 0.0, 4.0)

    def __call__(self, T: ArrayLike) -> Array:
        T = np.maximum(np.asarray(T, dtype=float), 0.0)
        return np.minimum(self.eps_ref * (T / self.T_ref) ** self.exponent, 1.0)

    def slope(self, T: ArrayLike) -> Array:
        """d eps / dT [1/K]; 0 above the cap eps = 1, finite at T -> 0 only for exponent >= 1."""
        T = np.maximum(np.asarray(T, dtype=float), 1e-300)
        raw = self.eps_ref * (T / self.T_ref) ** self.exponent
        return np.where(raw < 1.0, self.exponent * raw / T, 0.0)


# --------------------------------------------------------------------- conductivity

@dataclass(frozen=True)
class ConstantConductivity:
    """A link material of constant conductivity ``value`` [W/m/K]."""

    value: float
    name: str = "constant"

    def __post_init__(self) -> None:
        check_range("conductivity", self.value, 0.0, np.inf, hi_open=True, unit="W/m/K")

    def __call__(self, T: ArrayLike) -> Array:
        return np.full(np.shape(T), float(self.value))

    def integral(self, T: ArrayLike) -> tuple[Array, Array]:
        """(K(T) = int_0^T k dT' [W/m], dK/dT = k [W/m/K])."""
        T = np.asarray(T, dtype=float)
        return self.value * T, np.full(T.shape, float(self.value))


_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(8)


@dataclass(frozen=True, eq=False)
class LogPolyConductivity:
    """NIST-form fit ``log10 k = sum_m c_m (log10 T)^m`` on [T_lo, T_hi], continued outside.

    Below T_lo: k = k(T_lo) T / T_lo; above T_hi: k = k(T_hi).  ``integral``
    returns the conductivity integral from 0 K and its slope, from a table of
    ``n_table`` nodes uniform in ln T (relative interpolation error < 1e-10,
    checked against adaptive quadrature in the tests).
    """

    name: str
    coeffs: tuple[float, ...]
    T_lo: float
    T_hi: float
    source: str = ""
    n_table: int = 1025
    _table: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        check_range("T_lo", self.T_lo, 0.0, lo_open=True, unit="K")
        check_range("T_hi", self.T_hi, self.T_lo, lo_open=True, unit="K")
        u = np.linspace(np.log(self.T_lo), np.log(self.T_hi), self.n_table)
        h = u[1] - u[0]
        # K on the nodes: Gauss-Legendre on each interval of int k(e^u) e^u du
        mid = 0.5 * (u[:-1] + u[1:])
        uq = mid[:, None] + 0.5 * h * _GAUSS_X[None, :]
        Tq = np.exp(uq)
        parts = 0.5 * h * (self._fit(Tq) * Tq) @ _GAUSS_W
        k_lo = float(self._fit(np.array(self.T_lo)))
        K0 = 0.5 * k_lo * self.T_lo  # int_0^T_lo of the linear continuation
        K = K0 + np.concatenate([[0.0], np.cumsum(parts)])
        m = self._fit(np.exp(u)) * np.exp(u)  # dK/du = k T at the nodes
        # cubic Hermite on each interval in x = (u - u_i) / h, as power-series coefficients
        c0, c1 = K[:-1], h * m[:-1]
        c2 = 3 * (K[1:] - K[:-1]) - h * (2 * m[:-1] + m[1:])
        c3 = 2 * (K[:-1] - K[1:]) + h * (m[:-1] + m[1:])
        self._table.update(u0=u[0], h=h, K=K, c=(c0, c1, c2, c3), k_lo=k_lo,
                           k_hi=float(self._fit(np.array(self.T_hi))))

    def _fit(self, T: Array) -> Array:
        x = np.log10(T)
        return 10.0 ** np.polynomial.polynomial.polyval(x, self.coeffs)

    def __call__(self, T: ArrayLike) -> Array:
        """k(T) [W/m/K]."""
        T = np.asarray(T, dtype=float)
        tab = self._table
        inside = self._fit(np.clip(T, self.T_lo, self.T_hi))
        return np.where(T < self.T_lo, tab["k_lo"] * np.maximum(T, 0.0) / self.T_lo,
                        np.where(T > self.T_hi, tab["k_hi"], inside))

    def integral(self, T: ArrayLike) -> tuple[Array, Array]:
        """(K(T) = int_0^T k dT' [W/m], dK/dT [W/m/K]) by cubic Hermite in ln T."""
        T = np.asarray(T, dtype=float)
        tab = self._table
        h = tab["h"]
        c0, c1, c2, c3 = tab["c"]
        Tc = np.clip(T, self.T_lo, self.T_hi)
        s = (np.log(Tc) - tab["u0"]) * (1.0 / h)
        i = np.minimum(s.astype(np.int64), self.n_table - 2)
        x = s - i
        a3, a2, a1 = c3[i], c2[i], c1[i]
        K = ((a3 * x + a2) * x + a1) * x + c0[i]
        dK = ((3.0 * a3 * x + 2.0 * a2) * x + a1) / (h * Tc)
        lo, hi = T < self.T_lo, T > self.T_hi
        if lo.any():
            Tp = np.maximum(T, 0.0)
            K = np.where(lo, 0.5 * tab["k_lo"] * Tp**2 / self.T_lo, K)
            dK = np.where(lo, tab["k_lo"] * Tp / self.T_lo, dK)
        if hi.any():
            K = np.where(hi, tab["K"][-1] + tab["k_hi"] * (T - self.T_hi), K)
            dK = np.where(hi, tab["k_hi"], dK)
        return K, dK


_NIST = "NIST Cryogenic Material Properties (Marquardt, Le & Radebaugh 2000), trc.nist.gov"

AL6061_T6 = LogPolyConductivity(
    "Al 6061-T6",
    (0.07918, 1.0957, -0.07277, 0.08084, 0.02803, -0.09464, 0.04179, -0.00571, 0.0),
    T_lo=4.0, T_hi=300.0, source=_NIST + ", 6061-T6 Aluminum (UNS A96061)")
"""Aluminium 6061-T6 conductivity, NIST fit (data 4-300 K, 0.5 % error)."""

AL1100 = LogPolyConductivity(
    "Al 1100",
    (23.39172, -148.5733, 422.1917, -653.6664, 607.0402, -346.152, 118.4276, -22.2781,
     1.770187),
    T_lo=4.0, T_hi=300.0, source=_NIST + ", 1100 Aluminum (UNS A91100)")
"""Commercially pure aluminium 1100 conductivity, NIST fit (4-300 K)."""

CONDUCTIVITIES = {"al1100": AL1100, "al6061-t6": AL6061_T6}
"""Named link materials of the case files."""


def emissivity_model(model: str, eps: float, *, T_ref: float = 300.0, exponent: float = 0.5):
    """The emissivity of a case: ``"constant"`` or ``"hagen-rubens"`` (power law in T)."""
    if model == "constant":
        return ConstantEmissivity(eps)
    if model == "hagen-rubens":
        return PowerLawEmissivity(eps, T_ref, exponent)
    raise ValueError(f"emissivity_model = {model!r} is not one of 'constant', 'hagen-rubens'")


def conductivity_model(model: str, k: float):
    """The link conductivity of a case: ``"constant"`` (value ``k``) or a NIST material name."""
    if model == "constant":
        return ConstantConductivity(k)
    if model in CONDUCTIVITIES:
        return CONDUCTIVITIES[model]
    raise ValueError(f"conductivity_model = {model!r} is not one of 'constant', "
                     + ", ".join(repr(m) for m in CONDUCTIVITIES))
