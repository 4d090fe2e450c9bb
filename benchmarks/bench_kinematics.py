"""Kinematics benchmarks: run time against error.

1. beta over a 181 eta x 90 theta x 50 d grid, vectorised (Eq. GeneralSolution)
   against a plain scalar loop with the math module over the same points, in
   the same run; error = max |difference|.
2. Classification (locking-angle) map over 181 eta x 50 d: time against the
   error of the locking angle versus n_theta samples (reference: n_theta = 5761).
3. Packing-ratio map over the same grid.
4. The eta-gamma design space (181 eta x 90 gamma, the pipeline's two gamma grids, at
   d = 0.5a, a, 2a): one classification call over a cell_grid against one
   locking_angle_grid call per (d, gamma), in the same run; error = designs classified
   differently (the two must agree exactly).

Usage: python benchmarks/bench_kinematics.py [--smoke]
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np
from _record import best, load_average, record  # benchmarks/ is the script folder

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from origami_core import MiuraCell, sway_angle  # noqa: E402
from origami_core.kinematics import (  # noqa: E402
    cell_grid,
    flat_foldable_grid,
    link_grid,
    locking_angle_grid,
)
from origami_core.packing import packing_ratio_grid  # noqa: E402


def beta_scalar(a, b, gamma, eta, theta):
    """The paper's Eq. GeneralSolution for one point, math module only (the slow reference)."""
    if theta == 0.0:
        return math.pi / 2
    st, ct = math.sin(theta), math.cos(theta)
    root = math.sqrt(1 + (math.tan(gamma) * ct) ** 2)
    H = a * math.sin(gamma) * st
    S = b * math.tan(gamma) * ct / root
    L = a * math.sqrt(1 - (math.sin(gamma) * st) ** 2)
    V = b / root
    ce = 0.0 if abs(eta - math.pi / 2) < 1e-12 else math.cos(eta)
    c1, c2, c3, c4, c5, c6 = L, H, a * ce, -S, V, b * math.cos(gamma - eta)
    n1 = math.sqrt((c3 * c4) ** 2 + (c2 * c6) ** 2 + (c1 * c6 - c3 * c5) ** 2)
    n2 = math.sqrt((c2 * c5) ** 2 + (c2 * c4) ** 2 + (c1 * c4) ** 2)
    beta = math.atan2(-c3 * c4 * n2, c2 * c5 * n1)
    return beta + math.pi if beta < 0 else beta


def timed(fn, n: int = 5, warmup: bool = True):
    """(best-of-``n`` wall time [s] by ``_record.best``, the output of the last call):
    the timed calls give the result, no extra call to get it."""
    last = {}

    def call():
        last["out"] = fn()

    return best(call, n=n, warmup=warmup), last["out"]


def main(smoke: bool) -> None:
    n_eta, n_th, n_d = (37, 18, 10) if smoke else (181, 90, 50)
    print(f"load average (1, 5, 15 min) at the start: {load_average(15)}")
    cell = MiuraCell(0.04, 0.04, np.deg2rad(60))
    eta = np.linspace(0, np.pi, n_eta)
    theta = np.linspace(0, np.pi / 2, n_th)
    d = np.linspace(0.002, 0.08, n_d)
    lines = []

    # 1. beta grid (beta does not depend on d, but the grid is evaluated in full)
    def vec():
        return sway_angle(cell, link_grid(eta[:, None, None], d[None, None, :]),
                          theta[None, :, None] + 0 * d[None, None, :])

    t_vec, bv = timed(vec)
    t0 = time.perf_counter()
    bs = np.array([[[beta_scalar(cell.a, cell.b, cell.gamma, e, t) for _ in d] for t in theta]
                   for e in eta])
    t_loop = time.perf_counter() - t0
    err = float(np.abs(bv - bs).max())
    pts = n_eta * n_th * n_d
    lines.append(f"| beta grid {n_eta} x {n_th} x {n_d} ({pts} points) | vectorised | "
                 f"{t_vec * 1e3:.1f} ms | scalar loop {t_loop:.2f} s, ratio "
                 f"{t_loop / t_vec:.0f}x | max diff {err:.1e} rad |")

    # 2. locking-angle map: time vs accuracy in n_theta
    ref = locking_angle_grid(cell, eta[:, None], d[None, :], n_theta=5761)
    for nt in (91, 361, 721, 1441):
        def lock_map(nt=nt):
            return locking_angle_grid(cell, eta[:, None], d[None, :], n_theta=nt)

        t, lk = timed(lock_map, n=2, warmup=False)
        e = float(np.abs(lk - ref).max())
        mis = int(((lk < np.pi / 2) != (ref < np.pi / 2)).sum())
        lines.append(f"| classification map {n_eta} x {n_d}, n_theta = {nt} | vectorised + "
                     f"bisection | {t:.3f} s | misclassified vs n_theta = 5761: {mis} | "
                     f"max locking-angle diff {np.rad2deg(e):.1e} deg |")

    # 3. packing-ratio map (includes the classification at the default n_theta)
    def pack_map():
        return packing_ratio_grid(cell, eta[:, None], d[None, :])

    t, (_, ok) = timed(pack_map, n=2, warmup=False)
    lines.append(f"| packing-ratio map {n_eta} x {n_d} (4 x 3 x 2 block) | closed-form cuboid | "
                 f"{t:.3f} s | {int(ok.sum())} reachable designs | exact cuboid (tests: = "
                 "vertex bounding box to 1e-12) |")

    # 4. eta-gamma design space: one call over (d, eta, gamma) against one per (d, gamma)
    n_g = 10 if smoke else 45
    gam = np.concatenate([np.linspace(np.deg2rad(2), np.deg2rad(88), n_g),
                          (np.arange(n_g) + 0.5) * (np.pi / 2) / n_g])
    ratios = np.array([0.5, 1.0, 2.0])

    def design_grid():
        return flat_foldable_grid(cell_grid(cell.a, cell.b, gam[None, None, :]),
                                  eta[None, :, None], ratios[:, None, None] * cell.a)

    def design_loop():
        return np.stack([np.stack([locking_angle_grid(MiuraCell(cell.a, cell.b, float(g)),
                                                      eta, r * cell.a) >= np.pi / 2
                                   for g in gam], axis=-1) for r in ratios])

    (t_grid, ff_grid), (t_loop, ff_loop) = (timed(design_grid, n=2, warmup=False),
                                            timed(design_loop, n=1, warmup=False))
    mis = int((ff_grid != ff_loop).sum())
    lines.append(f"| design space {ratios.size} d x {n_eta} eta x {gam.size} gamma "
                 f"({ratios.size * n_eta * gam.size} designs) | one call (cell_grid) | "
                 f"{t_grid:.3f} s | one call per (d, gamma) {t_loop:.3f} s, ratio "
                 f"{t_loop / t_grid:.1f}x | classified differently: {mis} |")

    print("| what | method | time | reference | error |", "|---|---|---|---|---|", *lines,
          sep="\n")
    print(f"load average (1, 5, 15 min) at the end: {load_average(15)}")


if __name__ == "__main__":
    smoke = "--smoke" in sys.argv
    with record("kinematics", "Kinematics (`benchmarks/bench_kinematics.py`)", smoke,
                note="Times are best of several runs."):
        main(smoke)
