"""tools/compare_summaries.py: per-key relative differences, timings left out, exit status."""

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("compare_summaries",
                                               ROOT / "tools" / "compare_summaries.py")
cs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(cs)


def _write(tmp_path, name, summary):
    d = tmp_path / name
    d.mkdir()
    (d / "summary.json").write_text(json.dumps(summary))
    return d


def test_equal_summaries_pass_and_timings_are_ignored(tmp_path, capsys):
    base = {"case": "c", "x": 1.0, "nested": {"a": [1.0, 2.0], "s": "ok"}, "wall_time_s": 3.0,
            "path_wall_s": 1.0}
    new = dict(base, wall_time_s=9.0, path_wall_s=5.0, added=4.0)
    b = _write(tmp_path, "base", base)
    assert cs.main([str(b / "summary.json"), str(_write(tmp_path, "c", new))]) == 0
    out = capsys.readouterr().out
    assert "max rel diff 0.000e+00" in out and "added" in out


def test_a_difference_above_tol_or_a_missing_key_fails(tmp_path):
    base = {"case": "c", "x": 1.0, "y": None, "nested": {"a": [1.0, 2.0]}}
    claims = tmp_path / "claims.json"
    claims.write_text(json.dumps({"cases": {"c": {"summary": base}}}))
    near = dict(base, x=1.0 + 1e-12)
    assert cs.main([str(claims), str(_write(tmp_path, "c1", near))]) == 0
    off = dict(base, nested={"a": [1.0, 2.0 + 1e-6]})
    assert cs.main([str(claims), str(_write(tmp_path, "c2", off))]) == 1
    missing = {"case": "c", "x": 1.0, "nested": {"a": [1.0, 2.0]}}
    assert cs.main([str(claims), str(_write(tmp_path, "c3", missing))]) == 1
    diffs, _ = cs.compare(base, dict(base, y=0.0))
    assert diffs["y"] == float("inf")
