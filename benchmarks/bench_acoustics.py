"""Acoustics benchmarks: error against wall time for the Helmholtz FEM, solver settings,
scene timings and the frequency sweep.

    python benchmarks/bench_acoustics.py            # full tables (a few minutes)
    python benchmarks/bench_acoustics.py --smoke    # seconds: two mesh sizes, small matrices

Every time is printed next to the error it buys.  Set-up (imports, the analytic
reference) is outside the timed parts; "wall" is mesh + assembly + factorisation
+ solve of one frequency.
"""

from __future__ import annotations

import argparse
import resource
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
    from acoustics.fields import GaussianBeam, WithImage
    from acoustics.metrics import cloak_metric, observation_points
    from acoustics.sampling import probe_matrix
    from acoustics.solve import HelmholtzSystem, SolverOptions, mesh_for
    from acoustics.sweep import sweep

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
    # frequency sweep: 21 frequencies, one incidence angle, one assembly
    nf = 5 if smoke else 21
    print(f"\n## Frequency sweep, impedance cloak, {nf} frequencies 200..400 Hz, 45 deg")
    fs = np.linspace(200, 400, nf)
    scene = cloak_scene(design, lay, "impedance")
    o = SolverOptions(ppw=10, h_plate=0.025)
    for n_angles in (1, 7):
        angles = np.deg2rad(np.linspace(30, 60, n_angles)) if n_angles > 1 else [np.pi / 4]
        t0 = time.perf_counter()
        sm = mesh_for(scene, 400.0, o)
        system = HelmholtzSystem(sm, o, wavenumber(200.0))
        x, y = observation_points(scene.observation, 0.05)
        P, _ = probe_matrix(system, x, y)
        setup = time.perf_counter() - t0
        r = sweep(system, wavenumber(fs), lambda k, a=angles: [WithImage(GaussianBeam(t, 1.5))
                                                               for t in a], P)
        t0 = time.perf_counter()
        sm1 = mesh_for(scene, 300.0, o)
        HelmholtzSystem(sm1, o, k).solve(k)
        one = time.perf_counter() - t0
        print(f"angles {n_angles}: setup {setup:.2f} s (DOF {system.ndof}), sweep {r.wall_time:.2f}"
              f" s (rhs {r.rhs_time:.2f}, factor+solve {r.factor_time:.2f}), one 300 Hz solve "
              f"{one:.2f} s: sweep / one solve = {(setup + r.wall_time) / one:.1f}; max residual "
              f"{r.residual.max():.1e}")
    _ = object_scene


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
    ap.add_argument("--only", choices=("cylinder", "solver", "scenes", "kwave"),
                    help="run one table (the k-Wave one needs the 'kwave' extra)")
    args = ap.parse_args()
    ppws = [8, 10] if args.smoke else [5, 8, 10, 14, 20, 28]
    if args.only in (None, "cylinder"):
        cylinder_table(ppws, args.smoke)
    if args.only in (None, "solver"):
        solver_table(args.smoke)
    if args.only in (None, "scenes"):
        scene_table(args.smoke)
    if args.only in (None, "kwave"):
        kwave_table(args.smoke)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\npeak resident memory of this process: {peak:.0f} MB")


if __name__ == "__main__":
    main()
