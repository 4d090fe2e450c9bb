"""Input checks and the suite's error types: the lowest layer, imported by everything.

Every check raises :class:`ParameterError` (a ``ValueError``) whose message
names the parameter, the offending value and the allowed range, so the CLI can
print it as one line and exit with status 2.  A solver that cannot converge
raises :class:`ConvergenceError` (the CLI exits with status 3).  This module
imports nothing of the suite.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["ParameterError", "ConvergenceError", "check_range", "check_count",
           "check_positive", "check_run_name", "RUN_NAME_MAX"]

#: Longest run name (one path component; file systems allow 255 bytes).
RUN_NAME_MAX = 100
_RUN_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]*")


class ParameterError(ValueError):
    """A parameter (or case file) is invalid; the message is one line for the user."""


class ConvergenceError(RuntimeError):
    """An iterative solver stopped without meeting its tolerance; the message says where."""


def _interval(lo, hi, lo_open, hi_open, unit) -> str:
    left = "(" if lo_open or lo is None else "["
    right = ")" if hi_open or hi is None else "]"
    lo_s = "-inf" if lo is None else f"{lo:g}"
    hi_s = "inf" if hi is None else f"{hi:g}"
    u = f" {unit}" if unit else ""
    return f"{left}{lo_s}, {hi_s}{right}{u}"


def check_range(
    name: str,
    value: Any,
    lo: float | None = None,
    hi: float | None = None,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
    unit: str = "",
) -> None:
    """Raise :class:`ParameterError` unless every element of ``value`` lies in the range.

    ``value`` may be a scalar or an array; NaN is always rejected.

    >>> check_range("a", 0.04, 0.0, lo_open=True, unit="m")
    >>> check_range("a", -1.0, 0.0, lo_open=True, unit="m")
    Traceback (most recent call last):
    ...
    origami_core.validation.ParameterError: a = -1 m is outside the allowed range (0, inf) m
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{name} = {value!r} is not a number; allowed range "
                             f"{_interval(lo, hi, lo_open, hi_open, unit)}") from exc
    bad = np.isnan(arr)
    if lo is not None:
        bad |= (arr <= lo) if lo_open else (arr < lo)
    if hi is not None:
        bad |= (arr >= hi) if hi_open else (arr > hi)
    if np.any(bad):
        shown = arr[bad].flat[0] if arr.ndim else float(arr)
        u = f" {unit}" if unit else ""
        raise ParameterError(f"{name} = {shown:g}{u} is outside the allowed range "
                             f"{_interval(lo, hi, lo_open, hi_open, unit)}")


def check_positive(name: str, value: ArrayLike, unit: str = "") -> NDArray[np.float64]:
    """Return ``value`` as a float array after checking every element is > 0 and finite."""
    arr = np.asarray(value, dtype=float)
    check_range(name, arr, 0.0, np.inf, lo_open=True, hi_open=True, unit=unit)
    return arr


def check_count(name: str, value: ArrayLike, lo: int, hi: int | None = None,
                ) -> NDArray[np.int64]:
    """Return ``value`` as an int array after checking it holds integers in [lo, hi].

    Integer-valued floats (7.0) are accepted; 2.5, NaN, inf and booleans are not.

    >>> check_count("N", [2, 7], 2).tolist()
    [2, 7]
    >>> check_count("N", 2.5, 2)
    Traceback (most recent call last):
    ...
    origami_core.validation.ParameterError: N = 2.5 is not an integer; allowed: integers >= 2
    """
    allowed = f"integers >= {lo}" if hi is None else f"integers in [{lo}, {hi}]"
    arr = np.asarray(value)
    if arr.dtype == bool or not np.issubdtype(arr.dtype, np.number):
        raise ParameterError(f"{name} = {value!r} is not an integer; allowed: {allowed}")
    f = arr.astype(float)
    bad = ~np.isfinite(f) | (f != np.round(f))
    if np.any(bad):
        shown = f[bad].flat[0] if f.ndim else float(f)
        raise ParameterError(f"{name} = {shown:g} is not an integer; allowed: {allowed}")
    out_of = (f < lo) | ((f > hi) if hi is not None else False)
    if np.any(out_of):
        shown = f[out_of].flat[0] if f.ndim else float(f)
        raise ParameterError(f"{name} = {shown:g} is outside the allowed range: {allowed}")
    return f.astype(np.int64)


def check_run_name(name: Any, what: str = "[case] name") -> str:
    """Return ``name`` if it is one safe path component, else raise :class:`ParameterError`.

    A run name is what ``<out>/<name>`` is built from: letters, digits, ``_``, ``-``
    and ``.``, starting with a letter, digit or ``_`` (so never ``.``, ``..``, a hidden
    name or an option), at most :data:`RUN_NAME_MAX` characters.

    >>> check_run_name("basic_assembly")
    'basic_assembly'
    >>> check_run_name("x/../../victim")
    Traceback (most recent call last):
    ...
    origami_core.validation.ParameterError: [case] name = 'x/../../victim' is not a safe ...
    """
    allowed = (f"allowed: 1 to {RUN_NAME_MAX} letters, digits, '_', '-', '.', starting with "
               "a letter, digit or '_'")
    if not isinstance(name, str) or len(name) > RUN_NAME_MAX or not _RUN_NAME.fullmatch(name):
        raise ParameterError(f"{what} = {name!r} is not a safe run name: {allowed}")
    return name
