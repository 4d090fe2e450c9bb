"""Figures of the kinematics pipeline (matplotlib, Agg): one function per figure."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

__all__ = ["fig_beta_theta", "fig_classification_map", "fig_packing_map", "fig_design_space"]


def fig_beta_theta(ds: xr.Dataset):
    """beta vs theta for several eta (paper Fig. Kinematics(a))."""
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    cmap = plt.get_cmap("coolwarm")
    etas = ds["eta_path"].values
    for k, e in enumerate(etas):
        beta = ds["beta_path"].isel(eta_path=k)
        lock = float(ds["lock_path"].isel(eta_path=k))
        th = ds["theta"].values
        keep = th <= lock + 1e-12
        ax.plot(th[keep], beta.values[keep], color=cmap(k / max(len(etas) - 1, 1)),
                label=f"{e:g}")
        if lock < 90.0:
            ax.plot(th[keep][-1], beta.values[keep][-1], "kx", ms=5)
    ax.set_xlabel("fold angle theta [deg]")
    ax.set_ylabel("link rotation angle beta [deg]")
    ax.set_title("Rigid folding paths (x: self-locking contact)")
    ax.set_xlim(0, 90)
    ax.set_ylim(0, 180)
    ax.legend(title="eta [deg]", fontsize=7, ncol=2)
    return fig


def fig_classification_map(ds: xr.Dataset):
    """Locking angle over (eta, d/a); 90 deg = flat-foldable."""
    fig, ax = plt.subplots(figsize=(6, 4))
    lock = ds["locking_angle_map"]
    pc = ax.pcolormesh(lock["eta"], lock["d_over_a"], lock.T, cmap="viridis", shading="auto",
                       vmin=0, vmax=90)
    ax.contour(lock["eta"], lock["d_over_a"], lock.T, levels=[89.999], colors="w",
               linewidths=1)
    fig.colorbar(pc, ax=ax, label="self-locking fold angle [deg] (90 = flat-foldable)")
    ax.set_xlabel("link orientation eta [deg]")
    ax.set_ylabel("d / a")
    ax.set_title(f"Classification, gamma = {ds.attrs['gamma_deg']:g} deg")
    return fig


def fig_packing_map(ds: xr.Dataset):
    """Packing ratio over (eta, d/a), self-locking designs masked (paper Fig. PackRatio(b))."""
    fig, ax = plt.subplots(figsize=(6, 4))
    pr = ds["packing_ratio_map"].where(ds["flat_foldable_map"])
    pc = ax.pcolormesh(pr["eta"], pr["d_over_a"], pr.T, cmap="magma", shading="auto")
    fig.colorbar(pc, ax=ax, label="packing ratio (85 deg stowed)")
    ax.set_xlabel("link orientation eta [deg]")
    ax.set_ylabel("d / a")
    ax.set_title(f"Packing ratio, {ds.attrs['block']} block (white: self-locking)")
    return fig


def fig_design_space(ds: xr.Dataset):
    """Flat-foldable eta-gamma design space for several d/a (paper Fig. PackRatio(a))."""
    ff = ds["flat_foldable_design"]
    n = ff.sizes["d_ratio"]
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n, 3.2), sharey=True)
    for k, ax in enumerate(np.atleast_1d(axes)):
        sub = ff.isel(d_ratio=k)
        ax.pcolormesh(sub["eta"], sub["gamma"], sub.T.astype(float), cmap="Blues",
                      shading="auto", vmin=0, vmax=1.3)
        frac = float(ds["design_fraction"].isel(d_ratio=k))
        ax.set_title(f"d = {float(sub['d_ratio']):g} a: {100 * frac:.0f} %")
        ax.set_xlabel("eta [deg]")
    np.atleast_1d(axes)[0].set_ylabel("gamma [deg]")
    fig.suptitle("Rigid, flat-foldable design space (blue)")
    return fig
