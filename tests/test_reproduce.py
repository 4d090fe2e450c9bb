"""`spaced-origami reproduce --quick`: every case runs, and no claim that passed before fails.

The baseline (tests/data/reproduce_baseline.json) lists the claims that passed
when it was last recorded with ``python tests/test_reproduce.py --record``; a
claim may join it, but one in it that now fails is a regression.
"""

import json
import sys
from pathlib import Path

import pytest

from origami_core.reproduce import collect_claims, reproduce

ROOT = Path(__file__).resolve().parents[1]
BASELINE = ROOT / "tests" / "data" / "reproduce_baseline.json"


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    path = reproduce(out=out, quick=True, progress=False, cases_dir=ROOT / "cases")
    return path, json.loads((out / "claims.json").read_text())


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


def test_report_lists_every_claim_with_reasons(report):
    path, data = report
    text = path.read_text()
    claims, _ = collect_claims()
    assert len({c.id for c in claims}) == len(claims), "claim ids must be unique"
    for c in claims:
        assert c.id in text
        if not c.reproducible:
            assert c.reason, f"{c.id}: a claim that does not reproduce needs a reason"
    assert (path.parent / "REPORT.html").is_file()


if __name__ == "__main__" and "--record" in sys.argv:
    out = ROOT / "runs" / "reproduce-baseline"
    reproduce(out=out, quick=True, progress=True, cases_dir=ROOT / "cases")
    rows = json.loads((out / "claims.json").read_text())["claims"]
    passing = sorted(r["id"] for r in rows if r["status"] == "pass")
    BASELINE.write_text(json.dumps({"passing": passing}, indent=1) + "\n")
    print(f"{len(passing)} passing claims recorded in {BASELINE}")
