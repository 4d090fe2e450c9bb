"""`spaced-origami reproduce --quick`: every case runs, and no claim that passed before fails.

The baseline (tests/data/reproduce_baseline.json) lists the claims that passed
when it was last recorded with ``python tests/test_reproduce.py --record`` (with their
kinds and the headline); a claim may join it, but one in it that now fails is a
regression.
"""

import json
import re
import sys
from pathlib import Path

import pytest

from origami_core.reproduce import MISSING, collect_claims, reproduce

ROOT = Path(__file__).resolve().parents[1]
BASELINE = ROOT / "tests" / "data" / "reproduce_baseline.json"


@pytest.fixture(scope="module")
def report(quick_runs):
    """The session's quick reproduction (tests/conftest.py), run once for every test."""
    return quick_runs.report, quick_runs.data


def test_every_case_runs(report):
    _, data = report
    errors = {k: v["error"] for k, v in data["cases"].items() if "error" in v}
    assert not errors
    assert not data["broken"]
    names = {p.stem for p in (ROOT / "cases").glob("*.toml")}
    assert set(data["cases"]) == names


def test_no_claim_regresses(report):
    _, data = report
    status = {r["id"]: r["status"] for r in data["claims"]}
    baseline = json.loads(BASELINE.read_text())["passing"]
    regressed = {i: status.get(i, "missing") for i in baseline if status.get(i) != "pass"}
    assert not regressed


def test_report_lists_every_claim_with_its_cause(report):
    """Every claim is in the report; every failing claim says why, in numbers of this run
    (every placeholder of its reason filled from the run's summary)."""
    path, data = report
    text = path.read_text()
    claims, _ = collect_claims()
    assert len({c.id for c in claims}) == len(claims), "claim ids must be unique"
    for c in claims:
        assert c.id in text
    for r in data["claims"]:
        if r["status"] != "pass":
            assert r["reason"], f"{r['id']}: a claim that fails needs its cause"
        assert MISSING not in r["reason"], f"{r['id']}: {r['reason']}"


def test_headline_counts_the_paper_numbers_by_kind(report):
    path, data = report
    h = data["headline"]
    paper = [r for r in data["claims"] if r["kind"] in ("paper", "derived", "reading")]
    assert h["paper_numbers"] == len(paper)
    assert (h["reproduced_as_printed"] + h["reproduced_under_reading"] + h["not_reproduced"]
            == len(paper))
    assert "reproduced under a stated reading" in path.read_text()


def test_html_report_is_tables_with_status_and_figures(report):
    path, data = report
    page = (path.parent / "REPORT.html").read_text()
    assert "<pre>" not in page and page.count("<table>") >= 4
    assert "class='pass'" in page and "class='fail'" in page
    assert "()" not in page  # no empty "bandwidth.png ()" captions
    assert not re.search(r"— paper\s*<", page)  # no dangling "-- paper" captions
    quoted = [r for r in data["claims"] if r["quote"]]
    assert page.count("<blockquote>") == len(quoted)


def record(claims_json: Path) -> int:
    """Write the baseline from a quick run's claims.json; returns the number passing."""
    data = json.loads(Path(claims_json).read_text())
    rows = data["claims"]
    passing = sorted(r["id"] for r in rows if r["status"] == "pass")
    BASELINE.write_text(json.dumps({"passing": passing, "headline": data["headline"],
                                    "kinds": {r["id"]: r["kind"] for r in rows}},
                                   indent=1) + "\n")
    return len(passing)


if __name__ == "__main__" and "--record" in sys.argv:
    # python tests/test_reproduce.py --record [claims.json of a quick run]
    args = [a for a in sys.argv[1:] if a != "--record"]
    if args:
        src = Path(args[0])
    else:
        out = ROOT / "runs" / "reproduce-baseline"
        reproduce(out=out, quick=True, progress=True, cases_dir=ROOT / "cases")
        src = out / "claims.json"
    print(f"{record(src)} passing claims recorded in {BASELINE}")
