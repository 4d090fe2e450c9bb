"""Benchmarks of the bar-and-hinge mechanics (run time next to what it buys).

    python benchmarks/bench_mechanics.py [--smoke]

All timings are best-of-N wall times (the 2-core machine is shared with other jobs).

1. N4B5 Miura sheet (10 x 10 and 20 x 20 cells, 1,323 and 5,043 DOF) folded by MGDCM
   from a 5 deg pre-fold: time per full Newton iteration (tangent assembly + one
   factorisation + two solves; MERLIN2 is timed side by side only by the optional
   benchmarks/peer_merlin2.py, never by a constant here), the split
   into assembly / factorisation / solve, and the factorisations compared on the
   path's last tangent (banded Cholesky, SuperLU with MMD(A^T+A)/COLAMD/NATURAL on
   the natural or a reverse Cuthill-McKee ordering).
2. One MGDCM folding path of the basic assembly (eta = 60 deg, 2 deg pre-fold, to
   theta = 70 deg): time per path against lam0 (the step size) and the max deviation
   from the rigid beta(theta), so speed is never bought with silent error.
3. The 181-point locked-stiffness sweep over eta.
4. Scaling: stacks of 1..7 layers of 10 x 10 cells (Stack.uniform, links on every panel
   of the even rows, staggered by gap parity) under the paper's folding set-up
   (folding.folding_setup: six constraints on three bottom-layer nodes, unit -x loads on
   the i = nx edges of the bottom and top layers, 1/100 follower perturbation) from a
   stress-free 5 deg pre-fold: a short MGDCM path (residual reported), time per Newton
   step (tangent assembly + factorisation + solves) against DOF and its log-log slope;
   the factorisations of the last tangent timed explicitly (SuperLU, banded Cholesky).

5. Layers (issue 12, item 5): eta* and K* of the locked assembly against the number of
   sheets (stiffness.layered_assembly: 2..7 sheets of 2 x 3 panels, eight links per gap,
   staggered v = 1/3, 2/3; the stiffness case's defaults, eta* on its 1 deg search grid),
   under the default reading and rigid sheets, with the log-log slope of K* against the
   number of link gaps; the paper's two sheets (v = 1/2) beside them.

The Newton corrector is the default; ``corrector="modified"`` (chord steps reusing the
factorisation, solvers.mgdcm) is timed next to it: total path time, iteration and
factorisation counts, and the largest difference of the path from the Newton one.

    python benchmarks/bench_mechanics.py --only sheet|basic|sweep|stack|layers [--smoke]
"""

from __future__ import annotations

import sys
import time

import numpy as np
import scipy.sparse.linalg as spla
from _record import best, load_average  # benchmarks/ is the script folder
from scipy.sparse.csgraph import reverse_cuthill_mckee

from origami_core import Link, MiuraCell
from origami_core.mechanics import mesh_sheet, mgdcm
from origami_core.mechanics.folding import fold_path, folding_setup, folding_supports
from origami_core.mechanics.linalg import factorize_data
from origami_core.mechanics.stiffness import eta_sweep
from origami_core.stack import Stack
from origami_core.threads import blas_threads

CELL = MiuraCell(0.04, 0.04, np.deg2rad(60))


def _sheet_setup(n_cells: int):
    m = mesh_sheet(CELL, 2 * n_cells, 2 * n_cells, theta=np.deg2rad(5.0))
    free, load_nodes = folding_supports(m)
    P = np.zeros((m.model.n_nodes, 3))
    P[load_nodes, 0] = -1.0
    return m, free, P.ravel()


def _path_line(res, ref=None) -> str:
    """Counts and times of an MGDCM path; with ``ref`` its largest difference from it."""
    st = res.stats
    n_it = int(res.iterations.sum()) + res.n_increments  # corrector iterations + predictors
    line = (f"{1e3 * res.wall_s:.1f} ms, {res.n_increments} increments, {n_it} iterations "
            f"(predictor + corrector), {st['tangents']} factorisations, {st['assemblies']} "
            f"tangent assemblies, {st['forces']} force-only evaluations, "
            f"{st['rejected']} chord steps undone; {1e3 * res.wall_s / n_it:.2f} ms per "
            f"iteration, {1e3 * res.wall_s / st['tangents']:.2f} ms per factorisation")
    if ref is not None:
        k = min(res.lam.size, ref.lam.size)  # increments both paths have
        u = np.abs(ref.x[k - 1] - ref.x[0]).max()
        dlam = np.abs(res.lam[:k] - ref.lam[:k]).max() / np.abs(ref.lam).max()
        line += (f"; vs Newton over {k - 1} increments: max |x - x_N| / max |u_N| = "
                 f"{np.abs(res.x[:k] - ref.x[:k]).max() / u:.1e}, max |lam - lam_N| / "
                 f"max |lam_N| = {dlam:.1e}")
        if res.lam.size != ref.lam.size:
            line += f" (paths of {res.n_increments} and {ref.n_increments} increments)"
    return line


def sheet_fold(n_cells: int, n_steps: int, reps: int) -> None:
    m, free, P = _sheet_setup(n_cells)
    paths = {}
    for corr in ("newton", "modified"):
        runs = [mgdcm(m.model, free, lambda x, dx: P, n_steps=n_steps, lam0=0.005, tol=1e-6,
                      on_failure="stop", corrector=corr) for _ in range(reps)]
        paths[corr] = min(runs, key=lambda r: r.wall_s)
    res = paths["newton"]
    st = res.stats
    per_it = res.wall_s / st["tangents"]
    th = m.fold_angle(res.x[-1])
    print(f"N4B5 {n_cells}x{n_cells} cells, {m.model.n_dof} DOF: {res.n_increments} increments, "
          f"{st['tangents']} Newton iterations ({st['cholesky']} positive definite), "
          f"theta 5 -> {np.rad2deg(th):.1f} deg, {res.message}")
    print(f"   per Newton iteration (path wall / iterations, best of {reps}): "
          f"{1e3 * per_it:.2f} ms; "
          f"assembly {1e3 * st['t_assembly_s'] / st['assemblies']:.2f} ms, factorisation "
          f"{1e3 * st['t_factor_s'] / st['tangents']:.2f} ms ({st['method']}), 2 solves "
          f"{1e3 * st['t_solve_s'] / st['tangents']:.2f} ms")
    print(f"   path, Newton corrector:   {_path_line(res)}")
    print(f"   path, modified corrector: {_path_line(paths['modified'], res)}")
    # the factorisations on the path's last tangent, isolated (best of 5)
    f, data, asm = m.model.force_and_tangent_data(res.x[-1], free)
    K = asm.csc(data)
    ta = best(lambda: m.model.force_and_tangent_data(res.x[-1], free))
    rows = [("assembly (force + tangent data)", ta)]
    rows.append((f"banded Cholesky (kd = {asm._layouts.kd})",
                 best(lambda: factorize_data(asm, data, method="banded", reuse_buffer=True))))
    rcm = reverse_cuthill_mckee(K, symmetric_mode=True)
    Kr = K[rcm][:, rcm].tocsc()
    with blas_threads(1):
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
        # the same path with both correctors through mgdcm directly (fold_path's tol)
        m = s.mesh
        kw = dict(n_steps=600, lam0=lam0, tol=1e-8, on_failure="stop",
                  stop=lambda x, lam, m=m: m.fold_angle(x) >= np.deg2rad(70.0))
        paths = {c: min((mgdcm(m.model, s.free, s.load, corrector=c, **kw)
                         for _ in range(reps)), key=lambda r: r.wall_s)
                 for c in ("newton", "modified")}
        print(f"   Newton corrector:   {_path_line(paths['newton'])}")
        print(f"   modified corrector: {_path_line(paths['modified'], paths['newton'])}")


def sweep(n_eta: int, reps: int) -> None:
    eta = np.linspace(0, np.pi, n_eta)
    t = best(lambda: eta_sweep(CELL, eta, np.deg2rad(45.0), 0.02), reps)
    C = eta_sweep(CELL, eta, np.deg2rad(45.0), 0.02)
    print(f"locked stiffness sweep: {n_eta} eta points in {t:.2f} s "
          f"({1e3 * t / n_eta:.1f} ms per mesh + factorisation + 3 solves); "
          f"K_x(0..180) range {1 / C[:, 0, 0].max():.3g}..{1 / C[:, 0, 0].min():.3g} N/m")


def stack_scaling(layers: tuple[int, ...], n_cells: int, n_inc: int,
                  explicit_max_flops: float = 1.5e11, modified: bool = True) -> None:
    """Time per Newton step of stacks of ``layers`` layers of n_cells x n_cells cells."""
    link = Link(np.deg2rad(60), 0.02)
    dof, step, factor, superlu = [], [], [], []
    for nl in layers:
        t0 = time.perf_counter()
        s = folding_setup(Stack.uniform(CELL, link, nl, 2 * n_cells, 2 * n_cells),
                          theta0=np.deg2rad(5.0))
        M = s.mesh.model
        t_mesh = time.perf_counter() - t0
        _, data, asm = M.force_and_tangent_data(M.X0, s.free)
        factorize_data(asm, data, reuse_buffer="predictor")  # settles "auto" (may time both)
        lay = asm._layouts
        probe = (", probe " + ", ".join(f"{k} {v:.3f} s" for k, v in lay.probe_s.items())
                 if lay.probe_s else "")
        res = mgdcm(M, s.free, s.load, n_steps=n_inc, lam0=0.005, tol=1e-6, on_failure="stop")
        st = res.stats
        nt = st["tangents"]
        ta, tf, ts = (st["t_assembly_s"] / st["assemblies"], st["t_factor_s"] / nt,
                      st["t_solve_s"] / nt)
        dof.append(M.n_dof)
        step.append(ta + tf + ts)
        factor.append(tf)
        print(f"{nl} layer(s) of {n_cells}x{n_cells} cells: {M.n_dof} DOF, "
              f"{M.hinges.shape[0]} hinges, {asm.nnz} upper nonzeros, mesh {t_mesh:.2f} s; "
              f"auto = {st['method']} (kd = {lay.kd}, n kd^2 = {lay.n * lay.kd**2:.1e}{probe}); "
              f"{res.message}, corrector iterations {res.iterations[1:].tolist()}, "
              f"residuals {', '.join(f'{r:.1e}' for r in res.residuals[1:])}, theta "
              f"{np.rad2deg(s.mesh.fold_angle(res.x[-1])):.3f} deg", flush=True)
        print(f"   per Newton step {ta + tf + ts:.4f} s = assembly {ta:.4f} + factorisation "
              f"{tf:.4f} + solves {ts:.4f} (path {res.wall_s:.2f} s, {nt} factorisations)",
              flush=True)
        _, data, asm = M.force_and_tangent_data(res.x[-1], s.free)
        row = []
        for meth in ("superlu", "banded"):
            if meth == "banded" and lay.n * lay.kd**2 > explicit_max_flops:
                row.append(f"banded skipped (n kd^2 = {lay.n * lay.kd**2:.1e})")
                continue
            t = best(lambda meth=meth, asm=asm, data=data: factorize_data(
                asm, data, method=meth, reuse_buffer="bench"), 1)
            fac = factorize_data(asm, data, method=meth)
            row.append(f"{fac.method} {t:.4f} s")
            if meth == "superlu":
                superlu.append(t)
        print("   last tangent: " + "; ".join(row), flush=True)
        if modified:
            rm = mgdcm(M, s.free, s.load, n_steps=n_inc, lam0=0.005, tol=1e-6,
                       on_failure="stop", corrector="modified")
            print(f"   path, Newton corrector:   {_path_line(res)}")
            print(f"   path, modified corrector: {_path_line(rm, res)}", flush=True)
    if len(dof) > 1:
        ld = np.log(dof)
        print(f"growth exponents over {dof[0]}..{dof[-1]} DOF (log-log slope): "
              f"Newton step {np.polyfit(ld, np.log(step), 1)[0]:.2f}, factorisation (auto) "
              f"{np.polyfit(ld, np.log(factor), 1)[0]:.2f}, SuperLU "
              f"{np.polyfit(ld, np.log(superlu), 1)[0]:.2f}")
        if len(dof) > 3:
            k = len(dof) // 2
            print(f"   SuperLU slope over the upper half ({dof[k]}..{dof[-1]} DOF): "
                  f"{np.polyfit(ld[k:], np.log(superlu[k:]), 1)[0]:.2f}")


def layers(n_layers: tuple[int, ...], step_deg: float) -> None:
    """eta* and K* of the locked layered assembly against the number of sheets."""
    from origami_core.cases import parse_params
    from origami_core.mechanics.pipelines import StiffnessParams
    from origami_core.mechanics.stiffness import EtaStarSearch, locked_mesh

    p = parse_params(StiffnessParams, {})
    search = EtaStarSearch(p, np.deg2rad(step_deg))
    print(f"locked layered assembly (stiffness case defaults: theta {np.rad2deg(p.theta):g} "
          f"deg, supports {p.supports}, locks {p.locks}), eta* on a {step_deg:g} deg grid")
    for reading, over in (("paper", {}), ("rigid_sheets", {"sheets": "rigid"})):
        gaps, ks = [], []
        # the paper's two sheets (v = 1/2, not in the fit), then the staggered series (two
        # sheets at v = 1/3 as the first gap of every taller stack)
        rows = [(2, {}, "2 (the paper's v = 1/2, not fitted)", False)] + [
            (n, {"v": 1 / 3} if n == 2 else {}, f"{n}" + (" (v = 1/3)" if n == 2 else ""), True)
            for n in n_layers]
        for n, extra, label, fit in rows:
            t0 = time.perf_counter()
            e, k = search.star(n_layers=n, **over, **extra)
            dof = locked_mesh(search.cell, Link(1.0, p.d, p.w, p.t), p.theta, n_layers=n,
                              **over, **extra).counts["dof"]
            print(f"   {reading:12s} sheets {label:34s} {dof:4d} DOF: eta* {np.rad2deg(e):6.2f} "
                  f"deg, K* {k:9.4g} N/m ({time.perf_counter() - t0:.1f} s, load {load_average()})",
                  flush=True)
            if fit and np.isfinite(k):
                gaps.append(n - 1)
                ks.append(k)
        if len(gaps) > 1:
            slope = np.polyfit(np.log(gaps), np.log(ks), 1)[0]
            print(f"   {reading}: K* ~ (sheets - 1)^{slope:.2f} over {gaps[0] + 1}.."
                  f"{gaps[-1] + 1} sheets", flush=True)


def main() -> None:
    smoke = "--smoke" in sys.argv
    only = sys.argv[sys.argv.index("--only") + 1] if "--only" in sys.argv else None

    def want(part: str) -> bool:
        return only in (None, part)

    if want("sheet"):
        sheet_fold(4 if smoke else 10, 5 if smoke else 50, 1 if smoke else 5)
        if not smoke:
            sheet_fold(20, 10, 2)
    if want("basic"):
        basic_path((0.2,) if smoke else (0.4, 0.2, 0.1, 0.07), 1 if smoke else 3)
    if want("sweep"):
        sweep(19 if smoke else 181, 1 if smoke else 3)
    if want("stack"):
        if smoke:
            stack_scaling((1, 2), 3, 1)
        else:
            stack_scaling((1, 2, 3, 4, 5, 6, 7), 10, 2)
            stack_scaling((1, 2, 3), 20, 1, modified=False)
    if want("layers"):
        layers((2, 3) if smoke else (2, 3, 4, 5, 6, 7), 10.0 if smoke else 1.0)


if __name__ == "__main__":
    from _record import record

    part = sys.argv[sys.argv.index("--only") + 1] if "--only" in sys.argv else None
    with record("mechanics" + (f"-{part}" if part else ""),
                "Mechanics (`benchmarks/bench_mechanics.py`)" + (f", part {part}" if part else ""),
                "--smoke" in sys.argv,
                note="MERLIN2 side by side: benchmarks/peer_merlin2.py (results/peer_merlin2.md)."):
        main()
