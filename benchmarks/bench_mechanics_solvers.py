"""Sparse direct solvers on the bar-and-hinge tangents of layered stacks (issue 12).

    python benchmarks/bench_mechanics_solvers.py [--smoke]

1. One tangent of a stack of N layers of 10 x 10 cells (Stack.uniform, links on every
   panel of the even rows, staggered; folding.folding_setup with a 5 deg pre-fold; the
   7-layer one is 23,655 free DOF, 848k nonzeros): each factorisation of
   mechanics.linalg, one thread, timed (best of 2; PARDISO and the METIS ordering split
   into the once-per-pattern part and the per-tangent part) with its residual
   |K x - b| / |b| and its distance from SuperLU's solution (max norm over max |x|), for
   two right-hand sides; then with one step of iterative refinement (extended-precision
   residual, Factorization.solve(refine=1)): its cost and the distance from SuperLU's
   refined solution (the issue's 1e-10).
2. A Newton step of that stack in an MGDCM path (tangent assembly + factorisation +
   two solves, path wall time / factorisations) with banded Cholesky and the optional
   routes, the issue's goal <= 0.5 s at 7 layers.
3. The N4B5 Miura sheet of 20 x 20 cells (5,037 free DOF): time per Newton iteration
   of an MGDCM folding path with each factorisation (goal <= 8 ms).

The load average of the machine (/proc/loadavg) is printed with each part: on the shared
2-core machine every time scales with it.
"""

from __future__ import annotations

import sys
import time

import numpy as np
from _record import best as best_time  # benchmarks/ is the script folder
from _record import load_average

from origami_core import Link, MiuraCell
from origami_core.mechanics import mesh_sheet, mgdcm
from origami_core.mechanics.folding import folding_setup, folding_supports
from origami_core.mechanics.linalg import factorize_data, have_metis, have_pardiso
from origami_core.stack import Stack
from origami_core.threads import blas_threads

CELL = MiuraCell(0.04, 0.04, np.deg2rad(60))


def methods() -> list[str]:
    """The factorisations to compare (optional ones where installed)."""
    out = ["superlu", "banded"]
    if have_metis():
        out.append("superlu-nd")
    if have_pardiso():
        out.append("pardiso")
    return out


def best(fn, n: int) -> float:
    """Best-of-n wall time [s] of fn(), no warm-up call (the first factorisation counts)."""
    return best_time(fn, n, warmup=False)


def tangent_table(n_layers: int, n_cells: int, reps: int) -> None:
    s = folding_setup(Stack.uniform(CELL, Link(np.deg2rad(60), 0.02), n_layers,
                                    2 * n_cells, 2 * n_cells), theta0=np.deg2rad(5.0))
    M = s.mesh.model
    _, data, asm = M.force_and_tangent_data(M.X0, s.free)
    K = asm.csc(data)
    b = np.random.default_rng(0).standard_normal((K.shape[0], 2))
    print(f"{n_layers} layer(s) of {n_cells}x{n_cells} cells: {asm.n_free} free DOF, "
          f"{K.nnz} nonzeros, load {load_average()}", flush=True)
    ref_fac = factorize_data(asm, data, method="superlu")
    ref = ref_fac.solve(b)
    ref1 = ref_fac.solve(b, refine=1)
    with blas_threads(1):
        for m in methods():
            t_first = time.perf_counter()
            fac = factorize_data(asm, data, method=m, reuse_buffer="bench")
            t_first = time.perf_counter() - t_first  # incl. the once-per-pattern part
            t = best(lambda m=m: factorize_data(asm, data, method=m, reuse_buffer="bench"),
                     reps)
            fac = factorize_data(asm, data, method=m, reuse_buffer="bench")
            ts = best(lambda fac=fac: fac.solve(b), 2)
            x = fac.solve(b)
            res = np.linalg.norm(K @ x - b) / np.linalg.norm(b)
            diff = np.abs(x - ref).max() / np.abs(ref).max()
            tr = best(lambda fac=fac: fac.solve(b, refine=1), 2)
            x1 = fac.solve(b, refine=1)
            diff1 = np.abs(x1 - ref1).max() / np.abs(ref1).max()
            print(f"   {fac.method:16s} factorisation {t:8.3f} s (first call {t_first:7.3f} s), "
                  f"2 solves {ts:6.3f} s, |Kx - b|/|b| {res:.1e}, vs SuperLU {diff:.1e}; "
                  f"refined once: 2 solves {tr:6.3f} s, vs SuperLU refined {diff1:.1e}",
                  flush=True)


def newton_step(n_layers: int, n_cells: int, n_inc: int) -> None:
    s = folding_setup(Stack.uniform(CELL, Link(np.deg2rad(60), 0.02), n_layers,
                                    2 * n_cells, 2 * n_cells), theta0=np.deg2rad(5.0))
    M = s.mesh.model
    print(f"MGDCM path, {n_layers} layer(s) of {n_cells}x{n_cells} cells ({M.n_dof} DOF), "
          f"{n_inc} increments, load {load_average()}", flush=True)
    ref = None
    for m in [x for x in methods() if x != "superlu"] + ["auto"]:
        r = mgdcm(M, s.free, s.load, n_steps=n_inc, lam0=0.005, tol=1e-6, on_failure="stop",
                  method=m)
        st = r.stats
        nt = st["tangents"]
        per = r.wall_s / nt
        dx = "" if ref is None else (
            f", max |x - x_banded| / max |u| "
            f"{np.abs(r.x[-1] - ref.x[-1]).max() / np.abs(ref.x[-1] - ref.x[0]).max():.1e}")
        print(f"   {m:10s} -> {st['method']:16s} per Newton step {per:7.3f} s (assembly "
              f"{st['t_assembly_s'] / st['assemblies']:.3f}, factorisation "
              f"{st['t_factor_s'] / nt:.3f}, solves {st['t_solve_s'] / nt:.3f}); {nt} "
              f"factorisations, residual {r.residuals[-1]:.1e}{dx}", flush=True)
        ref = ref or r


def sheet(n_cells: int, n_steps: int, reps: int) -> None:
    m = mesh_sheet(CELL, 2 * n_cells, 2 * n_cells, theta=np.deg2rad(5.0))
    free, load_nodes = folding_supports(m)
    P = np.zeros((m.model.n_nodes, 3))
    P[load_nodes, 0] = -1.0
    P = P.ravel()
    print(f"N4B5 sheet {n_cells}x{n_cells} cells ({int(free.sum())} free DOF), {n_steps} "
          f"increments, best of {reps}, load {load_average()}", flush=True)
    for meth in [x for x in methods() if x != "superlu"] + ["auto"]:
        runs = [mgdcm(m.model, free, lambda x, dx: P, n_steps=n_steps, lam0=0.005, tol=1e-6,
                      on_failure="stop", method=meth) for _ in range(reps)]
        r = min(runs, key=lambda r: r.wall_s)
        st = r.stats
        nt = st["tangents"]
        print(f"   {meth:10s} -> {st['method']:16s} {1e3 * r.wall_s / nt:7.2f} ms per Newton "
              f"iteration (assembly {1e3 * st['t_assembly_s'] / st['assemblies']:.2f}, "
              f"factorisation {1e3 * st['t_factor_s'] / nt:.2f}, solves "
              f"{1e3 * st['t_solve_s'] / nt:.2f} ms), residual {r.residuals[-1]:.1e}",
              flush=True)


def main() -> None:
    smoke = "--smoke" in sys.argv
    print(f"optional routes: pymetis {have_metis()}, pypardiso {have_pardiso()}")
    if smoke:
        tangent_table(2, 3, 1)
        newton_step(2, 3, 1)
        sheet(4, 3, 1)
        return
    tangent_table(3, 10, 2)
    tangent_table(7, 10, 2)
    newton_step(7, 10, 2)
    sheet(20, 10, 2)


if __name__ == "__main__":
    from _record import record

    with record("mechanics_solvers", "Sparse solvers (`benchmarks/bench_mechanics_solvers.py`)",
                "--smoke" in sys.argv):
        main()
