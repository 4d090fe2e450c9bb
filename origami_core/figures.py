"""Figures of the kinematics pipeline (matplotlib, Agg): one function per figure."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

__all__ = ["beta_theta_figure", "classification_map_figure", "packing_map_figure",
           "design_space_figure"]


def _design(ds: xr.Dataset) -> tuple[float, float, float] | None:
    """The case's own design point (eta [deg], d / a, gamma [deg]) from the dataset attrs."""
    try:
        return (float(ds.attrs["design_eta_deg"]), float(ds.attrs["design_d_over_a"]),
                float(ds.attrs["gamma_deg"]))
    except KeyError:
        return None


def _case_label(ds: xr.Dataset) -> str:
    d = _design(ds)
    return "" if d is None else f"this case: eta = {d[0]:g} deg, d = {d[1]:.3g} a"


def _mark(ax, x: float, y: float, label: str) -> None:
    """The case's design point: a star with a black edge, legend entry outside the data."""
    ax.plot([x], [y], marker="*", ms=14, mfc="gold", mec="k", mew=1.0, ls="none",
            label=label, zorder=5)


def beta_theta_figure(ds: xr.Dataset):
    """beta vs theta for several eta (paper Fig. Kinematics(a)), coloured by type as in
    the paper: flat-foldable blue, self-locking gray, double-branch black (0, 180 deg)
    and red (90 deg; its sway branch Path (i) is the vertical line at theta = 0).  The
    case's own path (``beta_case``) is drawn thick, its end or contact marked."""
    fig, ax = plt.subplots(figsize=(7.5, 4.4), layout="constrained")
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
            ax.plot(th[keep][-1], beta[keep][-1], "x", color="k", ms=5,
                    label=None if "x" in seen else "contact (self-locks)")
            seen.add("x")
        if 0 < e < 180 and not np.isclose(e, 90.0):
            at = -1 if lock < 90.0 else len(th[keep]) // 3  # flat paths all end at (90, 0)
            ax.annotate(f"{e:g}", (th[keep][at], beta[keep][at]), fontsize=8,
                        xytext=(2, 0), textcoords="offset points")
    if "beta_case" in ds:
        lock = float(ds.attrs.get("design_locking_angle_deg", 90.0))
        keep = th <= lock + 1e-12
        beta = ds["beta_case"].values
        ax.plot(th[keep], beta[keep], color="tab:orange", lw=3, alpha=0.9, zorder=4)
        _mark(ax, th[keep][-1], beta[keep][-1], _case_label(ds)
              + (f" (locks at {lock:.1f} deg)" if lock < 90 else " (flat-foldable)"))
    ax.set_xlabel("fold angle theta [deg]")
    ax.set_ylabel("link rotation angle beta [deg]")
    ax.set_title(f"{ds.attrs.get('case', '')}: rigid folding paths (cf. paper Fig. "
                 "Kinematics(a));\nlabels: eta [deg]", fontsize=10)
    ax.set_xlim(-1, 91)
    ax.set_ylim(0, 180)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


def classification_map_figure(ds: xr.Dataset):
    """Locking angle over (eta, d/a); 90 deg = flat-foldable (paper Fig. Kinematics(c));
    the case's design point starred."""
    fig, ax = plt.subplots(figsize=(7.5, 4.2), layout="constrained")
    lock = ds["locking_angle_map"]
    pc = ax.pcolormesh(lock["eta"], lock["link_length_over_a"], lock.T, cmap="viridis",
                       shading="auto", vmin=0, vmax=90)
    ax.contour(lock["eta"], lock["link_length_over_a"], lock.T, levels=[89.999], colors="w",
               linewidths=1)
    fig.colorbar(pc, ax=ax, label="self-locking fold angle [deg] (90 = flat-foldable)")
    design = _design(ds)
    if design is not None:
        _mark(ax, design[0], design[1], _case_label(ds))
        ax.legend(fontsize=8, loc="lower center", bbox_to_anchor=(0.5, 1.1), frameon=False)
    ax.set_xlabel("link orientation eta [deg]")
    ax.set_ylabel("link length d / a [1]")
    ax.set_title(f"{ds.attrs.get('case', '')}: classification, gamma = "
                 f"{ds.attrs['gamma_deg']:g} deg (cf. paper Fig. Kinematics(c))", fontsize=10)
    return fig


def packing_map_figure(ds: xr.Dataset):
    """Packing ratio over (eta, d/a), self-locking designs masked (paper Fig. PackRatio(b));
    the case's design point starred."""
    fig, ax = plt.subplots(figsize=(7.5, 4.2), layout="constrained")
    pr = ds["packing_ratio_map"].where(ds["flat_foldable_map"])
    pc = ax.pcolormesh(pr["eta"], pr["link_length_over_a"], pr.T, cmap="magma", shading="auto")
    fig.colorbar(pc, ax=ax, label="packing ratio [1] (85 deg stowed)")
    design = _design(ds)
    if design is not None:
        ratio = ds.attrs.get("design_packing_ratio")
        _mark(ax, design[0], design[1], _case_label(ds)
              + (f": packing ratio {ratio:.3g}" if ratio is not None else ""))
        ax.legend(fontsize=8, loc="lower center", bbox_to_anchor=(0.5, 1.1), frameon=False)
    ax.set_xlabel("link orientation eta [deg]")
    ax.set_ylabel("link length d / a [1]")
    ax.set_title(f"{ds.attrs.get('case', '')}: packing ratio, {ds.attrs['block']} block "
                 "(white: self-locking; cf. paper Fig. PackRatio(b))", fontsize=10)
    return fig


def design_space_figure(ds: xr.Dataset):
    """Flat-foldable eta-gamma design space for several d/a (paper Fig. PackRatio(a)); the
    case's (eta, gamma) starred on every panel."""
    ff = ds["flat_foldable_design"]
    n = ff.sizes["design_link_length_over_a"]
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n, 3.9), sharey=True, squeeze=False,
                             layout="constrained")
    design = _design(ds)
    for k, ax in enumerate(axes[0]):
        sub = ff.isel(design_link_length_over_a=k)
        ax.pcolormesh(sub["eta"], sub["gamma"], sub.T.astype(float), cmap="Blues",
                      shading="auto", vmin=0, vmax=1.3)
        frac = float(ds["design_fraction"].isel(design_link_length_over_a=k))
        ax.set_title(f"d = {float(sub['design_link_length_over_a']):g} a: {100 * frac:.0f} %",
                     fontsize=9)
        ax.set_xlabel("eta [deg]")
        if design is not None:
            _mark(ax, design[0], design[2], f"this case: eta = {design[0]:g} deg, "
                                            f"gamma = {design[2]:g} deg")
    axes[0][0].set_ylabel("gamma [deg]")
    if design is not None:
        fig.legend(*axes[0][0].get_legend_handles_labels(), loc="outside lower center",
                   fontsize=8, frameon=False)
    fig.suptitle(f"{ds.attrs.get('case', '')}: rigid, flat-foldable eta-gamma design space "
                 "(blue; cf. paper Fig. PackRatio(a))", fontsize=10)
    return fig
