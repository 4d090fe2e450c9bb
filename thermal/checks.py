"""Input checks shared by the thermal models: one-line ValueErrors naming the parameter.

All checks raise :class:`origami_core.cases.CaseError` (a ``ValueError``) whose
message names the parameter, the offending value and the allowed range, so the
CLI prints it as one line and exits with status 2.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from origami_core.cases import CaseError, check_range

__all__ = ["check_count", "check_temperatures", "check_positive", "check_emissivity"]


def check_count(name: str, value: ArrayLike, lo: int) -> NDArray[np.int64]:
    """Return ``value`` as an int array after checking it holds integers >= ``lo``.

    Integer-valued floats (7.0) are accepted; 2.5, NaN, inf and booleans are not.

    >>> check_count("N", [2, 7], 2).tolist()
    [2, 7]
    >>> check_count("N", 2.5, 2)
    Traceback (most recent call last):
    ...
    origami_core.cases.CaseError: N = 2.5 is not an integer; allowed: integers >= 2
    """
    arr = np.asarray(value)
    if arr.dtype == bool or not np.issubdtype(arr.dtype, np.number):
        raise CaseError(f"{name} = {value!r} is not an integer; allowed: integers >= {lo}")
    f = arr.astype(float)
    bad = ~np.isfinite(f) | (f != np.round(f))
    if np.any(bad):
        shown = f[bad].flat[0] if f.ndim else float(f)
        raise CaseError(f"{name} = {shown:g} is not an integer; allowed: integers >= {lo}")
    check_range(name, f, lo)
    return f.astype(np.int64)


def check_positive(name: str, value: ArrayLike, unit: str = "") -> NDArray[np.float64]:
    """Return ``value`` as a float array after checking every element is > 0 and finite."""
    arr = np.asarray(value, dtype=float)
    check_range(name, arr, 0.0, np.inf, lo_open=True, hi_open=True, unit=unit)
    return arr


def check_emissivity(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """Return ``value`` as a float array after checking it lies in (0, 1]."""
    arr = np.asarray(value, dtype=float)
    check_range(name, arr, 0.0, 1.0, lo_open=True)
    return arr


def check_temperatures(T_hot: ArrayLike, T_cold: ArrayLike,
                       ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Check 0 < T_hot < inf and 0 <= T_cold < T_hot (element-wise, broadcast) [K].

    >>> check_temperatures(383.0, 400.0)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    origami_core.cases.CaseError: T_cold = 400 K must be below T_hot = 383 K; allowed ...
    """
    th = np.asarray(T_hot, dtype=float)
    tc = np.asarray(T_cold, dtype=float)
    check_range("T_hot", th, 0.0, np.inf, lo_open=True, hi_open=True, unit="K")
    check_range("T_cold", tc, 0.0, np.inf, hi_open=True, unit="K")
    b_hot, b_cold = np.broadcast_arrays(th, tc)
    bad = b_cold >= b_hot
    if np.any(bad):
        k = np.flatnonzero(bad.ravel())[0]
        raise CaseError(
            f"T_cold = {b_cold.ravel()[k]:g} K must be below T_hot = {b_hot.ravel()[k]:g} K; "
            "allowed range [0, T_hot) K")
    return th, tc
