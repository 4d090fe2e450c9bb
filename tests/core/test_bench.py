"""`spaced-origami bench`: RESULTS.md assembled from each area's recorded section."""

from pathlib import Path

import pytest

from origami_core.bench import run_benchmarks


def test_bench_assembles_results(tmp_path):
    (tmp_path / "results").mkdir()
    (tmp_path / "bench_x.py").write_text(
        "from pathlib import Path\n"
        "Path(__file__).with_name('results').joinpath('x.md').write_text("
        "'# X\\n\\n| t |\\n|---|\\n| 1 s |\\n')\n")
    out = run_benchmarks(tmp_path)
    text = out.read_text()
    assert "machine:" in text and "## X" in text and "| 1 s |" in text
    with pytest.raises(ValueError, match="--only y"):
        run_benchmarks(tmp_path, only=["y"])
    (tmp_path / "results" / "x.md").write_text("# X\n\nold\n")
    run_benchmarks(tmp_path, run=False)
    assert "old" in Path(out).read_text()
