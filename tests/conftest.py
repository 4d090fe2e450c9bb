"""Shared test configuration: the Agg backend, and every case run once with quick settings.

``quick_runs`` runs the reproduction report once per session (every case in ``cases/``
with quick settings, as ``spaced-origami reproduce --quick`` does); the tests that read a
case's outputs take its run folder from there instead of running the case again.
"""

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib
import pytest

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class QuickRuns:
    """The session's quick reproduction: REPORT.md, claims.json's content, run folders."""

    report: Path
    data: dict[str, Any]
    runs: Path

    def run_dir(self, stem: str) -> Path:
        """The run folder of ``cases/<stem>.toml``; fails the test if that case failed."""
        from origami_core.cases import load_case

        case = self.data["cases"].get(stem, {})
        if "error" in case:
            pytest.fail(f"case {stem} failed in the quick reproduction: {case['error']}")
        return self.runs / load_case(ROOT / "cases" / f"{stem}.toml").name

    def summary(self, stem: str) -> dict[str, Any]:
        return json.loads((self.run_dir(stem) / "summary.json").read_text())


@pytest.fixture(scope="session")
def quick_runs(tmp_path_factory) -> QuickRuns:
    from origami_core.reproduce import reproduce

    out = tmp_path_factory.mktemp("reproduce")
    path = reproduce(out=out, quick=True, progress=False, cases_dir=ROOT / "cases")
    return QuickRuns(path, json.loads((out / "claims.json").read_text()), out / "cases")
