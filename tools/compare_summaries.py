"""Compare case summaries with a baseline: the largest relative difference per key.

    python tools/compare_summaries.py BASELINE_CLAIMS_JSON RUN_DIR_OR_SUMMARY_JSON ...

``BASELINE_CLAIMS_JSON``: a claims.json with ``{"cases": {stem: {"summary": {...}}}}`` (as
written by the reproduction report) or a single summary.json.  The others: run folders
(every ``summary.json`` below them is read) or summary.json files; a summary belongs to the
baseline case named by its ``"case"`` key, else by its folder's name.

Nested dicts and lists are flattened to keys such as ``sensitivity.locks=all.K_star_N_per_m``
or ``eta_crossings_deg[1]``.  Numbers are compared by ``|a - b| / max(|a|, |b|)`` (0 where
both are 0; NaN equals NaN); strings, booleans and None must be equal.  Timings are left
out: ``wall_time_s``, keys containing ``wall`` and keys ending in ``_s``.  Prints, per case,
the largest relative difference of each key (``--all``) or only of the keys that differ,
the keys the new summary adds (listed, not compared), then one line per case; exit status 1
when any difference exceeds ``--tol`` (1e-9) or a baseline key is missing.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

__all__ = ["flatten", "compare", "main"]


def _is_timing(key: str) -> bool:
    leaf = key.rsplit(".", 1)[-1].split("[", 1)[0]
    return leaf == "wall_time_s" or "wall" in leaf or leaf.endswith("_s")


def flatten(obj: Any, prefix: str = "") -> dict[str, Any]:
    """``{dotted.key[i]: leaf}`` of nested dicts and lists (timing keys dropped)."""
    out: dict[str, Any] = {}
    if isinstance(obj, dict):
        for k, v in obj.items():
            key = f"{prefix}.{k}" if prefix else str(k)
            if not _is_timing(key):
                out.update(flatten(v, key))
    elif isinstance(obj, list | tuple):
        for i, v in enumerate(obj):
            out.update(flatten(v, f"{prefix}[{i}]"))
    else:
        out[prefix] = obj
    return out


def _rel(a: Any, b: Any) -> float:
    """Relative difference of two leaves (inf where they cannot be compared or differ)."""
    num = (int, float)
    if isinstance(a, bool) or isinstance(b, bool) or not (isinstance(a, num)
                                                          and isinstance(b, num)):
        return 0.0 if a == b else math.inf
    a, b = float(a), float(b)
    if math.isnan(a) or math.isnan(b):
        return 0.0 if math.isnan(a) and math.isnan(b) else math.inf
    if a == b:
        return 0.0
    if math.isinf(a) or math.isinf(b):
        return math.inf
    return abs(a - b) / max(abs(a), abs(b))


def compare(base: dict, new: dict) -> tuple[dict[str, float], list[str]]:
    """Relative difference per flattened baseline key (inf where the new summary lacks
    it) and the keys only the new summary has."""
    fb, fn = flatten(base), flatten(new)
    diffs = {k: (_rel(fb[k], fn[k]) if k in fn else math.inf) for k in sorted(fb)}
    return diffs, sorted(set(fn) - set(fb))


def _baseline(path: Path) -> dict[str, dict]:
    data = json.loads(path.read_text())
    if "cases" in data:
        return {stem: c["summary"] for stem, c in data["cases"].items() if "summary" in c}
    return {data.get("case", path.parent.name): data}


def _summaries(paths: list[str]) -> list[Path]:
    out: list[Path] = []
    for p in map(Path, paths):
        out.extend(sorted(p.rglob("summary.json")) if p.is_dir() else [p])
    # a sweep's points/ folders hold per-point summaries: only the top-level ones count
    return [s for s in out if "points" not in s.parts]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("baseline", help="claims.json (cases -> stem -> summary) or summary.json")
    ap.add_argument("runs", nargs="+", help="run folders or summary.json files")
    ap.add_argument("--tol", type=float, default=1e-9, help="largest relative difference")
    ap.add_argument("--all", action="store_true", help="print every key, not only differences")
    args = ap.parse_args(argv)
    base = _baseline(Path(args.baseline))
    files = _summaries(args.runs)
    if not files:
        print("no summary.json found", file=sys.stderr)
        return 1
    failed = False
    for f in files:
        new = json.loads(f.read_text())
        case = new.get("case", f.parent.name)
        if case not in base:
            print(f"{case}: not in the baseline ({f})")
            failed = True
            continue
        diffs, added = compare(base[case], new)
        worst = max(diffs.values(), default=0.0)
        for k, d in diffs.items():
            if args.all or d > 0.0:
                flag = "  FAIL" if d > args.tol else ""
                print(f"{case}: {k}: max rel diff {d:.3e}{flag}")
        bad = [k for k, d in diffs.items() if d > args.tol]
        if added:
            print(f"{case}: {len(added)} keys not in the baseline (not compared): "
                  + ", ".join(added[:10]) + (" ..." if len(added) > 10 else ""))
        print(f"{case}: {len(diffs)} keys, max rel diff {worst:.3e}, "
              f"{len(bad)} above {args.tol:g}" + (f" ({', '.join(bad[:5])})" if bad else ""))
        failed |= bool(bad)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
