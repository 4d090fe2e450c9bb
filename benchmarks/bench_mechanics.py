"""Benchmarks of the bar-and-hinge mechanics (run time next to what it buys).

    python benchmarks/bench_mechanics.py [--smoke]

1. N4B5 Miura sheet (10 x 10 and 20 x 20 cells) folded by MGDCM: time per Newton
   iteration (assembly + one sparse LU + two solves) vs MERLIN2/Octave (~0.1 s and ~3 s).
2. One MGDCM folding path of the basic assembly (eta = 60 deg, 200 increments max).
3. The 181-point locked-stiffness sweep over eta.
4. (not yet run) a 7-layer stack of 10 x 10 cells: ``layered`` needs the mesher to merge the
   coincident link nodes that Stack.uniform puts on both faces of middle layers.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from origami_core import Link, MiuraCell
from origami_core.mechanics import mesh_sheet, mesh_stack, mgdcm
from origami_core.mechanics.folding import fold_path, folding_setup
from origami_core.mechanics.solvers import factorize
from origami_core.mechanics.stiffness import eta_sweep
from origami_core.stack import Stack

CELL = MiuraCell(0.04, 0.04, np.deg2rad(60))


def sheet_fold(n_cells: int, n_steps: int) -> None:
    m = mesh_sheet(CELL, 2 * n_cells, 2 * n_cells, theta=np.deg2rad(5.0))
    nx = 2 * n_cells
    fixed = np.zeros((m.model.n_nodes, 3), bool)
    fixed[m.node(0, 0, 0)] = True
    fixed[m.node(0, 0, 2), [0, 2]] = True
    fixed[m.node(0, nx, 0), 2] = True
    load_nodes = np.array([n for n, (i, _) in zip(m.layer_vertex_nodes[0], m.layer_vertex_ij[0],
                                                   strict=True) if i == nx])
    P = np.zeros((m.model.n_nodes, 3))
    P[load_nodes, 0] = -1.0
    t0 = time.perf_counter()
    res = mgdcm(m.model, ~fixed.ravel(), lambda x, dx: P.ravel(), n_steps=n_steps, lam0=0.05,
                tol=1e-8, on_failure="stop")
    wall = time.perf_counter() - t0
    its = res.total_iterations + res.n_increments  # + one predictor per increment
    th = m.fold_angle(res.x[-1])
    print(f"N4B5 {n_cells}x{n_cells} cells: {m.model.n_dof} DOF, {res.n_increments} increments, "
          f"{its} Newton iterations, {1e3 * wall / its:.2f} ms/iteration, theta 5 -> "
          f"{np.rad2deg(th):.1f} deg, max residual {res.residuals.max():.1e}")


def basic_path(n_steps: int) -> None:
    st = Stack.basic_assembly(CELL, Link(np.deg2rad(60), 0.02))
    s = folding_setup(st, theta0=np.deg2rad(2.0), perturb="edges_bottom")
    fp = fold_path(s, n_steps=n_steps, theta_max=np.deg2rad(70.0))
    p = fp.path
    print(f"basic assembly MGDCM path: {p.n_increments} increments, {p.total_iterations} "
          f"iterations, {p.wall_s:.3f} s ({1e3 * p.wall_s / max(p.n_increments, 1):.2f} "
          f"ms/increment), max |beta - rigid| {np.rad2deg(fp.max_beta_deviation):.2f} deg")
    for lam0 in (0.1, 0.2, 0.4):
        fp = fold_path(folding_setup(st, theta0=np.deg2rad(2.0), perturb="edges_bottom"),
                       n_steps=400, lam0=lam0, theta_max=np.deg2rad(70.0))
        print(f"   lam0 = {lam0}: {fp.path.n_increments} increments, "
              f"{fp.path.wall_s:.3f} s, max |beta - rigid| {np.rad2deg(fp.max_beta_deviation):.3f}"
              " deg")


def sweep(n_eta: int) -> None:
    eta = np.linspace(0, np.pi, n_eta)
    t0 = time.perf_counter()
    C = eta_sweep(CELL, eta, np.deg2rad(45.0), 0.02)
    wall = time.perf_counter() - t0
    print(f"locked stiffness sweep: {n_eta} eta points in {wall:.2f} s "
          f"({1e3 * wall / n_eta:.1f} ms per mesh + factorisation + 3 solves); "
          f"K_x(0..180) range {1 / C[:, 0, 0].max():.3g}..{1 / C[:, 0, 0].min():.3g} N/m")


def layered(n_layers: int, n_cells: int) -> None:
    rows = []
    for nl in range(2, n_layers + 1):
        st = Stack.uniform(CELL, Link(np.deg2rad(60), 0.02), nl, 2 * n_cells, 2 * n_cells)
        m = mesh_stack(st, np.deg2rad(30.0))
        free = np.ones(m.model.n_dof, bool)
        free[:9] = False  # hold the first three nodes: 9 constraints remove rigid motions
        t0 = time.perf_counter()
        reps = 3
        for _ in range(reps):
            _, K = m.model.force_and_tangent(m.model.X0, free)
            factorize(K)
        rows.append((m.model.n_dof, (time.perf_counter() - t0) / reps))
    dof, t = np.array(rows).T
    slope = np.polyfit(np.log(dof), np.log(t), 1)[0]
    for d_, t_ in rows:
        print(f"   {int(d_):6d} DOF: {1e3 * t_:.1f} ms per tangent + LU")
    print(f"stack of up to {n_layers} layers, {n_cells}x{n_cells} cells: growth exponent "
          f"{slope:.2f} (time ~ DOF^p)")


if __name__ == "__main__":
    smoke = "--smoke" in sys.argv
    sheet_fold(4 if smoke else 10, 5 if smoke else 20)
    if not smoke:
        sheet_fold(20, 10)
    basic_path(30 if smoke else 200)
    sweep(19 if smoke else 181)
    # layered(7, 10): blocked, see docs/mechanics.md (coincident link nodes on middle layers)
