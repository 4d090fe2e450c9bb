"""Benchmark of the heat-shield solvers: run time against error.

1. The full trade grid (N = 2..20 designs x n = 0..100 links x every top-collapse sway
   state, plus all 63 sway states of the 7-layer design) with the coupled eps(T), k(T),
   contact model, solved by the batched Newton method, against
   a. the same solver called once per configuration (a per-point scalar solve), and
   b. SciPy's MINPACK hybrid method (scipy.optimize.root, per point, analytic Jacobian),
   on a random sample of configurations (their time is extrapolated to the grid; the
   sample's R is compared with the batched result).
2. Newton tolerance vs time vs error in R (reference: rtol = 1e-13).
3. Monte Carlo view factor of the real layer: rays vs time vs standard error.

Usage: ``python benchmarks/bench_thermal.py [--smoke]``; the full run rewrites
``benchmarks/results/thermal.md`` (set-up such as building the Stack states is
outside the timed parts).
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import time
from pathlib import Path

import numpy as np
import scipy.optimize as so

from thermal import AL1100, PowerLawEmissivity, solve_layers
from thermal.models import ThermalSetup, solve_states
from thermal.solver import _evaluate
from thermal.trade import TradeDesign, trade_states
from thermal.viewfactor import disc_view_factor


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def best_of(fn, repeat: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def configurations(states, n_values, setup):
    """Per-configuration solver arguments of (state, n) pairs (for the per-point baselines)."""
    for si, s in enumerate(states):
        for ni, n in enumerate(n_values):
            yield (si, ni), dict(
                n_layers=s.n_layers, T_hot=setup.T_hot, T_cold=setup.T_cold, area=s.area,
                link_length=s.link_length, link_width=s.link_width,
                link_thickness=s.link_thickness, links=int(n), emissivity=setup.emissivity,
                conductivity=setup.conductivity, contact=s.collapsed,
                h_contact=setup.h_contact, sigma=setup.sigma)


def scipy_point(kw) -> float:
    """R of one configuration by scipy.optimize.root (hybr) on the package's residual."""
    import thermal.solver as S

    captured = {}
    orig = S._newton

    def grab(T, g, *a, **k):  # the solver's own set-up of the arrays, then stop
        captured.update(T=T, g=g)
        raise StopIteration

    S._newton = grab
    try:
        solve_layers(**kw)
    except StopIteration:
        pass
    finally:
        S._newton = orig
    g, T0 = captured["g"], captured["T"]
    free = g.free_b[0]
    eps, k = kw["emissivity"], kw["conductivity"]

    def full(x):
        T = T0.copy()
        T[0, free] = x
        return T

    def fun(x):
        return _evaluate(full(x), g, eps, k, kw["sigma"], False)[0][0, free]

    def jac(x):
        _, (sub, diag, sup), _ = _evaluate(full(x), g, eps, k, kw["sigma"])
        J = np.diag(diag[0]) + np.diag(sub[0, 1:], -1) + np.diag(sup[0, :-1], 1)
        return J[np.ix_(free, free)]

    sol = so.root(fun, T0[0, free], jac=jac, method="hybr", tol=1e-13)
    T = full(sol.x)
    _, _, flux = _evaluate(T, g, eps, k, kw["sigma"], False)
    n_eff = T.shape[1]
    q_cold = flux["in_b"][0, n_eff - 2]
    return (kw["T_hot"] - kw["T_cold"]) / q_cold


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help="small sizes, results not written")
    args = ap.parse_args()
    smoke = args.smoke
    N_values = np.arange(2, 9 if smoke else 21)
    n_values = np.arange(0, 101, 10 if smoke else 1)
    n_sample = 20 if smoke else 300
    repeat = 1 if smoke else 5
    setup = ThermalSetup(emissivity=PowerLawEmissivity(0.05), conductivity=AL1100,
                         h_contact=100.0)
    lines = []

    def out(s=""):
        print(s)
        lines.append(s)

    topk, subsets = trade_states(TradeDesign(), N_values, 7)
    n_cfg = (len(topk) + len(subsets)) * len(n_values)

    def batched():
        return (solve_states(topk, setup, links=n_values),
                solve_states(subsets, setup, links=n_values))

    t_batch, (a, b) = best_of(batched, repeat)
    R_batch = {("topk",) + ij: a.R[ij] for ij in np.ndindex(a.R.shape)}
    R_batch.update({("sub",) + ij: b.R[ij] for ij in np.ndindex(b.R.shape)})

    rng = np.random.default_rng(0)
    pool = [("topk", c) for c in configurations(topk, n_values, setup)]
    pool += [("sub", c) for c in configurations(subsets, n_values, setup)]
    pick = rng.choice(len(pool), size=min(n_sample, len(pool)), replace=False)
    sample = [pool[i] for i in pick]
    t0 = time.perf_counter()
    R_point = [float(solve_layers(**kw).R) for _, (_, kw) in sample]
    t_point = (time.perf_counter() - t0) / len(sample)
    t0 = time.perf_counter()
    R_scipy = [scipy_point(kw) for _, (_, kw) in sample]
    t_scipy = (time.perf_counter() - t0) / len(sample)
    ref = np.array([R_batch[(grp,) + ij] for grp, (ij, _) in sample])
    err_point = np.max(np.abs(np.array(R_point) / ref - 1))
    err_scipy = np.max(np.abs(np.array(R_scipy) / ref - 1))

    out("## thermal: heat-shield trade grid (coupled eps(T), k(T), h_c = 100 W/m^2/K)")
    out("")
    out(f"Measured {datetime.date.today().isoformat()} on {cpu_name()}, "
        f"{os.cpu_count()} cores (shared with other jobs), "
        f"Python {platform.python_version()}, numpy {np.__version__}"
        + (" -- SMOKE sizes" if smoke else "") + ".")
    out(f"Grid: N = {N_values[0]}..{N_values[-1]} designs x n = {n_values[0]}..{n_values[-1]} "
        f"({len(n_values)} values) x top-collapse sway states ({len(topk)} states) + "
        f"{len(subsets)} sway states of the 7-layer design: {n_cfg} configurations. "
        f"Per-point times from {len(sample)} random configurations, extrapolated.")
    out("")
    out("| method | time for the grid [s] | per configuration [ms] | max rel. diff of R "
        "vs batched | speed-up of batched |")
    out("|---|---|---|---|---|")
    out(f"| batched Newton (best of {repeat}) | {t_batch:.3f} | {1e3 * t_batch / n_cfg:.4f} "
        f"| 0 (reference) | 1 |")
    out(f"| same solver, one call per point | {t_point * n_cfg:.1f} | {1e3 * t_point:.3f} | "
        f"{err_point:.1e} | {t_point * n_cfg / t_batch:.0f} |")
    out(f"| scipy.optimize.root (hybr) per point | {t_scipy * n_cfg:.1f} | "
        f"{1e3 * t_scipy:.3f} | {err_scipy:.1e} | {t_scipy * n_cfg / t_batch:.0f} |")
    out("")
    out(f"Newton iterations: max {max(a.iterations.max(), b.iterations.max())}, mean "
        f"{np.mean(np.concatenate([a.iterations.ravel(), b.iterations.ravel()])):.2f}; "
        f"rescue steps {int(a.rescue_steps.sum() + b.rescue_steps.sum())}; target < 1 s: "
        f"{'met' if t_batch < 1.0 else 'NOT met'}.")
    out("")

    # 2. tolerance vs time vs error
    out("### Newton tolerance vs time vs error (top-collapse grid)")
    out("")
    out("| rtol | time [s] | max Newton iterations | max rel. error of R vs rtol = 1e-13 |")
    out("|---|---|---|---|")
    R_ref = a.R
    for rtol in (1e-4, 1e-7, 1e-10, 1e-13):
        t, s = best_of(lambda rtol=rtol: solve_states(topk, setup, links=n_values, rtol=rtol),
                       repeat)
        out(f"| {rtol:.0e} | {t:.3f} | {int(s.iterations.max())} | "
            f"{np.max(np.abs(s.R / R_ref - 1)):.1e} |")
    out("")

    # 3. Monte Carlo view factor of the real (staircase-triangle) layer
    out("### Monte Carlo view factor of one layer (54 panels, gap d = 0.4 m)")
    out("")
    out("| rays | time [s] | F | standard error | abs(F - F_ref) |")
    out("|---|---|---|---|---|")
    layer = subsets[0]
    rays = (20_000, 80_000) if smoke else (20_000, 80_000, 320_000)
    ref_rays = 160_000 if smoke else 1_280_000
    F_ref, se_ref = layer.view_factor_mc(n_rays=ref_rays, seed=99)
    for r in rays:
        t, (F, se) = best_of(lambda r=r: layer.view_factor_mc(n_rays=r, seed=1), 1)
        out(f"| {r} | {t:.2f} | {F:.5f} | {se:.1e} | {abs(F - F_ref):.1e} |")
    out(f"\nReference: {ref_rays} rays, F = {F_ref:.5f} +- {se_ref:.1e}; closed forms: "
        f"equal-area disc {float(disc_view_factor(np.sqrt(layer.area / np.pi), 0.4)):.5f}, "
        f"rim expansion 1 - P d / 2A = {1 - layer.perimeter * 0.4 / (2 * layer.area):.5f}.")
    if not smoke:
        path = Path(__file__).parent / "results" / "thermal.md"
        path.parent.mkdir(exist_ok=True)
        path.write_text("\n".join(lines) + "\n")
        print(f"\nwrote {path}")


if __name__ == "__main__":
    main()
