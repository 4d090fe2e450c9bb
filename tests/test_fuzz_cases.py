"""Fuzz every case file (issue 10): hostile values are rejected in one line, never crash.

Seeded and deterministic (no deadlines: the same checks on a loaded machine).  Every
mutant of every case file is validated the way ``spaced-origami run`` does before
computing (load_case, parse_params, sweep_grid); one rejected mutant of every (case,
mutation kind) also goes through the CLI (exit 2, one line, no traceback); one accepted
mutant of each cheap pipeline, from the edgiest value kind it accepts (0, a short list,
2, 0.5, ...), runs with ``--quick`` through the CLI, and every float of its summary and
result.nc must be finite.  Run with ``pytest -s`` for the counts.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import random
import time
import tomllib
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from origami_core import runner
from origami_core.cases import ParameterError, case_keys, load_case, parse_params
from origami_core.cli import main
from origami_core.sweeps import sweep_grid

ROOT = Path(__file__).resolve().parents[1]
CASES = sorted((ROOT / "cases").glob("*.toml"))
SEED = 20261217
VALUES: list[Any] = [0, -1, -1e9, 1e308, math.nan, math.inf, -math.inf, "abc", [1, 2], True,
                     0.5, 2]
HOSTILE = ("=nan", "=inf", "=-inf", "=1e+308")  # labels of values no parameter may accept
CHEAP = ("kinematics", "heat_shield", "heat_shield_trade")
# value kinds of the accepted mutants, edgiest first: one run per cheap pipeline from the
# first kind it accepts (a singular zero, a list of another length, a small count, ...)
RUN_PREFERENCE = ("0", "[1, 2]", "2", "0.5", "inf", "-1", "True")


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(v)


def _toml(doc: dict[str, dict[str, Any]]) -> str:
    out = []
    for table, body in doc.items():
        out.append(f"[{table}]")
        out += [f"{k} = {_toml_value(v)}" for k, v in body.items()]
    return "\n".join(out) + "\n"


def _leaves(doc: dict) -> list[tuple[str, tuple]]:
    """Paths to every numeric leaf of [params] and [sweep] (list items, inline tables)."""
    found = []
    for table in ("params", "sweep"):
        for key, v in doc.get(table, {}).items():
            if isinstance(v, bool):
                continue
            if isinstance(v, int | float):
                found.append((table, (key,)))
            elif isinstance(v, list):
                found += [(table, (key, i)) for i, x in enumerate(v)
                          if isinstance(x, int | float) and not isinstance(x, bool)]
            elif isinstance(v, dict):
                found += [(table, (key, k)) for k, x in v.items()
                          if isinstance(x, int | float) and not isinstance(x, bool)]
    return found


def _set(doc: dict, table: str, path: tuple, value: Any) -> dict:
    new = json.loads(json.dumps(doc))  # deep copy (nan/inf survive json round trips)
    target = new[table]
    for p in path[:-1]:
        target = target[p]
    target[path[-1]] = value
    return new


def mutants(case_path: Path) -> list[tuple[str, dict]]:
    """Every mutant of one case file: (label, TOML document)."""
    doc = tomllib.loads(case_path.read_text())
    doc.setdefault("params", {})
    name = doc["case"].get("pipeline")
    pipe = runner.pipelines()[name]
    out = []
    for table, path in _leaves(doc):
        for v in VALUES:
            out.append((f"{table}.{'.'.join(map(str, path))}={v!r}", _set(doc, table, path, v)))
    listed = set(doc["params"])
    for key in case_keys(pipe.Params):  # the keys the case leaves at their defaults too
        if key not in listed:
            for v in VALUES:
                out.append((f"params.{key}={v!r}", _set(doc, "params", (key,), v)))
    for table in ("case", "params", "sweep"):
        for key in doc.get(table, {}):
            new = json.loads(json.dumps(doc))
            del new[table][key]
            out.append((f"del {table}.{key}", new))
        new = json.loads(json.dumps(doc))
        new.setdefault(table, {})["zz_unknown"] = 1.0
        out.append((f"add {table}.zz_unknown", new))
    for v in ("..", ".", "", "x/../../victim", "a/b", 3):
        out.append((f"case.name={v!r}", _set(doc, "case", ("name",), v)))
    for v in ("os:abort", "this:x", 7):
        out.append((f"case.pipeline={v!r}", _set(doc, "case", ("pipeline",), v)))
    if not doc.get("sweep"):
        for key, spec in (("a", {"start": "abc", "stop": 1.0, "num": 3}),
                          ("a", {"start": 0.01, "stop": 0.05, "num": 1_000_000_000}),
                          ("T_hot", [300.0, math.nan])):
            if key in case_keys(pipe.Params):
                out.append((f"sweep.{key}={spec!r}", {**doc, "sweep": {key: spec}}))
    return out


def _kind(label: str) -> str:
    """The mutation kind of a label: the value written (``0``, ``nan``, ``'abc'``...),
    ``del``, ``add``, the [case] field changed (``case.name``) or a bad sweep spec."""
    if label.startswith(("del ", "add ")):
        return label[:3]
    head, value = label.split("=", 1)
    if head.startswith("case."):
        return head
    return "sweep spec" if value.startswith("{") else value


def _validate(path: Path) -> tuple[str, str]:
    """('accepted' | 'rejected' | 'traceback', detail) as `run` decides before computing."""
    try:
        case = load_case(path)
        pipe = runner.get_pipeline(case.pipeline)
        parse_params(pipe.Params, case.params)
        if case.sweep:
            sweep_grid(case, pipe)
    except ParameterError as exc:
        return "rejected", str(exc)
    except Exception as exc:  # noqa: BLE001 - this is what the test counts
        return "traceback", f"{type(exc).__name__}: {exc}"
    return "accepted", case.pipeline


def _cli(args: list[str]) -> tuple[int | None, str]:
    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            code = main(args)
    except BaseException as exc:  # noqa: BLE001 - an escaped exception is a traceback
        return None, f"{type(exc).__name__}: {exc}"
    return code, err.getvalue()


def _non_finite(value: Any) -> list[str]:
    if isinstance(value, dict):
        return [f"{k}: {b}" for k, v in value.items() for b in _non_finite(v)]
    if isinstance(value, list | tuple):
        return [b for v in value for b in _non_finite(v)]
    if isinstance(value, float | np.floating) and not math.isfinite(value):
        return [repr(value)]
    return []


def test_fuzz_every_case_file(tmp_path, monkeypatch):
    rng = random.Random(SEED)
    summaries: list[dict] = []
    real_write_json = runner.write_json

    def spy(path, data):
        if Path(path).name == "summary.json":
            summaries.append(data)
        return real_write_json(path, data)

    monkeypatch.setattr(runner, "write_json", spy)
    counts = dict(inputs=0, accepted=0, rejected=0, tracebacks=0, cli_checked=0,
                  cli_not_exit_2=0, runs=0, run_rejected=0, nan_inf_escapes=0,
                  hostile_accepted=0)
    problems: list[str] = []
    accepted: dict[tuple[str, str], list[tuple[str, Path]]] = defaultdict(list)  # (pipe, kind)
    rejected: dict[tuple[str, str], list[tuple[str, Path]]] = defaultdict(list)  # (case, kind)
    phase_s = {"validate": -time.perf_counter()}
    for case_path in CASES:
        for k, (label, doc) in enumerate(mutants(case_path)):
            path = tmp_path / "m" / case_path.stem / f"{k}.toml"
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(_toml(doc))
            counts["inputs"] += 1
            verdict, detail = _validate(path)
            counts[{"traceback": "tracebacks"}.get(verdict, verdict)] += 1
            tag = f"{case_path.stem}: {label}"
            if verdict == "traceback":
                problems.append(f"traceback {tag}: {detail}")
            elif verdict == "accepted":
                accepted[(detail, _kind(label))].append((tag, path))
                if label.endswith(HOSTILE) and not label.endswith("h_contact=inf"):
                    counts["hostile_accepted"] += 1  # h_contact = inf means "merge"
                    problems.append(f"accepted hostile value {tag}")
            else:
                rejected[(case_path.stem, _kind(label))].append((tag, path))

    phase_s["cli"] = -time.perf_counter()
    phase_s["validate"] -= phase_s["cli"]
    # one rejected mutant of every (case, kind) through the CLI: exit 2, one line
    for key in sorted(rejected):
        tag, path = rng.choice(rejected[key])
        code, err = _cli(["run", str(path), "--out", str(tmp_path / "rej"), "--quiet"])
        counts["cli_checked"] += 1
        if code is None or "Traceback" in err:
            counts["tracebacks"] += 1
            problems.append(f"CLI traceback {tag}: {err}")
        elif code != 2 or err.count("\n") != 1:
            counts["cli_not_exit_2"] += 1
            problems.append(f"CLI exit {code} {tag}: {err!r}")
    assert not (tmp_path / "rej").exists() or not any((tmp_path / "rej").iterdir())

    phase_s["runs"] = -time.perf_counter()
    phase_s["cli"] -= phase_s["runs"]
    # one accepted mutant per cheap pipeline, of the edgiest kind it accepts, --quick
    cheap = [rng.choice(accepted[(pipe, kind)]) for pipe in CHEAP
             for kind in [next((k for k in RUN_PREFERENCE if (pipe, k) in accepted), None)]
             if kind is not None]
    for i, (_, path) in enumerate(cheap):
        out = tmp_path / "acc" / str(i)
        summaries.clear()
        code, err = _cli(["run", str(path), "--out", str(out), "--quick", "--quiet",
                          "--workers", "1"])
        counts["runs"] += 1
        if code is None or "Traceback" in err:
            counts["tracebacks"] += 1
            problems.append(f"run traceback {path}: {err}")
            continue
        if code != 0:  # a run-time rejection must still be one line
            counts["run_rejected"] += 1
            if code not in (2, 3) or err.strip().count("\n"):
                problems.append(f"run exit {code} {path}: {err!r}")
            continue
        bad = [b for s in summaries for b in _non_finite(s)]
        import xarray as xr

        for nc in out.glob("*/result.nc"):
            with xr.open_dataset(nc) as ds:
                bad += [v for v in ds.data_vars if ds[v].dtype.kind in "fc"
                        and not np.isfinite(ds[v].values).all()]
        if bad:
            counts["nan_inf_escapes"] += 1
            problems.append(f"non-finite output of {path.read_text()!r}: {bad[:5]}")

    phase_s["runs"] += time.perf_counter()
    print("\nfuzz counts:", json.dumps(counts), "phases [s]:",
          json.dumps({k: round(v, 1) for k, v in phase_s.items()}))
    print("runs:", "; ".join(tag for tag, _ in cheap))
    for p in problems[:20]:
        print("  ", p)
    assert counts["inputs"] > 1000 and counts["runs"] >= 3 and counts["cli_checked"] > 100
    assert not problems, problems[:10]


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf, 1e308])
def test_every_numeric_parameter_rejects_non_finite_and_huge(value):
    """The bound layer itself: no numeric parameter of any pipeline accepts these."""
    import typing

    accepted = []
    for name, cls in runner.pipelines().items():
        hints = typing.get_type_hints(cls.Params)
        for key, f in case_keys(cls.Params).items():
            text = str(hints[f.name])
            if not ("float" in text or "int" in text):
                continue
            v = [value] if "tuple" in text else value
            if f.metadata.get("allow_inf") and value == math.inf:
                continue
            try:
                parse_params(cls.Params, {key: v})
            except ParameterError:
                continue
            accepted.append(f"{name}.{key}")
    assert not accepted
