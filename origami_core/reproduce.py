"""``spaced-origami reproduce``: run every case, check every registered claim.

Claims come from the entry-point group ``spaced_origami.claims`` (one list per
package, see :mod:`origami_core.claims`); this module only collects them, runs
the cases they name (and every other case in ``cases/``), and writes
``REPORT.md``, ``REPORT.html`` (HTML tables, figures embedded) and
``claims.json``.  The headline counts the paper's numbers only (kinds "paper",
"derived", "reading"); checks, results beyond the paper and reported (never
claimed) values follow in their own sections.  Every ``{key}`` of a claim's
reason is filled from the summary of the run it describes.
"""

from __future__ import annotations

import base64
import html
import json
import logging
import re
import time
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any

from .cases import load_case
from .claims import PAPER_KINDS, Claim, Reported
from .runner import run_case, write_json

__all__ = ["collect_claims", "collect_reported", "headline", "headline_text", "render_reason",
           "reproduce"]

log = logging.getLogger("spaced_origami")

_PLACEHOLDER = re.compile(r"\{([^{}:]+)(?::([^{}]*))?\}")
MISSING = "{?"  # prefix of a placeholder the summary cannot fill (a test looks for it)


def _entries() -> tuple[list[Claim | Reported], dict[str, str]]:
    items, broken = [], {}
    for ep in entry_points(group="spaced_origami.claims"):
        try:
            items.extend(ep.load())
        except Exception as exc:  # a broken package is reported, not fatal
            broken[ep.name] = f"{type(exc).__name__}: {exc}"
    return items, broken


def collect_claims() -> tuple[list[Claim], dict[str, str]]:
    """All registered claims, and the packages whose claims could not be loaded."""
    items, broken = _entries()
    return [c for c in items if isinstance(c, Claim)], broken


def collect_reported() -> list[Reported]:
    """All registered values that the report shows and never claims."""
    return [c for c in _entries()[0] if isinstance(c, Reported)]


def lookup(path: str, summary: dict[str, Any], summaries: dict[str, dict[str, Any]]) -> Any:
    """The value at ``path`` ("key", "key/sub/0", or "case/key/...") of a summary.

    Raises KeyError (or IndexError) where the path does not exist.
    """
    parts = path.split("/")
    obj: Any = summary
    if parts[0] not in summary and parts[0] in summaries and len(parts) > 1:
        obj, parts = summaries[parts[0]], parts[1:]
    for part in parts:
        if obj is None:  # a value the run did not compute (e.g. full runs only)
            return None
        obj = obj[int(part)] if isinstance(obj, list) else obj[part]
    return obj


def _fmt(v: Any, spec: str = "") -> str:
    if v is None:
        return "n/a"
    if isinstance(v, list):
        return ", ".join(_fmt(x, spec) for x in v)
    if isinstance(v, dict):
        return "; ".join(f"{k}: {_fmt(x, spec)}" for k, x in v.items())
    if spec and isinstance(v, int | float) and not isinstance(v, bool):
        return format(v, spec)
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def render_reason(template: str, summary: dict[str, Any],
                  summaries: dict[str, dict[str, Any]] | None = None) -> str:
    """``template`` with each ``{path}`` / ``{path:fmt}`` filled from ``summary``.

    A path the summary lacks is left as ``{?path}`` (visible, and caught by the tests).
    """
    def fill(m: re.Match) -> str:
        try:
            return _fmt(lookup(m.group(1), summary, summaries or {}), m.group(2) or "")
        except (KeyError, IndexError, TypeError, ValueError):
            return MISSING + m.group(0)[1:]
    return _PLACEHOLDER.sub(fill, template)


def reproduce(out: Path = Path("runs/reproduce"), quick: bool = False, progress: bool = True,
              cases_dir: Path = Path("cases")) -> Path:
    """Run the cases, compare each claim, write the report; returns REPORT.md's path."""
    from tqdm import tqdm

    claims, broken = collect_claims()
    reported = collect_reported()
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
    summaries = {k: v["summary"] for k, v in runs.items() if "summary" in v}
    rows = [_claim_row(c, runs, summaries) for c in claims]
    rep_rows = [_reported_row(r, runs) for r in reported]
    out.mkdir(parents=True, exist_ok=True)
    head = headline(rows)
    write_json(out / "claims.json", {"quick": quick, "headline": head, "claims": rows,
                                     "reported": rep_rows, "broken": broken,
                                     "cases": {k: {kk: vv for kk, vv in v.items()
                                                   if kk != "dir"} for k, v in runs.items()}})
    (out / "REPORT.md").write_text(_markdown(rows, rep_rows, runs, broken, quick, head))
    (out / "REPORT.html").write_text(_html(rows, rep_rows, runs, broken, quick, head))
    return out / "REPORT.md"


def _figure(run: dict | None, name: str) -> str:
    if not (run and "dir" in run and name):
        return ""
    return str(Path(run["dir"]) / "figures" / name)


def _claim_row(c: Claim, runs: dict, summaries: dict) -> dict[str, Any]:
    run = runs.get(c.case)
    value, status, reason, others = None, "missing case", c.reason, []
    if run and "summary" in run:
        s = run["summary"]
        try:
            value = lookup(c.key, s, summaries)
        except (KeyError, IndexError, TypeError):
            value = None
        status = "pass" if c.check(value) else "fail"
        reason = render_reason(c.reason, s, summaries)
        for label, key in c.others:
            try:
                others.append({"label": label, "key": key, "value": lookup(key, s, summaries)})
            except (KeyError, IndexError, TypeError):
                others.append({"label": label, "key": key, "value": None})
    elif run:
        status = f"case error: {run['error']}"
    return {"id": c.id, "kind": c.kind, "text": c.text, "where": c.where, "case": c.case,
            "key": c.key, "paper": c.paper_value, "printed": c.printed, "quote": c.quote,
            "expected": c.reference(), "value": value, "unit": c.unit, "tolerance": _tol(c),
            "tol_basis": c.tol_basis, "status": status, "reading": c.reading,
            "others": others, "reason": reason, "wall_s": run.get("wall") if run else None,
            "figure": _figure(run, c.figure), "paper_figure": c.paper_figure}


def _reported_row(r: Reported, runs: dict) -> dict[str, Any]:
    run = runs.get(r.case)
    value = run["summary"].get(r.key) if run and "summary" in run else None
    return {"id": r.id, "text": r.text, "case": r.case, "key": r.key, "value": value,
            "unit": r.unit, "figure": _figure(run, r.figure)}


def headline(rows: list[dict]) -> dict[str, int]:
    """Counts of the paper's numbers (paper, derived, reading), then checks and beyond."""
    paper = [r for r in rows if r["kind"] in PAPER_KINDS]
    ok = [r for r in paper if r["status"] == "pass"]
    return {"paper_numbers": len(paper),
            "reproduced_as_printed": sum(r["kind"] != "reading" for r in ok),
            "reproduced_as_printed_derived": sum(r["kind"] == "derived" for r in ok),
            "reproduced_under_reading": sum(r["kind"] == "reading" for r in ok),
            "not_reproduced": len(paper) - len(ok),
            "checks": sum(r["kind"] == "check" for r in rows),
            "checks_pass": sum(r["kind"] == "check" and r["status"] == "pass" for r in rows),
            "beyond": sum(r["kind"] == "beyond" for r in rows),
            "beyond_pass": sum(r["kind"] == "beyond" and r["status"] == "pass" for r in rows)}


def headline_text(report: Path) -> str:
    """The headline of a written report (from the claims.json beside ``report``), plain."""
    h = json.loads((Path(report).parent / "claims.json").read_text())["headline"]
    return "\n".join(x.replace("**", "") for x in _headline_lines(h))


def _headline_lines(h: dict[str, int]) -> list[str]:
    return [f"Of {h['paper_numbers']} numbers and statements of the paper: "
            f"**{h['reproduced_as_printed']} reproduced as printed** (of them "
            f"{h['reproduced_as_printed_derived']} derived from printed numbers), "
            f"**{h['reproduced_under_reading']} reproduced under a stated reading**, "
            f"**{h['not_reproduced']} not reproduced** (each with its cause below).",
            f"Checks: {h['checks_pass']} of {h['checks']} pass. Beyond the paper: "
            f"{h['beyond_pass']} of {h['beyond']} pass."]


def _tol(c: Claim) -> str:
    parts = []
    if c.rel_tol:
        parts.append(f"±{100 * c.rel_tol:g} %")
    if c.abs_tol:
        parts.append(f"±{c.abs_tol:.3g} {c.unit}".strip())
    return " or ".join(parts) if parts else "exact"


_SECTIONS = (("Paper numbers", lambda r: r["kind"] in PAPER_KINDS),
             ("Checks (solver and consistency)", lambda r: r["kind"] == "check"),
             ("Beyond the paper", lambda r: r["kind"] == "beyond"))


def _paper_cell(r: dict) -> str:
    if r["kind"] in ("paper", "reading") and r["printed"]:
        ref = "" if r["expected"] == r["paper"] else f" (read as {_fmt(r['expected'])})"
        return f"{r['printed']}{ref}"
    return _fmt(r["expected"])


def _ours(r: dict) -> str:
    v = _fmt(r["value"])
    return f"{v} {r['unit']}" if r.get("unit") and r["value"] is not None else v


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _markdown(rows, rep_rows, runs, broken, quick, head) -> str:
    lines = ["# Reproduction report", "",
             f"Settings: {'quick' if quick else 'full'} (every number below, reasons "
             f"included, comes from these runs). Cases run: {len(runs)}.", "",
             *_headline_lines(head), ""]
    for title, sel in _SECTIONS:
        lines += [f"## {title}", "",
                  "| id | kind | claim | where | paper | ours | tolerance | status | figure |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for r in filter(sel, rows):
            fig = Path(r["figure"]).name if r["figure"] else ""
            if r["paper_figure"]:
                fig = f"{fig} (paper {r['paper_figure']})" if fig else f"paper {r['paper_figure']}"
            text = r["text"] + (f"; reading: {r['reading']}" if r["reading"] else "")
            tol = r["tolerance"] + (f" ({r['tol_basis']})" if r["tol_basis"] else "")
            lines.append("| " + " | ".join(_md_cell(x) for x in (
                r["id"], r["kind"], text, r["where"], _paper_cell(r), _ours(r), tol,
                r["status"], fig)) + " |")
            for o in r["others"]:
                lines.append(f"|  | other reading | {_md_cell(o['label'])} |  |  | "
                             f"{_fmt(o['value'])} |  |  |  |")
        lines.append("")
        quoted = [r for r in filter(sel, rows) if r["quote"]]
        if quoted:
            lines += ["Quoted sentences of the paper:", ""]
            lines += [f"- **{r['id']}**: {r['quote']}" for r in quoted]
            lines.append("")
        notes = [r for r in filter(sel, rows) if r["reason"]]
        if notes:
            lines += ["Causes and notes (from these runs):", ""]
            lines += [f"- **{r['id']}** ({r['status']}): {r['reason']}" for r in notes]
            lines.append("")
    if rep_rows:
        lines += ["## Reported, not claimed", "",
                  "Optimiser outputs at the point they were optimised for, and similar values: "
                  "shown for completeness, never counted as reproduced.", "",
                  "| id | what | case | value |", "|---|---|---|---|"]
        lines += [f"| {r['id']} | {_md_cell(r['text'])} | {r['case']} | "
                  f"{_fmt(r['value'])} {r['unit']} |" for r in rep_rows]
        lines.append("")
    lines += ["## Cases", "", "| case | time | status |", "|---|---|---|"]
    lines += [f"| {k} | {v['wall']:.1f} s | {v.get('error', 'ok')} |" for k, v in runs.items()]
    lines.append("")
    if broken:
        lines += ["## Problems", ""]
        lines += [f"- claims of `{k}` could not be loaded: {v}" for k, v in broken.items()]
    return "\n".join(lines) + "\n"


_CSS = """
body{font-family:system-ui,sans-serif;margin:1.5em;max-width:1240px;color:#222}
table{border-collapse:collapse;width:100%;margin-bottom:1.5em;table-layout:fixed}
th,td{border:1px solid #ccc;padding:4px 6px;vertical-align:top;font-size:13px;
overflow-wrap:anywhere}
th{background:#f0f0f0;text-align:left}
.pass{background:#d6f5d6;color:#145214;font-weight:bold}
.fail{background:#fadbd8;color:#7b1d14;font-weight:bold}
.other{color:#555;font-size:12px}
blockquote{margin:4px 0;padding-left:6px;border-left:3px solid #bbb;color:#444;
font-style:italic;font-size:12px}
.note{font-size:12px;color:#333;margin-top:4px}
figure{margin:0}figcaption{font-size:11px;color:#444}
img{max-width:100%;height:auto}
"""


def _img(path: str) -> str:
    p = Path(path)
    if not (path and p.is_file()):
        return ""
    data = base64.b64encode(p.read_bytes()).decode()
    return f"<img src='data:image/png;base64,{data}' alt='{html.escape(p.name)}'>"


def _html_figure(r: dict) -> str:
    e = html.escape
    img = _img(r["figure"])
    cap = []
    if r["figure"]:
        cap.append(f"ours: {e(Path(r['figure']).name)}")
    if r.get("paper_figure"):
        cap.append(f"paper: {e(r['paper_figure'])}")
    if not img and not cap:
        return "—"
    return f"<figure>{img}<figcaption>{' · '.join(cap)}</figcaption></figure>"


def _status_class(status: str) -> str:
    return "pass" if status == "pass" else "fail"


_GREEK = {"eta": "η", "gamma": "γ", "theta": "θ", "beta": "β", "alpha": "α",
          "lambda": "λ", "pi": "π", "rho": "ρ", "kappa": "κ", "sigma": "σ", "epsilon": "ε",
          "in": "∈", "approx": "≈", "leq": "≤", "geq": "≥"}


def tex_html(text: str) -> str:
    """A paper sentence's LaTeX as readable, escaped HTML: the few constructs the quotes
    use (degrees, x 10^n, fractions, super/subscripts, Greek letters, figure references).

    >>> tex_html(r"$\\eta=56^{\\circ}$ and $6.9\\times10^4$ N/m, $w^{\\frac{4}{3}}$")
    'η=56° and 6.9×10<sup>4</sup> N/m, w<sup>4/3</sup>'
    """
    t = html.escape(text)
    t = re.sub(r"(?:Figs?\.)?~?\\ref\{fig:([^{}]*)\}", r"Fig. \1", t)
    t = re.sub(r"\\frac\{([^{}]*)\}\{([^{}]*)\}", r"\1/\2", t)
    t = re.sub(r"\^\{?\\circ\}?", "°", t)
    t = re.sub(r"\\times\s*", "×", t)
    t = re.sub(r"\^\{([^{}]*)\}", r"<sup>\1</sup>", t)
    t = re.sub(r"\^(-?\w|\*)", r"<sup>\1</sup>", t)
    t = re.sub(r"_\{([^{}]*)\}", r"<sub>\1</sub>", t)
    t = re.sub(r"_(\w)", r"<sub>\1</sub>", t)
    t = re.sub(r"\\(?:textit|emph)\{([^{}]*)\}", r"<i>\1</i>", t)
    t = re.sub(r"\\([a-zA-Z]+)\s?", lambda m: _GREEK.get(m.group(1), m.group(1)), t)
    return t.replace("$", "").replace("~", " ").replace("--", "–")


def _html(rows, rep_rows, runs, broken, quick, head) -> str:
    e = html.escape
    md = re.compile(r"\*\*(.+?)\*\*")
    body = ["<h1>Reproduction report</h1>",
            f"<p>Settings: {'quick' if quick else 'full'} (every number below, reasons "
            f"included, comes from these runs). Cases run: {len(runs)}.</p>"]
    body += ["<p>" + md.sub(r"<b>\1</b>", e(x)) + "</p>" for x in _headline_lines(head)]
    cols = ("<colgroup><col style='width:12%'><col style='width:34%'><col style='width:9%'>"
            "<col style='width:8%'><col style='width:7%'><col style='width:9%'>"
            "<col style='width:5%'><col style='width:16%'></colgroup>")
    for title, sel in _SECTIONS:
        sec = list(filter(sel, rows))
        if not sec:
            continue
        body += [f"<h2>{e(title)}</h2>", "<table>", cols,
                 "<tr><th>id / kind</th><th>claim, the paper's sentence, cause</th>"
                 "<th>where</th><th>paper</th><th>ours</th><th>tolerance</th><th>status</th>"
                 "<th>figure</th></tr>"]
        for r in sec:
            claim = [e(r["text"])]
            if r["quote"]:
                claim.append(f"<blockquote>{tex_html(r['quote'])}</blockquote>")
            if r["reading"]:
                claim.append(f"<div class='note'><b>reading:</b> {e(r['reading'])}</div>")
            for o in r["others"]:
                claim.append(f"<div class='other'>other reading — {e(o['label'])}: "
                             f"{e(_fmt(o['value']))}</div>")
            if r["reason"]:
                claim.append(f"<div class='note'><b>{'note' if r['status'] == 'pass' else 'cause'}"
                             f":</b> {e(r['reason'])}</div>")
            tol = e(r["tolerance"]) + (f"<div class='other'>{e(r['tol_basis'])}</div>"
                                       if r["tol_basis"] else "")
            body.append(
                f"<tr><td><b>{e(r['id'])}</b><br>{e(r['kind'])}</td><td>{''.join(claim)}</td>"
                f"<td>{e(r['where'])}</td><td>{tex_html(_paper_cell(r))}</td>"
                f"<td>{e(_ours(r))}</td><td>{tol}</td>"
                f"<td class='{_status_class(r['status'])}'>{e(r['status'])}</td>"
                f"<td>{_html_figure(r)}</td></tr>")
        body.append("</table>")
    if rep_rows:
        body += ["<h2>Reported, not claimed</h2>",
                 "<p>Optimiser outputs at the point they were optimised for, and similar "
                 "values: shown for completeness, never counted as reproduced.</p>",
                 "<table><tr><th>id</th><th>what</th><th>case</th><th>value</th></tr>"]
        body += [f"<tr><td>{e(r['id'])}</td><td>{e(r['text'])}</td><td>{e(r['case'])}</td>"
                 f"<td>{e(_fmt(r['value']))} {e(r['unit'])}</td></tr>" for r in rep_rows]
        body.append("</table>")
    body += ["<h2>Cases</h2>", "<table><tr><th>case</th><th>time</th><th>status</th></tr>"]
    body += [f"<tr><td>{e(k)}</td><td>{v['wall']:.1f} s</td>"
             f"<td class='{'pass' if 'error' not in v else 'fail'}'>{e(v.get('error', 'ok'))}"
             "</td></tr>" for k, v in runs.items()]
    body.append("</table>")
    if broken:
        body += ["<h2>Problems</h2><ul>"]
        body += [f"<li>claims of <code>{e(k)}</code> could not be loaded: {e(v)}</li>"
                 for k, v in broken.items()]
        body.append("</ul>")
    return ("<!doctype html><html><head><meta charset='utf-8'><title>spaced-origami "
            f"reproduction</title><style>{_CSS}</style></head><body>" + "\n".join(body)
            + "</body></html>\n")
