"""Figures of the mechanics pipelines (matplotlib, Agg); one function per figure."""

from __future__ import annotations

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["stiffness_vs_eta_figure", "polar_stiffness_figure", "eta_star_gamma_figure",
           "sensitivity_figure", "folding_paths_figure", "load_displacement_figure"]


def stiffness_vs_eta_figure(ds, eta_star: float, K_star: float):
    """K_x, K_y, K_z versus eta (the paper's Fig. Stiffness(b), left)."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for k, c in (("K_x", "C0"), ("K_y", "C1"), ("K_z", "C2")):
        ax.semilogy(ds.eta, ds[k], c, label=k)
    ax.plot(np.rad2deg(eta_star), K_star, "ko", label=f"eta* = {np.rad2deg(eta_star):.1f} deg")
    if "reachable" in ds and not bool(ds.reachable.all()):
        out = ~ds.reachable.values  # past the self-locking angle: interpenetrating states
        ax.fill_between(ds.eta, 0, 1, where=out, color="0.85", transform=ax.get_xaxis_transform(),
                        label="theta past the locking angle")
    ax.set(xlabel="link orientation eta [deg]", ylabel="stiffness [N m$^{-1}$]",
           title=f"Locked basic assembly, theta = {ds.attrs.get('theta_deg', 0):.0f} deg")
    ax.legend()
    ax.grid(True, which="both", alpha=0.3)
    return fig


def polar_stiffness_figure(ds, eta_star: float):
    """Polar in-plane stiffness K_xy(phi) for several eta (Fig. Stiffness(b), right)."""
    fig = plt.figure(figsize=(5, 5))
    ax = fig.add_subplot(projection="polar")
    phi = np.deg2rad(ds.phi.values)
    for e in ds.eta_polar.values:
        lw = 2.5 if abs(e - np.rad2deg(eta_star)) < 1e-6 else 1.0
        ax.plot(phi, ds.K_xy.sel(eta_polar=e), lw=lw, label=f"eta = {e:.1f} deg")
    ax.set_title("K_xy [N m$^{-1}$] by in-plane load direction")
    ax.legend(loc="lower left", bbox_to_anchor=(0.9, -0.1), fontsize=8)
    return fig


def eta_star_gamma_figure(ds):
    """eta* and K* versus the sector angle gamma (Fig. Stiffness(c))."""
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(ds.gamma, ds.eta_star_gamma, "o-", label="eta*")
    ax.plot(ds.gamma, 2 * ds.gamma - 90, "k--", lw=0.8, label="2 gamma - 90 (flat-foldable edge)")
    ax.set(xlabel="sector angle gamma [deg]", ylabel="eta* [deg]", title="Isotropic design")
    ax2 = ax.twinx()
    ax2.semilogy(ds.gamma, ds.K_star_gamma, "s-", color="C3", label="K*")
    ax2.set_ylabel("K* [N m$^{-1}$]", color="C3")
    ax.legend(loc="upper left")
    return fig


def sensitivity_figure(ds, eta_paper: float, K_paper: float):
    """eta* and K* of every sensitivity run against the paper's point: each run a numbered
    marker, the numbers explained in a legend outside the axes."""
    fig, ax = plt.subplots(figsize=(10, 5.5), layout="constrained")
    runs = [str(r) for r in ds.run.values]
    k_run = 0
    groups: list[list] = []  # [eta, K, numbers]: runs within 1.5 deg and 6 % share a label
    for r, e, k in zip(runs, ds.sens_eta_star.values, ds.sens_K_star.values, strict=True):
        if np.isfinite(e) and np.isfinite(k):
            k_run += 1
            ax.semilogy(e, k, "o", color=f"C{k_run % 10}", label=f"{k_run}: {r}")
            near = next((g for g in groups if abs(g[0] - e) < 1.5
                         and abs(np.log(g[1] / k)) < 0.06), None)
            if near is None:
                groups.append([e, k, [k_run]])
            else:
                near[2].append(k_run)
    for e, k, numbers in groups:
        ax.annotate(",".join(map(str, numbers)), (e, k), fontsize=8, xytext=(3, 3),
                    textcoords="offset points")
    ax.semilogy(eta_paper, K_paper, "k*", ms=14, label="paper (eta*, K*)", zorder=5)
    ax.set(xlabel="eta* [deg]", ylabel="K* [N m$^{-1}$]")
    ax.set_title("Sensitivity of eta*, K* to open modelling choices (cf. paper Fig. "
                 "Stiffness; beyond the paper)", fontsize=10)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              ncol=2 if k_run > 16 else 1)
    ax.grid(True, which="both", alpha=0.3)
    return fig


# path colours: the default cycle without its grey (C7), which marks flagged paths
_COLORS = [f"C{i}" for i in range(10) if i != 7]


def _color(n: int, flag: str) -> str:
    return "0.6" if flag else _COLORS[n % len(_COLORS)]


def _flag(ds, path) -> str:
    """' (not converged)' / ' (left branch)' for a flagged path (drawn grey, dashed)."""
    out = []
    if "converged" in ds and not bool(ds["converged"].sel(path=path)):
        out.append("not converged")
    if "left_branch" in ds and bool(ds["left_branch"].sel(path=path)):
        out.append("left branch")
    return f" ({', '.join(out)})" if out else ""


def _paths(ds):
    """The paths to draw: those of the default reading (the readings table is in the
    summary; their paths stay in result.nc)."""
    if "reading" not in ds.coords:
        return list(ds.path.values)
    return [p for p in ds.path.values if str(ds.reading.sel(path=p).values) == "paper"]


def folding_paths_figure(ds):
    """Elastic beta(theta) against the rigid path (Fig. FoldingPaths (i)); every curve in
    the legend (outside the axes), the path names explained below it."""
    fig, ax = plt.subplots(figsize=(9, 4.8), layout="constrained")
    rigid_drawn = set()  # the rigid path depends on eta only: one dotted curve per eta
    for n, path in enumerate(_paths(ds)):
        th, b, br = (ds[v].sel(path=path) for v in ("theta", "beta", "beta_rigid"))
        flag = _flag(ds, path)
        ax.plot(th, b, "--" if flag else "-", color=_color(n, flag),
                label=f"{path} elastic{flag}")
        eta = str(path).split(",")[0]
        if eta not in rigid_drawn:
            rigid_drawn.add(eta)
            ax.plot(th, br, ":", color="k", lw=1.2, label=f"{eta} rigid (every {eta} path)")
    ax.set(xlabel="fold angle theta [deg]", ylabel="link angle beta [deg]")
    ax.set_title("Elastic (solid) and rigid (dotted) folding paths (cf. paper Fig. "
                 "FoldingPaths(i))", fontsize=10)
    leg = ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    leg.set_title("E = f E0: Young's modulus f x the paper's E0\n"
                  "KB = k: sheet bending stiffness x k", prop={"size": 8})
    return fig


def load_displacement_figure(ds):
    """Folding force per node versus Delta (Fig. FoldingPaths (ii))."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for n, path in enumerate(_paths(ds)):
        flag = _flag(ds, path)
        ax.plot(1e3 * ds.delta.sel(path=path), ds["force"].sel(path=path),
                "--" if flag else "-", color=_color(n, flag), label=f"{path}{flag}")
    ax.set(xlabel="Delta along -x [mm]", ylabel="force per load node [N]",
           title="Load-displacement of the folding paths")
    ax.legend(fontsize=7)
    return fig
