"""The paper's heat-shield model, Eq. Thermal_R (Tu & Filipov, Sec. "Adjustable heat shield").

The thermal resistance per unit area of N parallel grey plates of emissivity
eps (vacuum, no edge losses) joined through each of the N - 1 gaps by n links
of length d, width w, thickness t and conductivity k is

    q''_sheets = sigma (T1^4 - T2^4) / ((2/eps - 1) (N - 1))
    q''_links  = n w t k (T1 - T2) / ((N - 1) d A)
    R          = (T1 - T2) / (q''_sheets + q''_links)            [m^2 K / W]

(radiation between two infinite parallel grey plates,
q'' = sigma (T_a^4 - T_b^4) / (1/eps_a + 1/eps_b - 1), Incropera & DeWitt,
Eq. 13.24, in series over N - 1 identical gaps, in parallel with Fourier
conduction through the links).  The paper's *second* line of Eq. Thermal_R
writes ``a`` where sigma is meant; the (N - 1) factor and the link term are
right.  Because every gap carries the same flux, the coupled per-layer model
of :mod:`thermal.solver` telescopes to this formula exactly when eps and k are
constant (checked in the tests to 1e-10).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .checks import check_count, check_emissivity, check_positive, check_temperatures
from .constants import SIGMA_PAPER

__all__ = ["paper_resistance", "paper_fluxes", "paper_link_share"]

Array = NDArray[np.float64]


def _checked(N, n, T_hot, T_cold, area, link_length, link_width, link_thickness, emissivity,
             conductivity, sigma):
    N = check_count("N", N, 2)
    n = check_count("n", n, 0)
    th, tc = check_temperatures(T_hot, T_cold)
    area = check_positive("area", area, "m^2")
    d = check_positive("link_length", link_length, "m")
    w = check_positive("link_width", link_width, "m")
    t = check_positive("link_thickness", link_thickness, "m")
    eps = check_emissivity("emissivity", emissivity)
    k = np.asarray(conductivity, dtype=float)
    from origami_core.validation import check_range

    check_range("conductivity", k, 0.0, np.inf, hi_open=True, unit="W/m/K")
    sigma = check_positive("sigma", sigma, "W/m^2/K^4")
    return N, n, th, tc, area, d, w, t, eps, k, sigma


def paper_fluxes(N: ArrayLike, n: ArrayLike, *, T_hot: ArrayLike, T_cold: ArrayLike,
                 area: ArrayLike, link_length: ArrayLike, link_width: ArrayLike,
                 link_thickness: ArrayLike, emissivity: ArrayLike, conductivity: ArrayLike,
                 sigma: ArrayLike = SIGMA_PAPER) -> tuple[Array, Array]:
    """The two terms of Eq. Thermal_R's denominator, ``(q''_sheets, q''_links)`` [W/m^2].

    Same arguments as :func:`paper_resistance`; both outputs broadcast over all of them.
    """
    N, n, th, tc, area, d, w, t, eps, k, sigma = _checked(
        N, n, T_hot, T_cold, area, link_length, link_width, link_thickness, emissivity,
        conductivity, sigma)
    gaps = N - 1.0
    q_sheets = sigma * (th**4 - tc**4) / ((2.0 / eps - 1.0) * gaps)
    q_links = n * w * t * k * (th - tc) / (gaps * d * area)
    for name, q in (("q''_sheets", q_sheets), ("q''_links", q_links)):
        if not np.all(np.isfinite(q)):  # e.g. an area of 1e-300 m^2: never a silent R = 0
            raise ValueError(f"Eq. Thermal_R: {name} overflows double precision for these "
                             "inputs; check area, link sizes, conductivity and sigma")
    return np.broadcast_arrays(np.asarray(q_sheets, float), np.asarray(q_links, float))


def paper_resistance(N: ArrayLike, n: ArrayLike, *, T_hot: ArrayLike, T_cold: ArrayLike,
                     area: ArrayLike, link_length: ArrayLike, link_width: ArrayLike,
                     link_thickness: ArrayLike, emissivity: ArrayLike, conductivity: ArrayLike,
                     sigma: ArrayLike = SIGMA_PAPER) -> Array:
    """Thermal resistance R [m^2 K / W] of the paper's Eq. Thermal_R, broadcast over all arrays.

    Parameters
    ----------
    N : total number of layers (integer >= 2).
    n : number of links per gap ("per layer" in the paper; integer >= 0).
    T_hot, T_cold : temperatures of the hot and cold outer layers [K], 0 <= T_cold < T_hot.
    area : area A of one sheet [m^2] (> 0).
    link_length, link_width, link_thickness : d, w, t of a link [m] (> 0).
    emissivity : emissivity eps of the sheets, in (0, 1].
    conductivity : conductivity k of the links [W/m/K] (>= 0).
    sigma : Stefan-Boltzmann constant [W/m^2/K^4]; default the paper's rounded
        5.7e-8 (:data:`thermal.constants.SIGMA` is the CODATA value).

    Returns
    -------
    R : ndarray of the broadcast shape (0-d for scalar input) [m^2 K / W].

    Examples
    --------
    The paper's 7-layer shield with three links per gap (Sec. "Adjustable heat shield"):

    >>> from thermal.constants import PAPER_SHIELD
    >>> round(float(paper_resistance(7, 3, **PAPER_SHIELD)), 2)
    63.71
    """
    q_sheets, q_links = paper_fluxes(
        N, n, T_hot=T_hot, T_cold=T_cold, area=area, link_length=link_length,
        link_width=link_width, link_thickness=link_thickness, emissivity=emissivity,
        conductivity=conductivity, sigma=sigma)
    th, tc = np.broadcast_arrays(np.asarray(T_hot, float), np.asarray(T_cold, float))
    dT = np.broadcast_to(th - tc, q_sheets.shape)
    return dT / (q_sheets + q_links)


def paper_link_share(N: ArrayLike, n: ArrayLike, **kw) -> Array:
    """Share of the heat flux carried by the links, q''_links / (q''_sheets + q''_links).

    Independent of N in Eq. Thermal_R (both terms carry 1/(N - 1)).  Keyword
    arguments as :func:`paper_resistance`.
    """
    q_sheets, q_links = paper_fluxes(N, n, **kw)
    return q_links / (q_sheets + q_links)
