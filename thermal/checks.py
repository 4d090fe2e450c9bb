"""Input checks shared by the thermal models: one-line ValueErrors naming the parameter.

All checks raise :class:`origami_core.validation.ParameterError` (a ``ValueError``) whose
message names the parameter, the offending value and the allowed range, so the
CLI prints it as one line and exits with status 2.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from origami_core.cases import CaseError
from origami_core.validation import check_count, check_positive, check_range

__all__ = ["check_count", "check_temperatures", "check_positive", "check_emissivity", "T_MAX"]


def check_emissivity(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """Return ``value`` as a float array after checking it lies in (0, 1]."""
    arr = np.asarray(value, dtype=float)
    check_range(name, arr, 0.0, 1.0, lo_open=True)
    return arr


#: Highest temperature the thermal models accept [K].
T_MAX = 1e5


def check_temperatures(T_hot: ArrayLike, T_cold: ArrayLike,
                       ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Check 0 < T_hot <= T_MAX and 0 <= T_cold < T_hot (element-wise, broadcast) [K].

    :data:`T_MAX` (1e5 K) is far above any shield (and keeps T^4 finite).

    >>> check_temperatures(383.0, 400.0)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    origami_core.validation.ParameterError: T_cold = 400 K must be below T_hot = 383 K; allowed ...
    """
    th = np.asarray(T_hot, dtype=float)
    tc = np.asarray(T_cold, dtype=float)
    check_range("T_hot", th, 0.0, T_MAX, lo_open=True, unit="K")
    check_range("T_cold", tc, 0.0, T_MAX, hi_open=True, unit="K")
    b_hot, b_cold = np.broadcast_arrays(th, tc)
    bad = b_cold >= b_hot
    if np.any(bad):
        k = np.flatnonzero(bad.ravel())[0]
        raise CaseError(
            f"T_cold = {b_cold.ravel()[k]:g} K must be below T_hot = {b_hot.ravel()[k]:g} K; "
            "allowed range [0, T_hot) K")
    return th, tc
