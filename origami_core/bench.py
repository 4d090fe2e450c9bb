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


def _demote(section: str) -> str:
    """Shift a section's markdown headings so that its top level becomes '##'."""
    import re

    levels = [len(m) for m in re.findall(r"^(#+) ", section, flags=re.M)]
    shift = 2 - min(levels) if levels else 0
    return re.sub(r"^(#+) ", lambda m: "#" * (len(m.group(1)) + shift) + " ", section,
                  flags=re.M)


def run_benchmarks(folder: Path = Path("benchmarks"), smoke: bool = False,
                   only: list[str] | None = None, run: bool = True) -> Path:
    """Run each benchmark script (``--smoke`` for small sizes) and rewrite RESULTS.md.

    ``only``: names of the areas to run (``kinematics`` runs bench_kinematics.py);
    ``run=False`` only reassembles RESULTS.md from benchmarks/results/*.md (each
    section keeps the date and machine it was measured on).
    """
    folder = Path(folder)
    scripts = sorted(folder.glob("bench_*.py"))
    if not scripts:
        raise ValueError(f"no benchmarks/bench_*.py scripts in {folder}")
    if only:
        unknown = set(only) - {s.stem.removeprefix("bench_") for s in scripts}
        if unknown:
            raise ValueError(f"--only {', '.join(sorted(unknown))}: no such benchmark in "
                             f"{folder} (have {', '.join(s.stem for s in scripts)})")
        scripts = [s for s in scripts if s.stem.removeprefix("bench_") in only]
    failures = []
    for script in scripts if run else []:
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
        text += [_demote(s.read_text().rstrip()), ""]
    out = folder / "RESULTS.md"
    out.write_text("\n".join(text) + "\n")
    return out
