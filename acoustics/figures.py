"""Figures of the acoustics pipelines (matplotlib, Agg); one function per figure (last stage)."""

from __future__ import annotations

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["fields_figure", "geometry_figure", "models_figure", "scan_figure",
           "bandwidth_figure", "deployment_figure", "design_map_figure", "pattern_figure",
           "sectors_figure", "readings_figure"]

_SCENE_STYLE = {"ground": dict(color="0.3", ls=":"), "object": dict(color="C3", ls="-"),
                "cloak": dict(color="C0", ls="-")}


def _outline(ax, design, lines=None):
    obj = design.cmap.object_polygon()
    ax.fill(obj[:, 0], obj[:, 1], color="0.4", zorder=3)
    for side in (+1, -1):
        tri = design.cmap.half_polygon(side)
        ax.plot(*np.vstack([tri, tri[:1]]).T, "k-", lw=0.5, zorder=3)
    for ln in lines or []:
        ax.plot(ln[:, 0], ln[:, 1], "w-", lw=0.8, zorder=4)


def fields_figure(ds, design, lines):
    """|p| and Re p (total and scattered = total - incident) of the ground, object
    and cloak scenes side by side (the paper's Fig. Application (b))."""
    scenes = [s for s in ("ground", "object", "cloak") if s in ds.scene.values]
    rows = [("|p_total|", lambda v: np.abs(v["p_total"])),
            ("Re p_total", lambda v: np.real(v["p_total"])),
            ("|p_scattered|", lambda v: np.abs(v["p_total"] - v["p_incident"])),
            ("Re p_scattered", lambda v: np.real(v["p_total"] - v["p_incident"]))]
    fig, axes = plt.subplots(len(rows), len(scenes), figsize=(4.2 * len(scenes), 2.2 * len(rows)),
                             sharex=True, sharey=True, squeeze=False)
    x, y = ds.x.values, ds.y.values
    ref = [s for s in scenes if s != "cloak"] or scenes
    limits = []  # one colour scale per row, from the scenes without plates (the cloak's
    for _label, fn in rows:  # channels between the plates hold far larger |p|)
        vals = [fn(dict(p_total=ds.p_total.sel(scene=s).values, p_incident=ds.p_incident.values))
                for s in ref]
        limits.append(max(float(np.nanmax(np.abs(v))) for v in vals))
    for j, sc in enumerate(scenes):
        v = dict(p_total=ds.p_total.sel(scene=sc).values, p_incident=ds.p_incident.values)
        for i, (label, fn) in enumerate(rows):
            ax = axes[i, j]
            a = fn(v)
            lim = limits[i]
            cmap = "viridis" if label.startswith("|") else "RdBu_r"
            vmin = 0 if label.startswith("|") else -lim
            im = ax.pcolormesh(x, y, a, shading="auto", cmap=cmap, vmin=vmin,
                               vmax=lim if label.startswith("|") else lim)
            if sc != "ground":
                _outline(ax, design, lines if sc == "cloak" else None)
            ax.set_aspect("equal")
            if i == 0:
                ax.set_title(f"{sc}: s = {ds.s_scene.sel(scene=sc).item():.3f}")
            if j == 0:
                ax.set_ylabel(f"{label}\ny [m]")
            if i == len(rows) - 1:
                ax.set_xlabel("x [m]")
            fig.colorbar(im, ax=ax, shrink=0.8, label="Pa")
    fig.suptitle(f"{ds.attrs.get('frequency_hz', 0):g} Hz Gaussian beam at "
                 f"{ds.attrs.get('incidence_deg', 0):g} deg: ground, object, cloak")
    fig.tight_layout()
    return fig


def geometry_figure(design, lines, holes, summary):
    """The derived cloak: object, cloak triangles and the Stack's plates with holes."""
    fig, ax = plt.subplots(figsize=(9, 3.6))
    obj = design.cmap.object_polygon()
    ax.fill(obj[:, 0], obj[:, 1], color="0.6", label="object")
    for side in (+1, -1):
        tri = design.cmap.half_polygon(side)
        ax.plot(*np.vstack([tri, tri[:1]]).T, "k--", lw=0.8)
    for k, ln in enumerate(lines):
        ax.plot(ln[:, 0], ln[:, 1], "b-", lw=1.2, label="plates (Stack cross-section)"
                if k == 0 else None)
    hc = np.vstack([h for h in holes if len(h)]) if any(len(h) for h in holes) else None
    if hc is not None:
        ax.plot(hc[:, 0], hc[:, 1], "r.", ms=2, label="hole centres")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"cloak: w = {summary['w']:.3f} m, H1 = {summary['H1']:.3f} m, "
                 f"H2 = {summary['H2']:.3f} m, tilt = {summary['plate_tilt_deg']:.2f} deg, "
                 f"packing ratio {summary['packing_ratio']:.1f}")
    fig.tight_layout()
    return fig


def models_figure(summary, models):
    """s per cloak model against the bare object."""
    fig, ax = plt.subplots(figsize=(7, 3.2))
    names = ["object"] + list(models)
    vals = [summary["s_object"]] + [summary[f"s_cloak_{m}"] for m in models]
    ax.bar(names, vals, color=["0.5"] + ["C0"] * len(models))
    ax.axhline(0.3 * summary["s_object"], color="r", ls="--", lw=1, label="0.3 s_object (target)")
    ax.set_ylabel("s = ||p - p_ground|| / ||p_ground - p_inc||")
    ax.set_title("scattering metric per plate model")
    ax.legend()
    plt.setp(ax.get_xticklabels(), rotation=20, ha="right")
    fig.tight_layout()
    return fig


def scan_figure(scan):
    """Design freedom: s of the homogenised cloak and of the object vs hole diameter / member."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.4))
    for ax, dim, label in ((axes[0], "hole_diameter", "hole diameter [m]"),
                           (axes[1], "member_c", "family member c = det A")):
        if dim not in scan.dims:
            ax.set_visible(False)
            continue
        s = scan.sel(kind=dim) if "kind" in scan.dims else scan
        ax.plot(s[dim], s[f"s_object_{dim}"], "o-", label="object")
        ax.plot(s[dim], s[f"s_cloak_{dim}"], "s-", label="homogenised cloak")
        ax.plot(s[dim], s[f"ratio_{dim}"], "k^:", label="ratio")
        ax.set_xlabel(label)
        ax.set_ylabel("s")
        ax.legend()
    fig.suptitle("design freedom (each point: its own triangle and object)")
    fig.tight_layout()
    return fig


def bandwidth_figure(ds):
    """s_cloak / s_object over frequency and incidence [deg], and the 45-deg cut."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    r = ds.ratio.transpose("incidence", "frequency")
    im = axes[0].pcolormesh(ds.frequency, ds.incidence, r, shading="auto",
                            cmap="magma_r", vmin=0, vmax=1.5)
    thr = float(ds.attrs.get("works_ratio", 0.5))
    if r.shape[0] > 1 and r.shape[1] > 1:
        axes[0].contour(ds.frequency, ds.incidence, r, levels=[thr], colors="c")
    fig.colorbar(im, ax=axes[0], label="s_cloak / s_object")
    axes[0].set_xlabel("frequency [Hz]")
    axes[0].set_ylabel("incidence [deg]")
    axes[0].set_title(f"cloak efficiency (cyan: {thr:g})")
    i = int(np.argmin(np.abs(ds.incidence.values - ds.attrs["incidence_ref_deg"])))
    axes[1].plot(ds.frequency, ds.s_object.isel(incidence=i), "o-", label="object")
    axes[1].plot(ds.frequency, ds.s_cloak.isel(incidence=i), "s-", label="cloak")
    axes[1].set_xlabel("frequency [Hz]")
    axes[1].set_ylabel("s")
    axes[1].set_title(f"incidence {ds.incidence.values[i]:.0f} deg")
    axes[1].legend()
    fig.tight_layout()
    return fig


def deployment_figure(ds, profiles):
    """s_cloak as the stack deploys (``ds.theta`` [deg]), and plate profiles at a few fold
    angles (``profiles``: fold angle [rad] -> plate polylines)."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    th = ds.theta.values
    axes[0].plot(th, ds.s_cloak, "s-", label="cloak (deploying stack)")
    axes[0].axhline(float(ds.s_object), color="0.4", ls="--", label="bare object")
    axes[0].set_xlabel("fold angle theta [deg] (0 = deployed)")
    axes[0].set_ylabel("s")
    axes[0].legend()
    axes[0].set_title("s_cloak vs deployment")
    for (theta, lines), c in zip(profiles.items(), plt.cm.viridis(np.linspace(0, 1, len(profiles))),
                                 strict=True):
        for k, ln in enumerate(lines):
            axes[1].plot(ln[:, 0], ln[:, 1], "-", color=c, lw=0.8,
                         label=f"theta = {np.rad2deg(theta):.0f} deg" if k == 0 else None)
    axes[1].set_aspect("equal")
    axes[1].set_xlabel("x [m]")
    axes[1].set_ylabel("y [m]")
    axes[1].legend(fontsize=7)
    axes[1].set_title("plate cross-sections (right half)")
    fig.tight_layout()
    return fig


def _edges(centres: np.ndarray) -> np.ndarray:
    """Cell edges around sorted centres (midpoints; +-5 % around a single value), so a
    one-point map is drawn as one cell too."""
    c = np.asarray(centres, float)
    if c.size == 1:
        half = 0.05 * abs(c[0]) or 0.5
        return np.array([c[0] - half, c[0] + half])
    mid = 0.5 * (c[1:] + c[:-1])
    return np.concatenate([[2 * c[0] - mid[0]], mid, [2 * c[-1] - mid[-1]]])


def design_map_figure(ds, summary):
    """Design study: s_cloak / s_object over hole diameter x triangle member (object height
    as contours), the one-parameter lines through the map's best point, and the best
    design's ratio over frequency and incidence."""
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), layout="constrained")
    ax = axes[0]
    ih = np.argsort(ds.hole_diameter.values)
    order = np.argsort(ds.member_scale.values)
    h = ds.hole_diameter.values[ih] * 1e3
    m = ds.member_scale.values
    r = ds.map_ratio.values[ih][:, order]
    height = ds.map_object_height_m.values[ih][:, order]
    # cividis: colour-blind safe, monotone in lightness; the cell text is black on the
    # light (high) half and white on the dark half
    im = ax.pcolormesh(_edges(m[order]), _edges(h), r, shading="flat", cmap="cividis",
                       vmin=0, vmax=1)
    fig.colorbar(im, ax=ax, label="s_cloak / s_object [1]")
    for i, hi in enumerate(h):
        for j, mj in enumerate(m[order]):
            H1 = height[i, j]
            txt = "n/a" if not np.isfinite(r[i, j]) else f"{r[i, j]:.2f}\nH1 {H1:.2f}"
            ax.text(mj, hi, txt, ha="center", va="center", fontsize=8,
                    color="w" if np.isfinite(r[i, j]) and r[i, j] <= 0.55 else "k")
    ax.set_xlabel("member c / c_matched")
    ax.set_ylabel("hole diameter [mm]")
    ax.set_title(f"map (a = {summary['best_spec']['a'] * 1e3:g} mm panels; text: ratio, "
                 "H1 [m])", fontsize=9)
    ax = axes[1]
    for dim, label in (("a", "Miura panel a"), ("t", "plate thickness t"),
                       ("hole_pitch", "hole pitch")):
        cd = f"line_{dim}"
        if cd in ds.coords and ds[cd].size:
            ax.plot(ds[cd].values * 1e3, ds[f"{cd}_ratio"].values, "o-", label=label)
    ax.axhline(summary["reference_ratio"], color="0.5", ls=":", label="paper geometry")
    ax.axhline(0.3, color="r", ls="--", lw=1, label="target 0.3")
    ax.set_xlabel("parameter [mm]")
    ax.set_ylabel("s_cloak / s_object")
    ax.set_title("lines through the map's best point", fontsize=9)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.15), ncol=3,
              frameon=False)
    ax = axes[2]
    for j, a in enumerate(ds.robust_incidence.values):
        ax.plot(ds.robust_frequency.values, ds.robust_ratio.values[:, j], "o-",
                label=f"{a:.0f} deg")
    ax.axhline(0.3, color="r", ls="--", lw=1)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("s_cloak / s_object")
    ax.set_title(f"best design: {summary['best_ratio']:.3f} at 300 Hz "
                 f"(H1 = {summary['best_object_height_m']:.2f} m)", fontsize=9)
    ax.legend(title="incidence", fontsize=8, title_fontsize=8, loc="upper left",
              bbox_to_anchor=(1.01, 1.0))
    fig.suptitle("Cloak design study: s_cloak / s_object of the realisable cloak "
                 "(beyond the paper; its cloak: Fig. Application(a, b))", fontsize=10)
    return fig


def pattern_figure(ds, summary):
    """What a detector on a large circle sees (polar, 0..180 deg from +x): |p_scene -
    p_incident| on the pattern circle for the ground, the object and the physical cloak,
    and the far-field pattern |F| of p_scene - p_ground (the ground's is zero), with the
    specular and back-scatter sectors and the echo direction."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.4), subplot_kw=dict(projection="polar"))
    at = ds.far_field.attrs
    spec, echo = at["specular_direction_deg"], at["echo_direction_deg"]
    for ax, var, angle, title in (
            (axes[0], "p_reflected_circle", "circle_angle",
             f"|p_scene - p_incident| on r = {at['pattern_radius_m']:.2f} m [Pa]"),
            (axes[1], "far_field", "pattern_angle",
             "far-field pattern |F| of p_scene - p_ground [Pa]")):
        th = np.deg2rad(ds[angle].values)
        for sc in ds.pattern_scene.values:
            v = np.abs(ds[var].sel(pattern_scene=sc).values)
            if var == "far_field" and sc == "ground":
                continue  # zero: the background is the exact flat-ground solution
            ax.plot(th, v, lw=1.4, label=str(sc), **_SCENE_STYLE.get(str(sc), {}))
        top = ax.get_ylim()[1]
        sides = ((0, 90, "C2", "specular sector"), (90, 180, "C1", "back-scatter sector"))
        if echo < 90:  # a beam from the upper right: the sides swap
            sides = ((90, 180, "C2", "specular sector"), (0, 90, "C1", "back-scatter sector"))
        for lo, hi, c, lab in sides:
            ax.fill_between(np.deg2rad(np.linspace(lo, hi, 91)), 0, top, color=c, alpha=0.07,
                            label=lab)  # the sectors' split is the ground normal (90 deg)
        for a, lab, c in ((spec, "specular", "C2"), (echo, "echo (to the source)", "C1")):
            ax.plot(np.deg2rad([a, a]), [0, top], color=c, lw=1, ls="--", label=lab)
        ax.set_ylim(0, top)
        ax.set_thetamin(0)
        ax.set_thetamax(180)
        ax.set_title(title, fontsize=9)
    axes[0].legend(*[h[:3] for h in axes[0].get_legend_handles_labels()], loc="upper left",
                   bbox_to_anchor=(-0.12, 1.0), fontsize=8)
    axes[1].legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8)
    axes[1].text(0.5, -0.08, "ground: F = 0", transform=axes[1].transAxes, ha="center",
                 fontsize=8)
    fig.suptitle(f"scattering pattern at {summary['frequency_hz']:g} Hz, "
                 f"{summary['incidence_deg']:g} deg beam: echo reduction "
                 f"{summary['echo_reduction_dB']:+.1f} dB (object vs physical cloak)")
    fig.tight_layout()
    return fig


def sectors_figure(ds, summary):
    """s per sector of the object and the physical cloak, and s_cloak / s_object per
    sector, over the whole region and over the band for every reported cloak."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    secs = list(ds.sector.values)
    xs = np.arange(len(secs))
    for j, sc in enumerate(("object", "cloak")):
        v = ds.s_sector.sel(pattern_scene=sc).values
        axes[0].bar(xs + (j - 0.5) * 0.38, v, 0.38, label=sc,
                    color=_SCENE_STYLE[sc]["color"])
    axes[0].set_xticks(xs, [str(q) for q in secs])
    axes[0].set_ylabel("s of the sector")
    axes[0].set_title("s per sector (reference: the whole region's reflection)", fontsize=9)
    axes[0].legend()
    labels = ["physical 300 Hz: specular", "physical 300 Hz: back-scatter",
              "physical 300 Hz: whole region"]
    vals = [summary["specular_ratio"], summary["backscatter_ratio"],
            summary["ratio_cloak_object"]]
    colors = ["C2", "C1", "C0"]
    for cl in ds.band_cloak.values:
        r = ds.band_ratio.sel(band_cloak=cl).values
        labels += [f"{cl}: band mean", f"{cl}: band worst"]
        vals += [float(r.mean()), float(r.max())]
        colors += ["C4", "C5"]
    axes[1].bar(range(len(vals)), vals, color=colors)
    for i, v in enumerate(vals):
        axes[1].text(i, v, f"{v:.2f}", ha="center", va="bottom", fontsize=8)
    axes[1].set_xticks(range(len(vals)), labels, rotation=25, ha="right", fontsize=8)
    axes[1].axhline(1.0, color="0.5", lw=0.8)
    axes[1].set_ylabel("s_cloak / s_object")
    f, a = ds.band_frequency.values, ds.band_incidence.values
    axes[1].set_title(f"ratios (band {f.min():g}..{f.max():g} Hz x {a.min():g}..{a.max():g} "
                      f"deg, {f.size} x {a.size})", fontsize=9)
    fig.tight_layout()
    return fig


def readings_figure(summary):
    """The 2-D slit reading against the plate thickness (the paper prints none) and both
    cloaks against plate material x motion (300 Hz, transfer-impedance plates)."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    t = np.array(summary["reading2d_thickness_m"]) * 1e3
    axes[0].plot(t, summary["reading2d_ratio_vs_thickness"], "o-", label="2-D reading: t-thick "
                 "slit plates as a transfer impedance")
    axes[0].axvline(summary["reading2d_design"]["t"] * 1e3, color="0.5", ls=":",
                    label="case t (assumed)")
    axes[0].set_ylim(0, 1.15 * max(summary["reading2d_ratio_vs_thickness"]))
    axes[0].set_xlabel("plate thickness t [mm]")
    axes[0].set_ylabel("s_cloak / s_object (300 Hz)")
    axes[0].set_title("2-D reading vs plate thickness (own triangle each)", fontsize=9)
    axes[0].legend(fontsize=8)
    rows = summary.get("plate_variants", {})
    names = ["rigid"] + list(rows)
    for j, (cl, rigid) in enumerate((("physical", summary["ratio_cloak_object"]),
                                     ("reading2d", summary["ratio_reading2d_impedance"]))):
        vals = [rigid] + [rows[n].get(cl, np.nan) for n in rows]
        axes[1].bar(np.arange(len(names)) + (j - 0.5) * 0.38, vals, 0.38, label=cl)
    axes[1].set_xticks(range(len(names)), names, rotation=25, ha="right", fontsize=8)
    axes[1].set_ylabel("s_cloak / s_object (300 Hz)")
    axes[1].set_title("plate material / motion (acoustics.plates)", fontsize=9)
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    return fig
