"""Benchmarks of the bar-and-hinge mechanics (run time next to what it buys).

    python benchmarks/bench_mechanics.py [--smoke]

All timings are best-of-N wall times (the 2-core machine is shared with other jobs).

1. N4B5 Miura sheet (10 x 10 and 20 x 20 cells, 1,323 and 5,043 DOF) folded by MGDCM
   from a 5 deg pre-fold: time per full Newton iteration (tangent assembly + one
   factorisation + two solves) against MERLIN2/Octave (~0.1 s and ~3 s), the split
   into assembly / factorisation / solve, and the factorisations compared on the
   path's last tangent (banded Cholesky, SuperLU with MMD(A^T+A)/COLAMD/NATURAL on
   the natural or a reverse Cuthill-McKee ordering).
2. One MGDCM folding path of the basic assembly (eta = 60 deg, 2 deg pre-fold, to
   theta = 70 deg): time per path against lam0 (the step size) and the max deviation
   from the rigid beta(theta), so speed is never bought with silent error.
3. The 181-point locked-stiffness sweep over eta.
"""

from __future__ import annotations

import sys
import time

import numpy as np
import scipy.sparse.linalg as spla
from scipy.sparse.csgraph import reverse_cuthill_mckee

from origami_core import Link, MiuraCell
from origami_core.mechanics import mesh_sheet, mgdcm
from origami_core.mechanics.folding import fold_path, folding_setup
from origami_core.mechanics.solvers import factorize_data
from origami_core.mechanics.stiffness import eta_sweep
from origami_core.stack import Stack

CELL = MiuraCell(0.04, 0.04, np.deg2rad(60))
MERLIN = {10: 0.1, 20: 3.0}  # s per iteration, MERLIN2 under Octave (issue 3)


def best(fn, n: int = 5) -> float:
    """Best-of-n wall time [s] of fn()."""
    fn()
    ts = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return min(ts)


def sheet_fold(n_cells: int, n_steps: int, reps: int) -> None:
    m = mesh_sheet(CELL, 2 * n_cells, 2 * n_cells, theta=np.deg2rad(5.0))
    nx = 2 * n_cells
    fixed = np.zeros((m.model.n_nodes, 3), bool)
    fixed[m.node(0, 0, 0)] = True
    fixed[m.node(0, 0, 2), [0, 2]] = True
    fixed[m.node(0, nx, 0), 2] = True
    free = ~fixed.ravel()
    load_nodes = np.array([n for n, (i, _) in zip(m.layer_vertex_nodes[0], m.layer_vertex_ij[0],
                                                   strict=True) if i == nx])
    P = np.zeros((m.model.n_nodes, 3))
    P[load_nodes, 0] = -1.0
    runs = [mgdcm(m.model, free, lambda x, dx: P.ravel(), n_steps=n_steps, lam0=0.005,
                  tol=1e-6, on_failure="stop") for _ in range(reps)]
    res = min(runs, key=lambda r: r.wall_s)
    st = res.stats
    per_it = res.wall_s / st["tangents"]
    th = m.fold_angle(res.x[-1])
    print(f"N4B5 {n_cells}x{n_cells} cells, {m.model.n_dof} DOF: {res.n_increments} increments, "
          f"{st['tangents']} Newton iterations ({st['cholesky']} positive definite), "
          f"theta 5 -> {np.rad2deg(th):.1f} deg, {res.message}")
    ref = MERLIN.get(n_cells)
    vs = (f"{ref / per_it:.0f}x faster than MERLIN2's {ref:g} s" if ref
          else "no MERLIN2 reference at this size")
    print(f"   per iteration (path wall / iterations, best of {reps}): {1e3 * per_it:.2f} ms = "
          f"{vs}; "
          f"assembly {1e3 * st['t_assembly_s'] / st['assemblies']:.2f} ms, factorisation "
          f"{1e3 * st['t_factor_s'] / st['tangents']:.2f} ms ({st['method']}), 2 solves "
          f"{1e3 * st['t_solve_s'] / st['tangents']:.2f} ms")
    # the factorisations on the path's last tangent, isolated (best of 5)
    f, data, asm = m.model.force_and_tangent_data(res.x[-1], free)
    K = asm.csc(data)
    ta = best(lambda: m.model.force_and_tangent_data(res.x[-1], free))
    rows = [("assembly (force + tangent data)", ta)]
    rows.append((f"banded Cholesky (kd = {asm._layouts.kd})",
                 best(lambda: factorize_data(asm, data, method="banded"))))
    rcm = reverse_cuthill_mckee(K, symmetric_mode=True)
    Kr = K[rcm][:, rcm].tocsc()
    for spec, sym in (("MMD_AT_PLUS_A", True), ("COLAMD", False), ("COLAMD", True)):
        kw = dict(permc_spec=spec, diag_pivot_thresh=0.1 if sym else 1.0,
                  options=dict(SymmetricMode=True) if sym else {})
        rows.append((f"SuperLU {spec}{' symmetric mode' if sym else ''}",
                     best(lambda kw=kw: spla.splu(K, **kw), 3)))
    rows.append(("SuperLU NATURAL on RCM order",
                 best(lambda: spla.splu(Kr, permc_spec="NATURAL"), 3)))
    for name, t in rows:
        print(f"   {name:45s} {1e3 * t:8.2f} ms")


def basic_path(lam0s: tuple[float, ...], reps: int) -> None:
    st = Stack.basic_assembly(CELL, Link(np.deg2rad(60), 0.02))
    s = folding_setup(st, theta0=np.deg2rad(2.0), perturb="edges_bottom")
    for lam0 in lam0s:
        fps = [fold_path(s, n_steps=600, lam0=lam0, theta_max=np.deg2rad(70.0))
               for _ in range(reps)]
        fp = min(fps, key=lambda f: f.path.wall_s)
        p = fp.path
        print(f"basic assembly path, lam0 = {lam0:g}: {p.n_increments} increments, "
              f"{p.stats['tangents']} iterations, {p.wall_s:.3f} s "
              f"({1e3 * p.wall_s / max(p.n_increments, 1):.2f} ms/increment, "
              f"{200e-3 * 1e3 * p.wall_s / max(p.n_increments, 1):.2f} s per 200), "
              f"theta_end {np.rad2deg(fp.theta[-1]):.1f} deg, max |beta - rigid| "
              f"{np.rad2deg(fp.max_beta_deviation):.3f} deg")


def sweep(n_eta: int, reps: int) -> None:
    eta = np.linspace(0, np.pi, n_eta)
    t = best(lambda: eta_sweep(CELL, eta, np.deg2rad(45.0), 0.02), reps)
    C = eta_sweep(CELL, eta, np.deg2rad(45.0), 0.02)
    print(f"locked stiffness sweep: {n_eta} eta points in {t:.2f} s "
          f"({1e3 * t / n_eta:.1f} ms per mesh + factorisation + 3 solves); "
          f"K_x(0..180) range {1 / C[:, 0, 0].max():.3g}..{1 / C[:, 0, 0].min():.3g} N/m")


if __name__ == "__main__":
    smoke = "--smoke" in sys.argv
    sheet_fold(4 if smoke else 10, 5 if smoke else 50, 1 if smoke else 3)
    if not smoke:
        sheet_fold(20, 10, 2)
    basic_path((0.2,) if smoke else (0.4, 0.2, 0.1, 0.07), 1 if smoke else 3)
    sweep(19 if smoke else 181, 1 if smoke else 3)
