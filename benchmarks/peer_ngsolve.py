"""NGSolve peer of the rigid-cylinder benchmark (benchmark-only: run it with the python of a
separate virtual environment, never a dependency of the package)::

    python -m venv /work/ngvenv && /work/ngvenv/bin/pip install ngsolve numpy scipy
    /work/ngvenv/bin/python benchmarks/peer_ngsolve.py [--orders 1 2 3 4 5 6] [--json]

The problem of ``benchmarks/bench_acoustics_order.py``: sound-hard cylinder of radius
0.5 m at the origin, unit plane wave ``exp(i k x)`` at 300 Hz (c0 = 343 m/s, k a = 2.75),
scattered-field formulation, physical box [-1.25, 1.25]^2, the project's Cartesian PML
(thickness L = lambda / 2, stretch ``s = 1 + i beta0 (xi / L)^2``,
``beta0 = 3 ln(1e6) / (2 k L)``; the frame cut into eight rectangles so that no element
straddles a corner layer's inner edge, as the project's P3/P4 meshes), natural boundary on
the outer edge.  H1 elements of degree p on a netgen mesh of size ``maxh = lambda / ppw``,
curved to degree p (``mesh.Curve(p)``), static condensation of the element bubbles,
sparse Cholesky (LDL^T of the complex-symmetric matrix), one thread (no TaskManager: the
project's solve is single-threaded too).  Error: relative L2 norm of the scattered field
over the physical box, with a degree ``2 p + 6`` rule on every element, against the
Bessel/Hankel series (the same series as ``acoustics.analytic.rigid_cylinder_scattered``;
repeated here because this environment does not have the package; the driver compares
the two at sample points).

Each line printed is one JSON record with the time of each stage: mesh (netgen +
curving), assembly (space, forms, both assembled), solve (factorisation and
condensation), error (not counted in ``wall``).
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np
from scipy import special

C0 = 343.0
F = 300.0
A = 0.5
H = 1.25


def series(x, y, k, a):
    """Scattered field of the rigid cylinder in a unit plane wave exp(i k x) (exp(-i w t))."""
    r = np.hypot(x, y)
    phi = np.arctan2(y, x)
    ka = max(k * a, 1.0)
    n = np.arange(int(ka + 12.0 * ka ** (1 / 3) + 20))[:, None]
    eps = np.where(n == 0, 1.0, 2.0)
    coef = -eps * (1j ** n) * special.jvp(n, k * a) / special.h1vp(n, k * a)
    return (coef * special.hankel1(n, k * r.ravel()[None]) * np.cos(n * phi.ravel()[None])
            ).sum(axis=0).reshape(np.shape(x))


def solve(p: int, ppw: float) -> dict:
    import ngsolve as ng
    from netgen.occ import Circle, Glue, MoveTo, OCCGeometry

    k = 2 * math.pi * F / C0
    lam = C0 / F
    L = lam / 2
    beta0 = 3 * math.log(1e6) / (2 * k * L)
    t0 = time.perf_counter()
    air = MoveTo(-H, -H).Rectangle(2 * H, 2 * H).Face() - Circle((0, 0), A).Face()
    air.faces.name = "air"
    for e in air.edges:
        if math.hypot(e.center.x, e.center.y) < 1.5 * A:
            e.name = "cyl"
    frame = []
    cuts = [(-H - L, -H), (-H, H), (H, H + L)]
    for i, (xa, xb) in enumerate(cuts):
        for j, (ya, yb) in enumerate(cuts):
            if i == 1 and j == 1:
                continue
            f = MoveTo(xa, ya).Rectangle(xb - xa, yb - ya).Face()
            f.faces.name = "pml"
            frame.append(f)
    mesh = ng.Mesh(OCCGeometry(Glue([air] + frame), dim=2).GenerateMesh(maxh=lam / ppw))
    mesh.Curve(p)
    t1 = time.perf_counter()
    x, y = ng.x, ng.y
    xi = ng.IfPos(x - H, x - H, ng.IfPos(-H - x, -H - x, 0))
    eta = ng.IfPos(y - H, y - H, ng.IfPos(-H - y, -H - y, 0))
    sx = 1 + 1j * beta0 * (xi / L) ** 2
    sy = 1 + 1j * beta0 * (eta / L) ** 2
    fes = ng.H1(mesh, order=p, complex=True)
    u, v = fes.TnT()
    a = ng.BilinearForm(fes, symmetric=True, condense=True)
    a += (sy / sx * ng.grad(u)[0] * ng.grad(v)[0] + sx / sy * ng.grad(u)[1] * ng.grad(v)[1]
          - k * k * sx * sy * u * v) * ng.dx
    # du/dn = -d p_inc/dn on the cylinder, n = -(x, y) / r out of the fluid (written out:
    # netgen orients the normal of an inner boundary by its edge, here into the fluid)
    f = ng.LinearForm(fes)
    f += (1j * k * ng.exp(1j * k * x) * x / ng.sqrt(x * x + y * y)) * v * ng.ds(
        "cyl", bonus_intorder=2)
    a.Assemble()
    f.Assemble()
    t2 = time.perf_counter()
    gfu = ng.GridFunction(fes)
    inv = a.mat.Inverse(fes.FreeDofs(True), inverse="sparsecholesky")
    fv = f.vec.CreateVector()
    fv.data = f.vec
    fv.data += a.harmonic_extension_trans * fv
    gfu.vec.data = inv * fv
    gfu.vec.data += a.harmonic_extension * gfu.vec
    gfu.vec.data += a.inner_solve * fv
    t3 = time.perf_counter()
    ir = ng.IntegrationRule(ng.TRIG, 2 * p + 6)
    pts = mesh.MapToAllElements(ir, mesh.Materials("air"))
    J = ng.specialcf.JacobianMatrix(2)
    w = np.abs(np.asarray((J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0])(pts)).ravel())
    w = w * np.tile([q.weight for q in ir], w.size // len(ir))
    uh = np.asarray(gfu(pts)).ravel()
    ex = series(np.asarray(x(pts)).ravel(), np.asarray(y(pts)).ravel(), k, A)
    err = math.sqrt(np.sum(np.abs(uh - ex) ** 2 * w) / np.sum(np.abs(ex) ** 2 * w))
    return dict(code="ngsolve", order=p, ppw=ppw, ndof=fes.ndof,
                ndof_condensed=int(sum(fes.FreeDofs(True))), error=err, mesh_s=t1 - t0,
                assembly_s=t2 - t1, solve_s=t3 - t2, wall_s=t3 - t0)


#: mesh sizes (points per wavelength) tried per degree: from under-resolved to 1e-5
PPWS = {1: [10, 14, 20, 28], 2: [4, 5, 6, 8, 10, 12, 14, 17, 20],
        3: [2, 2.5, 3, 4, 5, 6, 8, 10], 4: [1.5, 2, 2.5, 3, 4, 5, 6],
        5: [1.25, 1.5, 2, 2.5, 3, 4], 6: [1, 1.25, 1.5, 2, 2.5, 3]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--orders", type=int, nargs="+", default=[1, 2, 3, 4, 5, 6])
    ap.add_argument("--repeat", type=int, default=3, help="best of N wall times")
    ap.add_argument("--quick", action="store_true", help="two sizes per degree")
    ap.add_argument("--series-check", action="store_true",
                    help="print the series at fixed points (the driver compares them)")
    args = ap.parse_args()
    if args.series_check:
        xs = np.array([0.6, -0.9, 1.2, 0.0])
        ys = np.array([0.1, 0.5, -1.1, 0.8])
        v = series(xs, ys, 2 * math.pi * F / C0, A)
        print(json.dumps(dict(series=[[float(z.real), float(z.imag)] for z in v])))
        return
    for p in args.orders:
        for ppw in (PPWS[p][:2] if args.quick else PPWS[p]):
            runs = [solve(p, ppw) for _ in range(args.repeat)]
            best = min(runs, key=lambda r: r["wall_s"])
            print(json.dumps(best), flush=True)


if __name__ == "__main__":
    main()
