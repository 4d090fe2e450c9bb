"""Case files: TOML in, validated dataclasses out.

A case file has three tables::

    [case]                 # which pipeline, a name and a one-line description
    name = "basic_assembly"
    pipeline = "kinematics"
    description = "..."

    [params]               # validated into the pipeline's ``Params`` dataclass
    a = 0.04               # SI units
    gamma_deg = 60.0       # angles only ever appear with a ``_deg`` suffix

    [sweep]                # optional: grids over any parameter (see origami_core.sweeps)
    eta_deg = [30, 60, 90]

Parameter dataclasses declare their fields with :func:`param`, which stores the
unit, the allowed range and whether the case key carries ``_deg``.  Inside the
code every angle is in radians.  Every validation failure raises
:class:`CaseError` (a ``ValueError``) whose message names the key, the value and
the allowed range, so the CLI can print it as one line.
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import math
import tomllib
import types
import typing
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .validation import ParameterError, check_range, check_run_name

__all__ = ["CaseError", "Case", "param", "parse_params", "load_case", "case_keys", "check_range",
           "check_run_name", "DEFAULT_FLOAT_LIMIT", "DEFAULT_COUNT_LIMIT", "params_type_hints"]

#: Magnitude limit of a float parameter declared without ``hi`` (a safety net: every
#: declared parameter has its own physical ``hi``; this only keeps 1e308 out of a new one).
DEFAULT_FLOAT_LIMIT = 1e15
#: Upper limit of a count declared without ``hi``.
DEFAULT_COUNT_LIMIT = 1_000_000
#: Largest case file read (a case file is a few hundred bytes).
MAX_CASE_BYTES = 1_000_000


# A case-file problem is a parameter problem: one class, so every check in the suite
# raises what the CLI maps to one line and exit status 2.
CaseError = ParameterError


def param(
    default: Any = dataclasses.MISSING,
    doc: str = "",
    *,
    unit: str = "",
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    hi_open: bool = False,
    angle: bool = False,
    choices: tuple | None = None,
    allow_inf: bool = False,
) -> Any:
    """A dataclass field with a unit, an allowed range and a docstring.

    ``angle=True`` marks a field stored in radians whose case key is
    ``<name>_deg`` in degrees; ``lo``/``hi`` of an angle are given in degrees.
    Sequences as defaults are stored as tuples (dataclasses forbid mutable defaults).
    Case values are always finite (NaN and inf are rejected) unless ``allow_inf``
    lets ``inf`` itself through (a documented limit such as "inf: merge").  A
    field without ``hi`` is capped at :data:`DEFAULT_FLOAT_LIMIT` (floats) or
    :data:`DEFAULT_COUNT_LIMIT` (counts).
    """
    meta = dict(doc=doc, unit=unit, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open,
                angle=angle, choices=choices, allow_inf=allow_inf)
    if isinstance(default, list):
        default = tuple(default)
    return dataclasses.field(default=default, metadata=meta)


def case_keys(cls: type) -> dict[str, dataclasses.Field]:
    """Map each accepted case-file key of a params dataclass to its field."""
    keys = {}
    for f in dataclasses.fields(cls):
        key = f"{f.name}_deg" if f.metadata.get("angle") else f.name
        keys[key] = f
    return keys


def _unknown_key(key: str, allowed: typing.Iterable[str], where: str) -> CaseError:
    allowed = sorted(allowed)
    close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
    hint = f"; did you mean '{close[0]}'?" if close else f"; allowed keys: {', '.join(allowed)}"
    return CaseError(f"unknown key '{key}' in [{where}]{hint}")


def _coerce(key: str, value: Any, tp: Any) -> Any:
    """Check ``value`` against the annotation ``tp`` (bool, int, float, str, tuples, unions)."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        errors = []
        for arg in typing.get_args(tp):
            if arg is type(None):
                if value is None:
                    return None
                continue
            try:
                return _coerce(key, value, arg)
            except CaseError as exc:
                errors.append(exc)
        raise errors[0] if errors else CaseError(f"{key}: cannot be None")
    if origin in (tuple, list):
        if not isinstance(value, list | tuple):
            raise CaseError(f"{key} must be a list, got {type(value).__name__} {value!r}")
        args = typing.get_args(tp)
        inner = args[0] if args else Any
        return tuple(_coerce(f"{key}[{i}]", v, inner) for i, v in enumerate(value))
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise CaseError(f"{key} must be a number, got {type(value).__name__} {value!r}")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer():
                return int(value)
            raise CaseError(f"{key} must be an integer, got {type(value).__name__} {value!r}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise CaseError(f"{key} must be true or false, got {value!r}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise CaseError(f"{key} must be a string, got {type(value).__name__} {value!r}")
        return value
    return value


def _check_bounds(name: str, value: Any, meta: typing.Mapping[str, Any]) -> None:
    """Every number of ``value`` is finite (or ``inf`` where allowed) and within the field's
    range; a field without ``hi`` gets the default cap (see :func:`param`)."""
    numeric = value if isinstance(value, tuple) else (value,)
    nums = [v for v in numeric if isinstance(v, int | float) and not isinstance(v, bool)]
    if not nums:
        return
    unit = "deg" if meta.get("angle") else meta.get("unit", "")
    if meta.get("allow_inf"):
        nums = [v for v in nums if v != math.inf]
    lo, hi = meta.get("lo"), meta.get("hi")
    hi_open = meta.get("hi_open", False)
    if hi is None or not math.isfinite(hi):  # never let inf or 1e308 through
        hi = DEFAULT_COUNT_LIMIT if all(isinstance(v, int) for v in nums) else DEFAULT_FLOAT_LIMIT
        hi_open = False
    if lo is None:
        lo = -hi
    check_range(name, [float(v) for v in nums], lo, hi, lo_open=meta.get("lo_open", False),
                hi_open=hi_open, unit=unit)


@functools.lru_cache(maxsize=256)
def params_type_hints(cls: type) -> dict[str, Any]:
    """``typing.get_type_hints`` of a Params class (evaluated once per class)."""
    return typing.get_type_hints(cls)


def parse_params(cls: type, mapping: dict[str, Any] | None, where: str = "params") -> Any:
    """Validate a mapping from a case file into an instance of the dataclass ``cls``.

    Unknown keys, wrong types, non-finite and out-of-range values raise
    :class:`CaseError` naming the key.  ``_deg`` keys are converted to radians.
    """
    mapping = dict(mapping or {})
    keys = case_keys(cls)
    hints = params_type_hints(cls)
    kwargs: dict[str, Any] = {}
    for key, value in mapping.items():
        if key not in keys:
            raise _unknown_key(key, keys, where)
        f = keys[key]
        meta = f.metadata
        value = _coerce(f"[{where}] {key}", value, hints[f.name])
        if meta.get("choices") is not None and value not in meta["choices"]:
            raise CaseError(
                f"[{where}] {key} = {value!r} is not one of {', '.join(map(repr, meta['choices']))}"
            )
        _check_bounds(f"[{where}] {key}", value, meta)
        if meta.get("angle"):
            value = (tuple(math.radians(v) for v in value) if isinstance(value, tuple)
                     else math.radians(value))
        kwargs[f.name] = value
    missing = [k for k, f in keys.items()
               if f.name not in kwargs and f.default is dataclasses.MISSING
               and f.default_factory is dataclasses.MISSING]
    if missing:
        raise CaseError(f"[{where}] is missing required key(s): {', '.join(missing)}")
    try:
        return cls(**kwargs)
    except ValueError as exc:  # cross-field checks in __post_init__
        raise CaseError(f"[{where}] {exc}") from exc


@dataclass(frozen=True)
class Case:
    """A loaded case file (parameters still raw: the pipeline's ``Params`` validates them)."""

    name: str
    pipeline: str
    description: str
    params: dict[str, Any]
    sweep: dict[str, Any]
    path: Path | None = None


_CASE_KEYS = {"name", "pipeline", "description"}


def _read_toml(path: Path) -> dict[str, Any]:
    """Parse a case file; any read, decode or parse failure is one line naming the file."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise CaseError(f"case file '{path}' cannot be read: {exc.strerror or exc}") from exc
    if len(raw) > MAX_CASE_BYTES:
        raise CaseError(f"case file '{path}' is {len(raw)} bytes; a case file is at most "
                        f"{MAX_CASE_BYTES} bytes")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise CaseError(f"case file '{path}' is not UTF-8 text (byte {exc.start})") from exc
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{path}: not valid TOML: {str(exc).splitlines()[0]}") from exc
    except RecursionError as exc:
        raise CaseError(f"{path}: not valid TOML: arrays or tables nested too deeply") from exc


def load_case(path: str | Path) -> Case:
    """Read a TOML case file; raises :class:`CaseError` with one line on any problem.

    The run name (``[case] name``, or the file's stem) is checked to be one safe
    path component (:func:`~origami_core.validation.check_run_name`) before
    anything is computed.
    """
    path = Path(path)
    if not path.is_file():
        raise CaseError(f"case file '{path}' does not exist")
    data = _read_toml(path)
    for table in data:
        if table not in {"case", "params", "sweep"}:
            raise _unknown_key(table, ["case", "params", "sweep"], path.name)
    head = data.get("case")
    if not isinstance(head, dict) or "pipeline" not in head:
        raise CaseError(f"{path}: needs a [case] table with a 'pipeline' key")
    for key in head:
        if key not in _CASE_KEYS:
            raise _unknown_key(key, _CASE_KEYS, "case")
    for key in _CASE_KEYS:
        if key in head and not isinstance(head[key], str):
            raise CaseError(f"[case] {key} must be a string, got {head[key]!r}")
    for table in ("params", "sweep"):
        if not isinstance(data.get(table, {}), dict):
            raise CaseError(f"{path}: [{table}] must be a table")
    name = head.get("name", path.stem)
    check_run_name(name, "[case] name" if "name" in head else
                   f"[case] name (from the file name '{path.name}')")
    return Case(
        name=name,
        pipeline=head["pipeline"],
        description=head.get("description", ""),
        params=dict(data.get("params", {})),
        sweep=dict(data.get("sweep", {})),
        path=path,
    )
