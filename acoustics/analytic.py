"""Closed-form reference solutions used to verify the FEM.

Sound-hard (rigid) circular cylinder of radius ``a`` at the origin, unit plane
wave ``exp(i k x)`` (time convention ``exp(-i omega t)``); the scattered field is
the classical series (Morse & Ingard, *Theoretical Acoustics*, 1968, Sec. 8.1):

    p_s(r, phi) = - sum_{n>=0} eps_n i^n J_n'(k a) / H_n'(k a) H_n(k r) cos(n phi),

with ``eps_0 = 1``, ``eps_n = 2`` and ``H_n = H_n^(1)``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import special

from origami_core.validation import check_range

__all__ = ["rigid_cylinder_scattered", "series_terms"]


def series_terms(ka: float, kr_max: float) -> int:
    """Number of terms for round-off accuracy of the series up to ``k r = kr_max``."""
    return int(max(ka, 1.0) + 12.0 * max(ka, 1.0) ** (1 / 3) + 20)


def rigid_cylinder_scattered(x: ArrayLike, y: ArrayLike, k: float, a: float,
                             n_terms: int | None = None) -> NDArray[np.complex128]:
    """Scattered pressure of a rigid cylinder of radius ``a`` [m] in a unit plane wave.

    ``x, y`` [m] broadcast; points with ``r < a`` are evaluated by the same
    series (its analytic continuation), which is what an error integral over a
    polygonal approximation of the circle needs.

    >>> p = rigid_cylinder_scattered(2.0, 0.0, 2.0, 0.5)
    >>> bool(np.isfinite(p))
    True
    """
    check_range("k", k, 0.0, lo_open=True, unit="rad/m")
    check_range("a", a, 0.0, lo_open=True, unit="m")
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    r = np.hypot(x, y)
    phi = np.arctan2(y, x)
    n_terms = n_terms or series_terms(k * a, k * float(r.max(initial=a)))
    n = np.arange(n_terms)[:, None]
    eps = np.where(n == 0, 1.0, 2.0)
    coef = -eps * (1j**n) * special.jvp(n, k * a) / special.h1vp(n, k * a)
    kr = (k * r).ravel()[None, :]
    terms = coef * special.hankel1(n, kr) * np.cos(n * phi.ravel()[None, :])
    return terms.sum(axis=0).reshape(x.shape)
