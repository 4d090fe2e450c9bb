"""Figures of the kinematics pipeline (matplotlib, Agg): one function per figure."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

__all__ = ["beta_theta_figure", "classification_map_figure", "packing_map_figure",
           "design_space_figure"]


def beta_theta_figure(ds: xr.Dataset):
    """beta vs theta for several eta (paper Fig. Kinematics(a)), coloured by type as in
    the paper: flat-foldable blue, self-locking gray, double-branch black (0, 180 deg)
    and red (90 deg; its sway branch Path (i) is the vertical line at theta = 0)."""
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    th = ds["theta"].values
    seen = set()
    for k, e in enumerate(ds["eta_path"].values):
        beta = ds["beta_path"].isel(eta_path=k).values
        lock = float(ds["lock_path"].isel(eta_path=k))
        if np.isclose(e, 90.0):
            kind, color = "double-branch, flat-foldable (90)", "tab:red"
            ax.plot([0, 0], [0, 180], color=color, lw=2.5)
            beta = np.where(th > 0, beta, 0.0)
        elif np.isclose(e, 0.0) or np.isclose(e, 180.0):
            kind, color = "double-branch, self-locking (0, 180)", "k"
            ax.plot([0, 0], [0, 180], color=color, lw=1.0, ls="--")
        elif lock < 90.0:
            kind, color = "self-locking", "0.6"
        else:
            kind, color = "flat-foldable", "tab:blue"
        keep = th <= lock + 1e-12
        ax.plot(th[keep], beta[keep], color=color, label=None if kind in seen else kind)
        seen.add(kind)
        if lock < 90.0:
            ax.plot(th[keep][-1], beta[keep][-1], "x", color="k", ms=5)
        if 0 < e < 180 and not np.isclose(e, 90.0):
            at = -1 if lock < 90.0 else len(th[keep]) // 3  # flat paths all end at (90, 0)
            ax.annotate(f"{e:g}", (th[keep][at], beta[keep][at]), fontsize=6,
                        xytext=(2, 0), textcoords="offset points")
    ax.set_xlabel("fold angle theta [deg]")
    ax.set_ylabel("link rotation angle beta [deg]")
    ax.set_title("Rigid folding paths, labels: eta [deg] (x: contact)")
    ax.set_xlim(-1, 91)
    ax.set_ylim(0, 180)
    ax.legend(fontsize=7, loc="upper right")
    return fig


def classification_map_figure(ds: xr.Dataset):
    """Locking angle over (eta, d/a); 90 deg = flat-foldable."""
    fig, ax = plt.subplots(figsize=(6, 4))
    lock = ds["locking_angle_map"]
    pc = ax.pcolormesh(lock["eta"], lock["link_length_over_a"], lock.T, cmap="viridis",
                       shading="auto", vmin=0, vmax=90)
    ax.contour(lock["eta"], lock["link_length_over_a"], lock.T, levels=[89.999], colors="w",
               linewidths=1)
    fig.colorbar(pc, ax=ax, label="self-locking fold angle [deg] (90 = flat-foldable)")
    ax.set_xlabel("link orientation eta [deg]")
    ax.set_ylabel("d / a")
    ax.set_title(f"Classification, gamma = {ds.attrs['gamma_deg']:g} deg")
    return fig


def packing_map_figure(ds: xr.Dataset):
    """Packing ratio over (eta, d/a), self-locking designs masked (paper Fig. PackRatio(b))."""
    fig, ax = plt.subplots(figsize=(6, 4))
    pr = ds["packing_ratio_map"].where(ds["flat_foldable_map"])
    pc = ax.pcolormesh(pr["eta"], pr["link_length_over_a"], pr.T, cmap="magma", shading="auto")
    fig.colorbar(pc, ax=ax, label="packing ratio (85 deg stowed)")
    ax.set_xlabel("link orientation eta [deg]")
    ax.set_ylabel("d / a")
    ax.set_title(f"Packing ratio, {ds.attrs['block']} block (white: self-locking)")
    return fig


def design_space_figure(ds: xr.Dataset):
    """Flat-foldable eta-gamma design space for several d/a (paper Fig. PackRatio(a))."""
    ff = ds["flat_foldable_design"]
    n = ff.sizes["design_link_length_over_a"]
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n, 3.2), sharey=True)
    for k, ax in enumerate(np.atleast_1d(axes)):
        sub = ff.isel(design_link_length_over_a=k)
        ax.pcolormesh(sub["eta"], sub["gamma"], sub.T.astype(float), cmap="Blues",
                      shading="auto", vmin=0, vmax=1.3)
        frac = float(ds["design_fraction"].isel(design_link_length_over_a=k))
        ax.set_title(f"d = {float(sub['design_link_length_over_a']):g} a: {100 * frac:.0f} %")
        ax.set_xlabel("eta [deg]")
    np.atleast_1d(axes)[0].set_ylabel("gamma [deg]")
    fig.suptitle("Rigid, flat-foldable design space (blue)")
    return fig
