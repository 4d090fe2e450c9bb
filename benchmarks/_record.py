"""Record a benchmark run: tee its printed output into ``benchmarks/results/<area>.md``.

Every number in a results file (and so in RESULTS.md) is then printed by the script
during the run that wrote it, under a header with the date, the machine and the
exact command.  Smoke runs print only and write nothing.
"""

from __future__ import annotations

import contextlib
import datetime
import io
import os
import shlex
import sys
import time
from collections.abc import Iterator
from pathlib import Path

from origami_core.bench import machine_description

RESULTS = Path(__file__).resolve().parent / "results"


def load_average(minutes: int = 1) -> str:
    """The machine's load average over the last 1 (``minutes=1``) or 1, 5 and 15 minutes
    (``minutes=15``), printed beside a timing; ``"n/a"`` where the OS has none."""
    try:
        loads = os.getloadavg()
    except OSError:
        return "n/a"
    return ", ".join(f"{x:.2f}" for x in (loads[:1] if minutes == 1 else loads))


class _Tee(io.TextIOBase):
    def __init__(self, *streams) -> None:
        self.streams = streams

    def write(self, s: str) -> int:
        for st in self.streams:
            st.write(s)
        return len(s)

    def flush(self) -> None:
        for st in self.streams:
            st.flush()


@contextlib.contextmanager
def record(area: str, title: str, smoke: bool, note: str = "") -> Iterator[None]:
    """Tee stdout while the block runs; unless ``smoke``, write results/<area>.md from it."""
    buf = io.StringIO()
    old = sys.stdout
    sys.stdout = _Tee(old, buf)
    started = datetime.datetime.now(datetime.UTC)
    try:
        yield
    finally:
        sys.stdout = old
    if smoke:
        return
    cmd = "python " + " ".join(shlex.quote(a) for a in [f"benchmarks/{Path(sys.argv[0]).name}",
                                                         *sys.argv[1:]])
    minutes = (datetime.datetime.now(datetime.UTC) - started).total_seconds() / 60
    text = "\n".join([
        f"## {title}", "",
        f"Measured {started:%Y-%m-%d %H:%M} UTC on {machine_description()}, a machine shared "
        f"with other jobs (timings vary with the load), by `{cmd}` ({minutes:.1f} min). "
        "Everything below is this run's printed output." + (f" {note}" if note else ""), "",
        "```text", buf.getvalue().rstrip(), "```", ""])
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / f"{area}.md").write_text(text)


def best(fn, n: int = 5, warmup: bool = True) -> float:
    """Best-of-``n`` wall time [s] of ``fn()`` (after one untimed call if ``warmup``)."""
    if warmup:
        fn()
    ts = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return min(ts)
