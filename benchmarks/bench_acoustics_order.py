"""Element order against time to accuracy on the rigid cylinder (k a = 2.75, 300 Hz), the
project's P1-P4 and, when ``NGSOLVE_PYTHON`` names the python of the benchmark-only NGSolve
environment, ``benchmarks/peer_ngsolve.py`` at p = 1..6 in the same run.

    python benchmarks/bench_acoustics_order.py            # full table (a few minutes)
    python benchmarks/bench_acoustics_order.py --smoke    # seconds, nothing recorded
    NGSOLVE_PYTHON=/work/ngvenv/bin/python python benchmarks/bench_acoustics_order.py

Same problem on both sides: physical box [-1.25, 1.25]^2, PML lambda/2 with the
stretch ``1 + i beta0 (xi/L)^2`` (R = 1e-6), the frame cut at the box's corners, the
relative L2 error of the scattered field over the physical box against the series.
"wall" = mesh (gmsh / netgen) + assembly + factorisation and solve, best of
``--repeat``; the error computation is outside it.  Then, for each target (0.1 %,
0.01 %), the fastest setting of each code that reaches it.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
PPWS = {1: [10, 14, 20, 28], 2: [6, 8, 10, 11.25, 14, 17, 20, 24, 28],
        3: [4, 5, 5.25, 6, 7, 8, 9.25, 10, 12], 4: [3, 3.5, 4, 4.5, 5, 5.5, 6, 8]}
TARGETS = (1e-3, 1e-4)


def ours(orders, repeat, smoke):
    from acoustics import scenes as sc
    from acoustics.analytic import rigid_cylinder_scattered
    from acoustics.constants import wavenumber
    from acoustics.metrics import l2_error
    from acoustics.solve import HelmholtzSystem, SolverOptions, mesh_for

    f, a = 300.0, 0.5
    k = wavenumber(f)
    scene = sc.rigid_cylinder(a)
    rows = []
    for p in orders:
        for ppw in (PPWS[p][:2] if smoke else PPWS[p]):
            o = SolverOptions(ppw=ppw, order=p)
            best = None
            for _ in range(repeat):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    t0 = time.perf_counter()
                    sm = mesh_for(scene, f, o)
                    t1 = time.perf_counter()
                    system = HelmholtzSystem(sm, o, k)
                    t2 = time.perf_counter()
                    sol = system.solve(k)
                    t3 = time.perf_counter()
                run = dict(mesh_s=t1 - t0, assembly_s=t2 - t1, solve_s=t3 - t2, wall_s=t3 - t0)
                if best is None or run["wall_s"] < best[0]["wall_s"]:
                    best = (run, system, sol)
            run, system, sol = best
            err = l2_error(system, sol.u[:, 0], lambda x, y: rigid_cylinder_scattered(x, y, k, a))
            rows.append(dict(code="project", order=p, ppw=ppw, ndof=system.ndof, error=err,
                             factor_s=sol.factor_time, **run))
            _print_row(rows[-1])
    return rows


def _print_row(r):
    print(f"| {r['code']} | {r['order']} | {r['ppw']:g} | {r['ndof']} | {r['error']:.3e} | "
          f"{r['mesh_s']:.3f} | {r['assembly_s']:.3f} | {r['solve_s']:.3f} | "
          f"{r['wall_s']:.3f} |", flush=True)


def peer(python, orders, repeat, smoke):
    cmd = [python, str(HERE / "peer_ngsolve.py"), "--orders", *map(str, orders),
           "--repeat", str(repeat)] + (["--quick"] if smoke else [])
    rows = []
    with subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True) as proc:
        for line in proc.stdout:
            r = json.loads(line)
            rows.append(r)
            _print_row(r)
    if proc.returncode:
        raise RuntimeError(f"{' '.join(cmd)} exited with {proc.returncode}")
    return rows


def series_check(python):
    """The peer's copy of the series against acoustics.analytic at four points."""
    from acoustics.analytic import rigid_cylinder_scattered
    from acoustics.constants import wavenumber

    out = subprocess.run([python, str(HERE / "peer_ngsolve.py"), "--series-check"],
                         capture_output=True, text=True, check=True).stdout
    v = np.array([complex(*z) for z in json.loads(out)["series"]])
    ref = rigid_cylinder_scattered(np.array([0.6, -0.9, 1.2, 0.0]),
                                   np.array([0.1, 0.5, -1.1, 0.8]), wavenumber(300.0), 0.5)
    return float(np.abs(v - ref).max() / np.abs(ref).max())


def summary(rows):
    print("\n## Fastest setting per code reaching each target (wall = mesh + assembly + solve)")
    print("| target | code | order | ppw | DOF | error | mesh [s] | assembly [s] | solve [s] | "
          "wall [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for tgt in TARGETS:
        for code in sorted({r["code"] for r in rows}):
            ok = [r for r in rows if r["code"] == code and r["error"] <= tgt]
            if not ok:
                print(f"| {tgt:.0e} | {code} | not reached | | | | | | | |")
                continue
            r = min(ok, key=lambda r: r["wall_s"])
            print(f"| {tgt:.0e} | {code} | {r['order']} | {r['ppw']:g} | {r['ndof']} | "
                  f"{r['error']:.2e} | {r['mesh_s']:.3f} | {r['assembly_s']:.3f} | "
                  f"{r['solve_s']:.3f} | {r['wall_s']:.3f} |")
        best = {c: min((r["wall_s"] for r in rows if r["code"] == c and r["error"] <= tgt),
                       default=np.inf) for c in ("project", "ngsolve")}
        if np.isfinite(best["ngsolve"]):
            print(f"\ntarget {tgt:.0e}: project / NGSolve wall time = "
                  f"{best['project'] / best['ngsolve']:.2f}\n")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help="two sizes per order, one repeat")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    repeat = 1 if args.smoke else args.repeat
    load = os.getloadavg()
    print(f"load average at the start: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    print("\n## Rigid cylinder, k a = 2.75: error against time (best of "
          f"{repeat}; ngsolve: static condensation, sparse Cholesky, one thread)")
    print("| code | order | ppw | DOF | error | mesh [s] | assembly [s] | solve [s] | wall [s] |")
    print("|---|---|---|---|---|---|---|---|---|")
    python = os.environ.get("NGSOLVE_PYTHON")
    if not python:
        print("(NGSOLVE_PYTHON not set: the NGSolve side is skipped)")
    # interleaved, low orders once, the high orders twice: the shared machine's load drifts
    # by 2-4x within minutes, so each code's best is taken over both passes
    rows = ours([1, 2], repeat, args.smoke)
    if python:
        rows += peer(python, [1, 2], repeat, args.smoke)
    for _ in range(1 if args.smoke else 2):
        rows += ours([3, 4], repeat, args.smoke)
        if python:
            rows += peer(python, [3, 4, 5, 6], repeat, args.smoke)
    if python:
        print(f"\nseries of peer_ngsolve.py vs acoustics.analytic: max relative difference "
              f"{series_check(python):.1e}")
    summary(rows)
    load = os.getloadavg()
    print(f"\nload average at the end: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")


if __name__ == "__main__":
    sys.path.insert(0, str(HERE))
    from _record import record

    with record("acoustics-order", "Acoustics: element order vs NGSolve "
                "(`benchmarks/bench_acoustics_order.py`)", "--smoke" in sys.argv):
        main()
