"""``spaced-origami reproduce``: run every case, check every registered claim.

Claims come from the entry-point group ``spaced_origami.claims`` (one list per
package, see :mod:`origami_core.claims`); this module only collects them, runs
the cases they name (and every other case in ``cases/``), and writes
``REPORT.md``, ``REPORT.html`` (figures embedded) and ``claims.json``.
"""

from __future__ import annotations

import base64
import html
import json
import logging
import time
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any

from .cases import load_case
from .claims import Claim
from .runner import run_case, write_json

__all__ = ["collect_claims", "reproduce"]

log = logging.getLogger("spaced_origami")


def collect_claims() -> tuple[list[Claim], dict[str, str]]:
    """All registered claims, and the packages whose claims could not be loaded."""
    claims, broken = [], {}
    for ep in entry_points(group="spaced_origami.claims"):
        try:
            claims.extend(ep.load())
        except Exception as exc:  # a broken package is reported, not fatal
            broken[ep.name] = f"{type(exc).__name__}: {exc}"
    return claims, broken


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    return "—" if v is None else str(v)


def reproduce(out: Path = Path("runs/reproduce"), quick: bool = False, progress: bool = True,
              cases_dir: Path = Path("cases")) -> Path:
    """Run the cases, compare each claim, write the report; returns REPORT.md's path."""
    from tqdm import tqdm

    claims, broken = collect_claims()
    case_files = {p.stem: p for p in sorted(Path(cases_dir).glob("*.toml"))}
    runs: dict[str, dict[str, Any]] = {}
    for stem, path in tqdm(case_files.items(), desc="cases", disable=not progress):
        t0 = time.perf_counter()
        try:
            case = load_case(path)
            if case.sweep:
                from .sweeps import run_sweep

                run_dir = run_sweep(case, out=out / "cases", force=True, quick=quick,
                                    progress=False, workers=1)
            else:
                run_dir = run_case(case, out=out / "cases", force=True, quick=quick,
                                   progress=False)
            runs[stem] = {"summary": json.loads((run_dir / "summary.json").read_text()),
                          "dir": run_dir, "wall": time.perf_counter() - t0}
        except Exception as exc:  # one failing case must not hide the others
            log.warning("case %s failed: %s", stem, exc)
            runs[stem] = {"error": f"{type(exc).__name__}: {exc}",
                          "wall": time.perf_counter() - t0}

    rows = []
    for c in claims:
        run = runs.get(c.case)
        value = None
        status = "missing case"
        if run and "summary" in run:
            value = run["summary"].get(c.key)
            ok = c.check(value)
            status = "pass" if ok else ("not reproduced" if not c.reproducible else "FAIL")
        elif run:
            status = f"case error: {run['error']}"
        rows.append({"id": c.id, "text": c.text, "where": c.where, "case": c.case,
                     "paper": c.paper_value, "expected": c.reference(), "value": value,
                     "tolerance": _tol(c), "status": status, "reproducible": c.reproducible,
                     "reason": c.reason, "beyond_paper": c.beyond_paper,
                     "wall_s": run.get("wall") if run else None,
                     "figure": str(Path(run["dir"]) / "figures" / c.figure)
                     if run and "dir" in run and c.figure else "",
                     "paper_figure": c.paper_figure})
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "claims.json", {"quick": quick, "claims": rows, "broken": broken,
                                     "cases": {k: {kk: vv for kk, vv in v.items()
                                                   if kk != "dir"} for k, v in runs.items()}})
    md = _markdown(rows, runs, broken, quick)
    (out / "REPORT.md").write_text(md)
    (out / "REPORT.html").write_text(_html(rows, md))
    return out / "REPORT.md"


def _tol(c: Claim) -> str:
    parts = []
    if c.rel_tol:
        parts.append(f"±{100 * c.rel_tol:g} %")
    if c.abs_tol:
        parts.append(f"±{c.abs_tol:g} {c.unit}".strip())
    return " or ".join(parts) if parts else "exact"


def _markdown(rows, runs, broken, quick) -> str:
    lines = ["# Reproduction report", "",
             f"Settings: {'quick' if quick else 'full'}. Cases run: {len(runs)}.", ""]
    for title, sel in (("Claims of the paper", lambda r: not r["beyond_paper"]),
                       ("Beyond the paper", lambda r: r["beyond_paper"])):
        lines += [f"## {title}", "",
                  "| id | claim | where | paper | ours | tolerance | status | case time | "
                  "figure |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for r in filter(sel, rows):
            fig = f"{Path(r['figure']).name} ({r['paper_figure']})" if r["figure"] else ""
            wall = f"{r['wall_s']:.1f} s" if r["wall_s"] is not None else ""
            lines.append(f"| {r['id']} | {r['text']} | {r['where']} | {_fmt(r['expected'])} | "
                         f"{_fmt(r['value'])} | {r['tolerance']} | {r['status']} | {wall} | "
                         f"{fig} |")
        lines.append("")
    unrepro = [r for r in rows if not r["reproducible"]]
    if unrepro:
        lines += ["## Not reproduced, and why", ""]
        lines += [f"- **{r['id']}**: {r['reason']}" for r in unrepro]
        lines.append("")
    errors = {k: v["error"] for k, v in runs.items() if "error" in v}
    if errors or broken:
        lines += ["## Problems", ""]
        lines += [f"- case `{k}`: {v}" for k, v in errors.items()]
        lines += [f"- claims of `{k}` could not be loaded: {v}" for k, v in broken.items()]
    return "\n".join(lines) + "\n"


def _html(rows, md: str) -> str:
    body = [f"<pre>{html.escape(md)}</pre>", "<h2>Figures</h2>"]
    seen = set()
    for r in rows:
        f = r["figure"]
        if f and f not in seen and Path(f).is_file():
            seen.add(f)
            data = base64.b64encode(Path(f).read_bytes()).decode()
            body.append(f"<figure><img src='data:image/png;base64,{data}' width='480'>"
                        f"<figcaption>{html.escape(Path(f).name)} — paper "
                        f"{html.escape(r['paper_figure'])}</figcaption></figure>")
    return ("<!doctype html><html><head><meta charset='utf-8'><title>spaced-origami "
            "reproduction</title></head><body>" + "\n".join(body) + "</body></html>\n")
