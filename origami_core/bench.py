"""``spaced-origami bench``: run every ``benchmarks/bench_*.py``, rewrite RESULTS.md.

Each benchmark script prints run time against error and writes its own
``benchmarks/results/<area>.md``; RESULTS.md is the machine, the date and those
sections, so one command refreshes the whole record.
"""

from __future__ import annotations

import datetime
import platform
import subprocess
import sys
from pathlib import Path

__all__ = ["machine_description", "run_benchmarks"]


def machine_description() -> str:
    """CPU model, core count and Python/numpy versions of this machine."""
    import os

    import numpy as np

    cpu = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, "
            f"numpy {np.__version__}")


def run_benchmarks(folder: Path = Path("benchmarks"), smoke: bool = False) -> Path:
    """Run each benchmark script (``--smoke`` for small sizes) and rewrite RESULTS.md."""
    folder = Path(folder)
    scripts = sorted(folder.glob("bench_*.py"))
    if not scripts:
        raise ValueError(f"no benchmarks/bench_*.py scripts in {folder}")
    failures = []
    for script in scripts:
        cmd = [sys.executable, str(script)] + (["--smoke"] if smoke else [])
        print(f"== {script.name}", file=sys.stderr)
        proc = subprocess.run(cmd, text=True)
        if proc.returncode:
            failures.append(script.name)
    sections = sorted((folder / "results").glob("*.md"))
    today = datetime.date.today().isoformat()
    text = ["# Benchmark results", "",
            f"Rewritten by `spaced-origami bench` on {today}; machine: {machine_description()}.",
            "Each section below names the date and machine it was measured on.", ""]
    if failures:
        text += [f"Failed this run: {', '.join(failures)}", ""]
    for s in sections:
        text += [s.read_text().rstrip(), ""]
    out = folder / "RESULTS.md"
    out.write_text("\n".join(text) + "\n")
    return out
