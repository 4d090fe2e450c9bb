"""Figures of the design study and the design search (matplotlib, Agg; one function each)."""

from __future__ import annotations

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

__all__ = ["search_figure", "candidates_figure"]


def candidates_figure(ds: xr.Dataset, summary: dict):
    """Each candidate design's s_cloak / s_object over frequency (one line per incidence),
    and the mesh convergence of the best and the most robust design."""
    labels = list(ds.candidate.values)
    n = len(labels)
    fig, axes = plt.subplots(1, n + 1, figsize=(3.6 * (n + 1), 3.6), squeeze=False)
    f = ds.robust_frequency.values
    for i, lab in enumerate(labels):
        ax = axes[0, i]
        for j, a in enumerate(ds.robust_incidence.values):
            ax.plot(f, ds.candidate_band_ratio.values[i, :, j], "o-", ms=3,
                    label=f"{a:.0f} deg")
        ax.axhline(0.3, color="r", ls="--", lw=1)
        ax.set_ylim(0, 1)
        ax.set_xlabel("frequency [Hz]")
        ax.set_title(f"{lab}: H1 {float(ds.candidate_object_height_m.values[i]):.2f} m\n"
                     f"worst {float(np.nanmax(ds.candidate_band_ratio.values[i])):.3f}",
                     fontsize=9)
        if i == 0:
            ax.set_ylabel("s_cloak / s_object")
            ax.legend(fontsize=7)
    ax = axes[0, n]
    for pre, label in (("mesh", f"best ({summary['best_stage']})"),
                       ("robust_mesh", f"most robust ({summary['robust_best_stage']})")):
        if f"{pre}_ratio" in ds:
            ax.plot(ds.ppw_level.values, ds[f"{pre}_ratio"].values, "o-", label=label)
    ax.axhline(0.3, color="r", ls="--", lw=1, label="target 0.3")
    ax.set_xlabel("points per wavelength")
    ax.set_ylabel(f"ratio at {summary['frequency_hz']:g} Hz")
    ax.set_title("mesh convergence")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def search_figure(ds: xr.Dataset, summary: dict):
    """Point ratio against the band's worst ratio for every solved design (object height as
    colour), the refinement histories, and the band ratio of the best designs."""
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    ax = axes[0]
    pts = [(ds.grid_point.values.ravel(), ds.grid_worst.values.ravel(),
            ds.grid_object_height_m.values.ravel(), "o", "grid")]
    if "refine" in ds.coords:
        pts.append((ds.refine_point.values.ravel(), ds.refine_worst.values.ravel(),
                    ds.refine_object_height_m.values.ravel(), "^", "refinement"))
    sc = None
    for x, y, h, m, label in pts:
        ok = np.isfinite(x)
        sc = ax.scatter(x[ok], y[ok], c=h[ok], marker=m, cmap="viridis", s=18, label=label,
                        vmin=summary["min_object_height_m"],
                        vmax=1.5 * summary["reference_object_height_m"])
    if sc is not None:
        fig.colorbar(sc, ax=ax, label="object height H1 [m]")
    ax.axvline(0.3, color="r", ls="--", lw=1, label="target 0.3")
    ax.set_xlabel(f"s_cloak / s_object at {summary['frequency_hz']:g} Hz, "
                  f"{summary['incidence_deg']:g} deg")
    ax.set_ylabel("worst s_cloak / s_object over the band")
    ax.set_title(f"{summary['n_solved']} designs (a = {summary['a'] * 1e3:g} mm panels)")
    ax.legend(fontsize=7)
    ax = axes[1]
    if "refine" in ds.coords:
        for o in ds.refine.values:
            v = ds[f"refine_{o}"].sel(refine=o).values
            ax.plot(np.arange(v.size), v, "o-", ms=3, label=f"Nelder-Mead on {o}")
    ax.axhline(0.3, color="r", ls="--", lw=1)
    ax.set_xlabel("evaluation")
    ax.set_ylabel("objective")
    ax.set_title("local refinement (t, hole diameter, member scale)")
    ax.legend(fontsize=7)
    ax = axes[2]
    f = ds.band_frequency.values
    for o, ls in (("point", "-"), ("worst", "--")):
        for j, a in enumerate(ds.band_incidence.values):
            ax.plot(f, ds[f"best_{o}_band_ratio"].values[:, j], "o" + ls, ms=3,
                    label=f"best {o}, {a:.0f} deg")
    ax.axhline(0.3, color="r", ls="--", lw=1)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("s_cloak / s_object")
    ax.set_title(f"best point {summary['best_point_point']:.3f}, best worst case "
                 f"{summary['best_worst_worst']:.3f}")
    ax.legend(fontsize=6)
    fig.tight_layout()
    return fig
