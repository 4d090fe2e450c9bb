"""Acoustics benchmarks: error against wall time for the Helmholtz FEM, solver settings,
scene timings and the frequency sweep (against one full solve and independent direct solves).

    python benchmarks/bench_acoustics.py            # full tables (a few minutes)
    python benchmarks/bench_acoustics.py --smoke    # seconds: two mesh sizes, small matrices

Every time is printed next to the error it buys.  Set-up (imports, the analytic
reference) is outside the timed parts; "wall" is mesh + assembly + factorisation
+ solve of one frequency.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
import warnings

import numpy as np


def cylinder_table(ppws, smoke=False):
    from acoustics.analytic import rigid_cylinder_scattered
    from acoustics.constants import wavenumber
    from acoustics.metrics import l2_error
    from acoustics.scenes import rigid_cylinder
    from acoustics.solve import HelmholtzSystem, SolverOptions, mesh_for

    f, a = 300.0, 0.5
    k = wavenumber(f)
    scene = rigid_cylinder(a)

    def exact(x, y):
        return rigid_cylinder_scattered(x, y, k, a)

    print("\n## Rigid cylinder, k a = %.2f, 300 Hz: relative L2 error of p_scattered (physical "
          "domain) vs wall time" % (k * a))
    print("| variant | ppw | DOF | error | order | wall [s] |")
    print("|---|---|---|---|---|---|")
    variants = [("P1 straight, PML", dict(order=1, curved=False)),
                ("P2 straight, PML", dict(order=2, curved=False)),
                ("P2 curved, PML (default)", dict(order=2, curved=True)),
                ("P2 curved, first-order ABC", dict(order=2, curved=True, boundary="abc"))]
    rows = {}
    for name, kw in variants:
        prev = None
        for ppw in ppws:
            o = SolverOptions(ppw=ppw, **kw)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                t0 = time.perf_counter()
                system = HelmholtzSystem(mesh_for(scene, f, o), o, k)
                sol = system.solve(k)
                wall = time.perf_counter() - t0
            err = l2_error(system, sol.u[:, 0], exact)
            order = "" if prev is None else f"{np.log(prev[1] / err) / np.log(ppw / prev[0]):.2f}"
            print(f"| {name} | {ppw:g} | {system.ndof} | {err:.3e} | {order} | {wall:.3f} |")
            prev = (ppw, err)
            rows[(name, ppw)] = (err, wall)
    return rows


def solver_table(smoke=False):
    from scipy.sparse.linalg import splu

    from acoustics.constants import wavenumber
    from acoustics.scenes import rigid_cylinder
    from acoustics.solve import HelmholtzSystem, SolverOptions, mesh_for
    from origami_core.threads import single_threaded_blas

    f = 300.0
    k = wavenumber(f)
    print("\n## SuperLU settings on the cylinder matrix (P2 curved + PML)")
    print("| ppw | DOF | permc_spec | SymmetricMode, diag_pivot_thresh | BLAS threads | "
          "factor [s] | nnz(L+U) |")
    print("|---|---|---|---|---|---|---|")
    for ppw in ([10] if smoke else [10, 20]):
        o = SolverOptions(ppw=ppw)
        system = HelmholtzSystem(mesh_for(rigid_cylinder(0.5), f, o), o, k)
        A = system.matrix(k)
        cases = [("MMD_AT_PLUS_A", True, 0.1, 1), ("MMD_AT_PLUS_A", True, 0.1, 0),
                 ("COLAMD", True, 0.1, 1), ("COLAMD", False, 1.0, 1),
                 ("MMD_ATA", False, 1.0, 1)]
        if ppw == 10:  # SuperLU's default pivoting: 60 s at 19k DOF, only tried on the small one
            cases.append(("MMD_AT_PLUS_A", False, 1.0, 1))
        for spec, sym, thr, single in cases:
            opts = dict(permc_spec=spec, diag_pivot_thresh=thr, options=dict(SymmetricMode=sym))
            best = np.inf
            for _ in range(1 if smoke else 3):
                t0 = time.perf_counter()
                if single:
                    with single_threaded_blas():
                        lu = splu(A, **opts)
                else:
                    lu = splu(A, **opts)
                best = min(best, time.perf_counter() - t0)
            print(f"| {ppw} | {A.shape[0]} | {spec} | {sym}, {thr} | "
                  f"{'1' if single else 'default'} | {best:.3f} | {lu.L.nnz + lu.U.nnz} |")


def scene_table(smoke=False):
    from acoustics.cloak import SceneLayout, cloak_scene, derive_design, object_scene
    from acoustics.constants import wavenumber
    from acoustics.metrics import cloak_metric, observation_points
    from acoustics.sampling import probe_matrix
    from acoustics.solve import HelmholtzSystem, SolverOptions, mesh_for

    f = 300.0
    k = wavenumber(f)
    design = derive_design()
    lay = SceneLayout()
    print("\n## Cloak scenes at 300 Hz (ppw 10, h_plate 2.5 cm)")
    print("| scene | DOF | mesh [s] | assembly [s] | factor+solve [s] | total [s] | s | "
          "LU memory [MB] |")
    print("|---|---|---|---|---|---|---|---|")
    models = ["ideal", "homogenised", "impedance"] if smoke else \
        ["ideal", "homogenised", "impedance", "impedance_slit", "rigid", "literal_slit"]
    for name in ["object"] + models:
        scene = object_scene(design, lay) if name == "object" else cloak_scene(design, lay, name)
        o = SolverOptions(ppw=10, h_plate=0.008 if name == "literal_slit" else 0.025)
        t0 = time.perf_counter()
        sm = mesh_for(scene, f, o)
        t1 = time.perf_counter()
        system = HelmholtzSystem(sm, o, k)
        t2 = time.perf_counter()
        sol = system.solve(k)
        t3 = time.perf_counter()
        x, y = observation_points(scene.observation, 0.05)
        P, _ = probe_matrix(system, x, y)
        s = cloak_metric(P @ sol.u[:, 0], scene.background(x, y, k) - scene.incident(x, y, k))
        print(f"| {name} | {system.ndof} | {t1 - t0:.2f} | {t2 - t1:.2f} | {t3 - t2:.2f} | "
              f"{t3 - t0:.2f} | {s:.4f} | {sol.stats['lu_memory_bytes'] / 1e6:.0f} |")
    _ = object_scene


def _peak_rss_increase(fn) -> float:
    """Peak resident memory [MB] of ``fn()`` above the resident memory before it (Linux:
    the high-water mark is reset through /proc/self/clear_refs; SuperLU's memory counts)."""
    def status(key):
        with open("/proc/self/status") as f:
            return next(int(ln.split()[1]) for ln in f if ln.startswith(key)) / 1024
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
    except OSError:
        return float("nan")
    before = status("VmRSS")
    fn()
    return status("VmHWM") - before


def _best(fn, n):
    """Smallest wall time of ``n`` calls (the machine is shared) and the last result."""
    best, out = np.inf, None
    for _ in range(n):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def sweep_table(smoke=False, order=2, ppw=10.0, h_plate=0.025, angles=(1, 2, 3, 4, 7)):
    """The 21-frequency sweep of the impedance cloak against one full single-frequency solve.

    "one solve": mesh (for 400 Hz, the sweep's mesh), assembly, observation
    matrix, load, factorisation, solve and the metric s at 300 Hz, 45 deg.
    "sweep": the same set-up once, then all frequencies (and angles) and their s.
    Both best of N.  The sweep's s is compared with independent solves
    (``HelmholtzSystem.solve``: own factorisation and load at every frequency).
    """
    from acoustics.cloak import SceneLayout, cloak_scene, derive_design
    from acoustics.constants import wavenumber
    from acoustics.fields import GaussianBeam, WithImage, sample_fields
    from acoustics.metrics import cloak_metric, observation_points
    from acoustics.sampling import probe_matrix
    from acoustics.solve import HelmholtzSystem, SolverOptions, mesh_for
    from acoustics.sweep import sweep

    n_rep = 1 if smoke else 3
    nf = 5 if smoke else 21
    fs = np.linspace(200.0, 400.0, nf)
    ks = wavenumber(fs)
    design = derive_design()
    scene = cloak_scene(design, SceneLayout(), "impedance")
    o = SolverOptions(ppw=ppw, h_plate=h_plate, order=order)
    k0 = wavenumber(300.0)

    def setup():
        system = HelmholtzSystem(mesh_for(scene, 400.0, o), o, wavenumber(200.0))
        x, y = observation_points(scene.observation, 0.05)
        P, _ = probe_matrix(system, x, y)
        return system, x, y, P

    def one_solve(bgs):
        system, x, y, P = setup()
        sol = system.solve(k0, bgs)
        return [cloak_metric(P @ sol.u[:, j], bg(x, y, k0) - bg.field(x, y, k0))
                for j, bg in enumerate(bgs)]

    def metric(values, x, y, bgs):
        refl = sample_fields(x, -y, ks, [bg.field for bg in bgs])[0]
        return np.array([[cloak_metric(values[i, j], refl[i, :, j]) for j in range(len(bgs))]
                         for i in range(nf)])

    t_setup, (system, x, y, P) = _best(setup, n_rep)
    beam45 = [WithImage(GaussianBeam(np.pi / 4, 1.5))]
    t_one, _ = _best(lambda: one_solve(beam45), n_rep)
    print(f"\n## Frequency sweep, impedance cloak, {nf} frequencies 200..400 Hz (mesh for 400 Hz, "
          f"P{order}, ppw {ppw:g}, h_plate {h_plate:g} m, {system.ndof} DOF)")
    print(f"set-up (mesh + assembly + observation matrix) {t_setup:.2f} s; one full 300 Hz "
          f"solve, 45 deg, same mesh: {t_one:.2f} s (best of {n_rep})")
    print("\n| angles | method | workers | one solve, same angles [s] | sweep [s] | sweep / one "
          "solve (1 angle) | sweep / one solve (same angles) | factorisations | iterations "
          "(total, max) | basis | max residual | max rel. diff. of s vs direct solves | "
          "max rel. field diff. | peak memory of the sweep [MB] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    per_freq = {}
    for n_ang in ((1, 7) if smoke else angles):
        angles = np.deg2rad(np.linspace(30, 60, n_ang)) if n_ang > 1 else [np.pi / 4]
        bgs = [WithImage(GaussianBeam(a, 1.5)) for a in angles]
        t_one_n = t_one if n_ang == 1 else _best(lambda b=bgs: one_solve(b), n_rep)[0]
        # independent reference: a full factorisation and load per frequency
        ref = np.array([P @ system.solve(k, bgs).u for k in ks]).transpose(0, 2, 1)
        s_ref = metric(ref, x, y, bgs)
        runs = [("recycled", 1), ("direct", 1), ("recycled", 2), ("direct", 2)]
        if smoke and n_ang > 1:
            runs = [("direct", 1)]
        for method, workers in runs:
            t_sw, (r, s_sw) = _best(lambda b=bgs, m=method, w=workers: (
                (rr := sweep(system, ks, b, P, method=m, rtol=1e-6, workers=w)),
                metric(rr.values, x, y, b)), n_rep)
            total = t_setup + t_sw
            peak = _peak_rss_increase(lambda b=bgs, m=method, w=workers: sweep(
                system, ks, b, P, method=m, rtol=1e-6, workers=w))
            ds = np.abs(s_sw / s_ref - 1).max()
            df = (np.linalg.norm(r.values - ref, axis=2) / np.linalg.norm(ref, axis=2)).max()
            print(f"| {n_ang} | {method} | {workers} | {t_one_n:.2f} | {total:.2f} | "
                  f"{total / t_one:.2f} | "
                  f"{total / t_one_n:.2f} | {r.n_factorisations} | {r.iterations.sum()}, "
                  f"{r.iterations.max()} | {r.basis_size} | {r.residual.max():.1e} | {ds:.1e} | "
                  f"{df:.1e} | {peak:.0f} |")
            if method == "recycled" and workers == 1:
                per_freq[n_ang] = r
    for n_ang, r in per_freq.items():
        print(f"\nrecycled, {n_ang} angle(s): anchors at {np.round(fs[r.anchors]).tolist()} Hz; "
              f"rhs {r.rhs_time:.2f} s, factorisations {r.factor_time:.2f} s, LU solves "
              f"{r.solve_time:.2f} s ({r.stats['preconditioner_solves']} preconditioner "
              f"columns), projection {r.projection_time:.2f} s (of which residuals "
              f"{r.stats['residual_time']:.2f} s), {r.stats['rounds']} rounds, basis "
              f"{r.basis_size} vectors ({r.stats['basis_bytes'] / 1e6:.0f} MB)")
        print("| f [Hz] | " + " | ".join(f"{f:.0f}" for f in fs) + " |")
        print("|---" * (nf + 1) + "|")
        print("| iterations (max over angles) | "
              + " | ".join(str(int(i)) for i in r.iterations.max(axis=1)) + " |")
        print("| relative residual (max) | "
              + " | ".join(f"{v:.0e}" for v in r.residual.max(axis=1)) + " |")


def kwave_table(smoke=False):
    from acoustics import kwave_check

    if not kwave_check.available():
        print("\n## k-Wave: k-wave-python not installed (extra 'kwave'): skipped")
        return
    print("\n## k-Wave (Python backend) vs FEM: rigid cylinder (density ratio 100), same "
          "line-source incident field in both")
    print("| ppw | grid | steps | scattered-field difference | incident difference | "
          "k-Wave wall [s] |")
    print("|---|---|---|---|---|---|")
    for ppw in ([8] if smoke else [6, 8, 12, 16, 24]):
        r = kwave_check.cylinder_check(ppw=ppw)
        print(f"| {ppw} | {r['grid']} | {r['Nt']} | {r['error']:.3f} | "
              f"{r['incident_error']:.4f} | {r['kwave_s']:.1f} |")
    print("\n## k-Wave vs FEM: object scene (triangle on a dense ground), beam from a source row")
    print("| ppw | grid | steps | s_object k-Wave | s_object FEM | field difference | "
          "ground-reflection difference | k-Wave wall [s] |")
    print("|---|---|---|---|---|---|---|---|")
    for ppw in ([6] if smoke else [6, 8, 12]):
        r = kwave_check.object_check(ppw=ppw)
        print(f"| {ppw} | {r['grid']} | {r['Nt']} | {r['s_object_kwave']:.4f} | "
              f"{r['s_object_fem']:.4f} | {r['field_difference']:.3f} | "
              f"{r['reflection_difference']:.3f} | {r['kwave_s']:.1f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help="seconds-long subset")
    ap.add_argument("--only", choices=("cylinder", "solver", "scenes", "sweep", "kwave"),
                    help="run one table (the k-Wave one needs the 'kwave' extra)")
    ap.add_argument("--order", type=int, default=2, help="element degree of the sweep table")
    ap.add_argument("--ppw", type=float, default=10.0, help="ppw of the sweep table")
    ap.add_argument("--h-plate", type=float, default=0.025, help="h_plate of the sweep table [m]")
    ap.add_argument("--angles", type=int, nargs="+", default=[1, 2, 3, 4, 7],
                    help="numbers of incidence angles in the sweep table")
    args = ap.parse_args()
    ppws = [8, 10] if args.smoke else [5, 8, 10, 14, 20, 28]
    if args.only in (None, "cylinder"):
        cylinder_table(ppws, args.smoke)
    if args.only in (None, "solver"):
        solver_table(args.smoke)
    if args.only in (None, "scenes"):
        scene_table(args.smoke)
    if args.only in (None, "sweep"):
        sweep_table(args.smoke, args.order, args.ppw, args.h_plate, tuple(args.angles))
    if args.only in (None, "kwave"):
        kwave_table(args.smoke)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\npeak resident memory of this process: {peak:.0f} MB")


if __name__ == "__main__":
    from _record import record

    _part = sys.argv[sys.argv.index("--only") + 1] if "--only" in sys.argv else None
    if _part == "sweep" and "--order" in sys.argv:  # a sweep at another order: its own file
        _part += "-p" + sys.argv[sys.argv.index("--order") + 1]
    with record("acoustics" + (f"-{_part}" if _part else ""),
                "Acoustics (`benchmarks/bench_acoustics.py`)"
                + (f", table {_part}" if _part else ""),
                "--smoke" in sys.argv):
        main()
