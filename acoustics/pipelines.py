"""Pipelines of the acoustic cloak: ``acoustic_cloak``, ``cloak_bandwidth``, ``cloak_deployment``.

Each builds the cloak from the case (:func:`acoustics.cloak.derive_design`: the
plates come from the origami ``Stack``), then computes only what its outputs
use: the scenes' metric ``s`` (``acoustics.metrics.cloak_metric``), the sampled
fields of the scenes shown in the figure, and the design tables.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import numpy as np
import xarray as xr

from origami_core.cases import param
from origami_core.packing import packing_ratio
from origami_core.pipeline import Pipeline, PipelineResult, RunContext
from origami_core.stack import Stack

from . import figures
from .cloak import (
    PLATE_MODELS,
    cloak_scene,
    derive_design,
    object_scene,
    plate_polylines,
)
from .constants import C0, TIME_CONVENTION, wavenumber
from .design import equivalent_slit_width, slit_inertance
from .evaluate import solve_band, solve_point
from .params import CloakParams
from .solve import limit_meshes
from .sweep import METHODS as SWEEP_METHODS

__all__ = ["Cloak", "CloakBandwidth", "CloakDeployment", "AcousticCloakParams", "BandwidthParams",
           "DeploymentParams"]

_D = np.deg2rad


def _geometry_summary(design, lines) -> dict:
    """Measured from the placed Stack cross-section (right half): tilt, spacing, lengths."""
    n = len(lines) // 2
    right = lines[:n]
    ends = np.array([[ln[0], ln[-1]] for ln in right])
    vec = ends[:, 1] - ends[:, 0]
    tilt = np.rad2deg(-np.arctan2(vec[:, 1], vec[:, 0]))
    off = np.array([ln.mean(axis=0) @ design.n for ln in right])
    lengths = np.array([np.linalg.norm(np.diff(ln, axis=0), axis=1).sum() for ln in right])
    return dict(plate_tilt_deg=float(tilt.mean()), plate_tilt_spread_deg=float(np.ptp(tilt)),
                plate_spacing_m=float(np.mean(np.diff(off))),
                plate_spacing_spread_m=float(np.ptp(np.diff(off))) if n > 2 else 0.0,
                plate_lengths_m=lengths.round(4).tolist(), n_plates_per_half=n)


def _design_summary(design) -> dict:
    i, pm, cm, spec = design.info, design.plates, design.cmap, design.spec
    st = design.stack
    out = dict(alpha=i["alpha"], c=i["c"], w=cm.w, H1=cm.H1, H2=cm.H2, base_width_m=2 * cm.w,
               object_height_m=cm.H1, cloak_height_m=cm.H2, required_kappa_ratio=cm.c,
               required_anisotropy=cm.anisotropy, plate_anisotropy=pm.anisotropy,
               rho_par=pm.rho_par, rho_perp=pm.rho_perp, kappa_plates=pm.kappa,
               ell_hole_m=pm.ell, ell_hole_formula_m=design.ell_formula,
               ell_hole_fem_m=design.ell_fem, porosity=spec.porosity,
               impedance_ratio=i["impedance_ratio"], speed_ratio=i["speed_ratio"],
               rho_ratio=i["rho_ratio"], kappa_ratio=i["kappa_ratio"])
    ell_slit = slit_inertance(spec.t, spec.hole_diameter, spec.hole_pitch)
    out.update(ell_slit_same_diameter_m=ell_slit, hole_over_slit_inertance=pm.ell / ell_slit,
               equivalent_slit_width_m=equivalent_slit_width(pm.ell, spec.t, spec.hole_pitch))
    if st is not None:
        out.update(packing_ratio=packing_ratio(st), n_links=len(st.sites),
                   n_sheets=st.n_layers,
                   panels_per_plate=[int(s.mask.shape[1]) for s in st.sheets])
    return out


# ---------------------------------------------------------------------------- cloak
@dataclass(frozen=True)
class AcousticCloakParams(CloakParams):
    models: tuple[str, ...] = param(PLATE_MODELS, "cloak models to solve", choices=None)
    default_model: str = param("impedance", "model reported as s_cloak", choices=PLATE_MODELS)
    literal_h_plate: float = param(0.008, "element size along plates with literal slits",
                                   unit="m", lo=0, hi=100.0, lo_open=True)
    scan_hole_diameters: tuple[float, ...] = param((8e-3, 12e-3, 16e-3, 20e-3, 25e-3),
                                                   "design scan: hole diameters", unit="m",
                                                   lo=0, hi=100.0, lo_open=True)
    scan_members: tuple[float, ...] = param((0.3, 0.35, 0.45, 0.5),
                                            "design scan: triangle members c (8 mm holes)",
                                            lo=0, hi=1, lo_open=True, hi_open=True)
    grid_step: float = param(0.05, "spacing of the field grids in the figure", unit="m", lo=0,
                             hi=100.0,
                             lo_open=True)

    def __post_init__(self) -> None:
        super().__post_init__()
        bad = [m for m in self.models if m not in PLATE_MODELS]
        if bad:
            raise ValueError(f"models: {bad} not among {', '.join(PLATE_MODELS)}")
        if self.default_model not in self.models:
            raise ValueError(f"default_model = {self.default_model!r} must be one of models")


class Cloak(Pipeline):
    name = "acoustic_cloak"
    description = "ground cloak at 300 Hz: object vs cloak for each plate model, design scan"
    Params = AcousticCloakParams

    def stack(self, p: AcousticCloakParams) -> Stack:
        """The origami Stack of the derived cloak (one Miura sheet per plate)."""
        return derive_design(p.spec()).stack

    def run(self, p: AcousticCloakParams, ctx: RunContext) -> PipelineResult:
        limit_meshes(not ctx.yes)  # --yes lifts the mesh-size guard (acoustics.solve)
        t0 = time.perf_counter()
        design = derive_design(p.spec())
        lay = p.layout()
        lines, holes, _ = plate_polylines(design)
        opts = p.options(ctx.quick)
        f = p.frequency
        models = [m for m in p.models if not (ctx.quick and m == "literal_slit")]
        summary = dict(frequency_hz=f, incidence_deg=float(np.rad2deg(p.incidence)))
        summary.update(_design_summary(design))
        summary.update(_geometry_summary(design, lines))
        step = p.grid_step * (2 if ctx.quick else 1)
        obj = solve_point(object_scene(design, lay), f, opts, p.obs_step, grid_step=step)
        summary.update(s_object=obj["s"], n_dof_object=obj["n_dof"], wall_object_s=obj["wall"],
                       residual_object=obj["residual"])
        grids = {"object": obj["grid"]}
        for m in models:
            o = opts if m != "literal_slit" else p.options(ctx.quick, h_plate=p.literal_h_plate)
            want = step if m in (p.default_model, "ideal") else None
            r = solve_point(cloak_scene(design, lay, m), f, o, p.obs_step, grid_step=want)
            summary.update({f"s_cloak_{m}": r["s"], f"n_dof_{m}": r["n_dof"],
                            f"wall_{m}_s": r["wall"], f"residual_{m}": r["residual"],
                            f"lu_memory_{m}_bytes": r["memory"]})
            if m == p.default_model:
                grids["cloak"] = r["grid"]
            if m == "ideal":
                grids["ideal"] = r["grid"]
        if "literal_slit" in models:  # its impedance twin: the same slit as an inertance
            spec = design.spec
            ell0 = slit_inertance(0.0, spec.hole_diameter, spec.hole_pitch)
            tw = solve_point(cloak_scene(design, lay, "impedance", plate_volume=False, ell=ell0),
                          f, opts, p.obs_step)
            summary.update(s_literal_twin=tw["s"], literal_twin_ell_m=ell0,
                           literal_vs_twin_rel_diff=abs(summary["s_cloak_literal_slit"]
                                                        - tw["s"]) / tw["s"])
        summary["s_cloak"] = summary[f"s_cloak_{p.default_model}"]
        summary["s_ideal"] = summary.get("s_cloak_ideal")
        summary["s_ground"] = 0.0  # the background is the exact flat-ground solution
        summary["ratio_cloak_object"] = summary["s_cloak"] / summary["s_object"]
        summary.update({f"ratio_{m}": summary[f"s_cloak_{m}"] / summary["s_object"]
                        for m in models if f"s_cloak_{m}" in summary})  # every reading
        summary["default_model"] = p.default_model
        if "impedance" in models and "impedance_slit" in models:
            summary["slit_vs_hole_s_ratio"] = (summary["s_cloak_impedance_slit"]
                                               / summary["s_cloak_impedance"])
        scan = self._scan(p, ctx, lay, opts)
        if scan is not None:
            summary.update(scan_best_ratio=float(np.nanmin(scan["ratio_all"])),
                           scan_best=scan["best"])
        ds = self._dataset(grids, summary, models, p, design, lay)
        figs = dict(fields=figures.fields_figure(ds, design, lines),
                    geometry=figures.geometry_figure(design, lines, holes, summary),
                    models=figures.models_figure(summary, models))
        if scan is not None:
            figs["design_scan"] = figures.scan_figure(scan["ds"])
            ds = xr.merge([ds, scan["ds"]], compat="override")
        summary["pipeline_wall_s"] = time.perf_counter() - t0
        return PipelineResult(ds, summary, figs)

    def _scan(self, p, ctx, lay, opts):
        holes = list(p.scan_hole_diameters)[: 2 if ctx.quick else None]
        members = list(p.scan_members)[: 1 if ctx.quick else None]
        if not holes and not members:
            return None
        out = {}
        rows = []
        for dim, values in (("hole_diameter", holes), ("member_c", members)):
            so, sc = [], []
            for v in values:
                kw = {dim: v} if dim == "hole_diameter" else dict(member_c=v)
                d = derive_design(p.spec(**kw), build_stack=False)
                so.append(solve_point(object_scene(d, lay), p.frequency, opts, p.obs_step)["s"])
                sc.append(solve_point(cloak_scene(d, lay, "homogenised"), p.frequency, opts,
                                   p.obs_step)["s"])
                rows.append((dim, v, sc[-1] / so[-1], d.cmap.H1, d.cmap.w))
            so, sc = np.array(so), np.array(sc)
            out[f"s_object_{dim}"] = ((dim,), so, dict(units="1",
                                                       long_name="s of the bare object"))
            out[f"s_cloak_{dim}"] = ((dim,), sc, dict(units="1",
                                                     long_name="s of the homogenised cloak"))
            out[f"ratio_{dim}"] = ((dim,), sc / so, dict(units="1",
                                                        long_name="s_cloak / s_object"))
        ds = xr.Dataset(out, coords=dict(hole_diameter=("hole_diameter", np.array(holes),
                                                        dict(units="m")),
                                         member_c=("member_c", np.array(members),
                                                   dict(units="1",
                                                        long_name="triangle member det A"))))
        best = min(rows, key=lambda r: r[2])
        return dict(ds=ds, ratio_all=np.array([r[2] for r in rows]),
                    best=dict(parameter=best[0], value=best[1], ratio=best[2],
                              object_height_m=best[3], half_base_m=best[4]))

    def _dataset(self, grids, summary, models, p, design, lay):
        ref = grids["object"]
        X, Y = np.meshgrid(ref.x.values, ref.y.values)
        scene0 = object_scene(design, lay)
        k = wavenumber(p.frequency)
        ground = scene0.background(X, Y, k)
        incident = scene0.incident(X, Y, k)
        scenes = ["ground"] + [s for s in ("object", "cloak", "ideal") if s in grids]
        ptot, prel = [], []
        for s in scenes:
            if s == "ground":
                ptot.append(ground)
                prel.append(np.zeros_like(ground))
            else:
                g = grids[s]
                ptot.append(g.p_total.values)
                prel.append(g.p_relative.values)
        s_scene = [0.0] + [summary["s_object"] if s == "object" else
                           summary["s_cloak"] if s == "cloak" else summary["s_ideal"]
                           for s in scenes[1:]]
        ds = xr.Dataset(
            dict(p_total=(("scene", "y", "x"), np.array(ptot),
                          dict(units="Pa", long_name="total pressure")),
                 p_relative=(("scene", "y", "x"), np.array(prel),
                             dict(units="Pa", long_name="p_scene - p_ground")),
                 p_incident=(("y", "x"), incident,
                             dict(units="Pa", long_name="incident Gaussian beam")),
                 s_scene=(("scene",), np.array(s_scene), dict(units="1", long_name="metric s")),
                 s_model=(("model",), np.array([summary[f"s_cloak_{m}"] for m in models]),
                          dict(units="1", long_name="metric s of each cloak model"))),
            coords=dict(scene=scenes, model=list(models), x=ref.x, y=ref.y))
        ds.attrs.update(frequency_hz=p.frequency, incidence_deg=float(np.rad2deg(p.incidence)),
                        time_convention=TIME_CONVENTION, c0=C0, solver=ref.attrs.get("solver",
                        "scikit-fem Helmholtz"), default_model=p.default_model)
        return ds


# ------------------------------------------------------------------------ bandwidth
@dataclass(frozen=True)
class BandwidthParams(CloakParams):
    f_min: float = param(200.0, "lowest frequency", unit="Hz", lo=0, hi=1e6, lo_open=True)
    f_max: float = param(400.0, "highest frequency", unit="Hz", lo=0, hi=1e6, lo_open=True)
    n_frequencies: int = param(21, "frequencies", lo=2, hi=10_000)
    incidence_min: float = param(_D(30.0), "smallest incidence", angle=True, lo=-80, hi=80)
    incidence_max: float = param(_D(60.0), "largest incidence", angle=True, lo=-80, hi=80)
    n_incidence: int = param(7, "incidence angles", lo=1, hi=1000)
    model: str = param("impedance", "cloak model", choices=PLATE_MODELS)
    works_ratio: float = param(0.6, "the cloak 'works' where s_cloak / s_object <= this", lo=0,
                               hi=1e3,
                               lo_open=True)
    sweep_method: str = param("auto", "frequency-sweep solver (acoustics.sweep)",
                              choices=SWEEP_METHODS)
    sweep_rtol: float = param(1e-6, "relative residual of the recycled sweep solves", lo=0,
                              hi=1e-2, lo_open=True)
    sweep_workers: int = param(2, "threads for the sweep's factorisations (2-core target)", lo=1,
                               hi=256)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.f_max <= self.f_min:
            raise ValueError(f"f_max = {self.f_max:g} Hz must exceed f_min = {self.f_min:g} Hz")
        if self.model == "literal_slit":
            raise ValueError("model = 'literal_slit' is a check, too costly for a sweep")


def _band_width(freqs, ratio, f0, thresh) -> float:
    """Width [Hz] of :func:`_band` (0 where the ratio at ``f0`` exceeds ``thresh``)."""
    lo, hi = _band(freqs, ratio, f0, thresh)
    return float(hi - lo) if np.isfinite(lo) else 0.0


def _band(freqs, ratio, f0, thresh):
    """Contiguous band around ``f0`` where ``ratio <= thresh`` (linear crossings) [Hz]."""
    ok = ratio <= thresh
    i0 = int(np.argmin(np.abs(freqs - f0)))
    if not ok[i0]:
        return np.nan, np.nan
    lo = i0
    while lo > 0 and ok[lo - 1]:
        lo -= 1
    hi = i0
    while hi < len(freqs) - 1 and ok[hi + 1]:
        hi += 1

    def cross(i, j):  # ratio(i) <= thresh < ratio(j)
        return freqs[i] + (thresh - ratio[i]) * (freqs[j] - freqs[i]) / (ratio[j] - ratio[i])

    f_lo = freqs[0] if lo == 0 else cross(lo, lo - 1)
    f_hi = freqs[-1] if hi == len(freqs) - 1 else cross(hi, hi + 1)
    return float(f_lo), float(f_hi)


class CloakBandwidth(Pipeline):
    name = "cloak_bandwidth"
    description = "s_object and s_cloak over 200..400 Hz and 30..60 deg incidence (one assembly)"
    Params = BandwidthParams

    def stack(self, p: BandwidthParams) -> Stack:
        """The origami Stack of the derived cloak (one Miura sheet per plate)."""
        return derive_design(p.spec()).stack

    def run(self, p: BandwidthParams, ctx: RunContext) -> PipelineResult:
        limit_meshes(not ctx.yes)  # --yes lifts the mesh-size guard (acoustics.solve)
        t0 = time.perf_counter()
        nf = min(p.n_frequencies, 3) if ctx.quick else p.n_frequencies
        na = min(p.n_incidence, 3) if ctx.quick else p.n_incidence
        freqs = np.linspace(p.f_min, p.f_max, nf)
        angles = np.linspace(p.incidence_min, p.incidence_max, na)
        ks = wavenumber(freqs)
        design = derive_design(p.spec())
        lay = p.layout()
        opts = p.options(ctx.quick)
        out, stats = {}, {}
        for name, scene in (("object", object_scene(design, lay)),
                            ("cloak", cloak_scene(design, lay, p.model))):
            out[name], st = solve_band(scene, freqs, angles, opts, p.obs_step, p.waist,
                                       method=p.sweep_method, rtol=p.sweep_rtol,
                                       workers=p.sweep_workers)
            stats[name] = {k: v for k, v in st.items() if k != "wall"}
        # speed reference: one full single-frequency solve of the cloak (mesh, assembly,
        # factorisation, metric) on the sweep's mesh, at f0 and the reference incidence
        f0 = 0.5 * (p.f_min + p.f_max)
        scene = cloak_scene(design, lay, p.model)  # built outside both timings
        t = time.perf_counter()
        one = solve_point(scene, f0, opts, p.obs_step, mesh_frequency=p.f_max,
                       k_ref=float(ks.min()))
        one_s = time.perf_counter() - t
        ratio = out["cloak"] / out["object"]
        ds = xr.Dataset(
            dict(s_object=(("frequency", "incidence"), out["object"],
                           dict(units="1", long_name="s of the bare object")),
                 s_cloak=(("frequency", "incidence"), out["cloak"],
                          dict(units="1", long_name=f"s of the cloak ({p.model})")),
                 ratio=(("frequency", "incidence"), ratio,
                        dict(units="1", long_name="s_cloak / s_object"))),
            coords=dict(frequency=("frequency", freqs, dict(units="Hz")),
                        incidence=("incidence", np.rad2deg(angles),
                                   dict(units="deg", long_name="beam incidence"))))
        iref = int(np.argmin(np.abs(angles - p.incidence)))
        ds.attrs.update(incidence_ref_deg=float(np.rad2deg(angles[iref])), model=p.model,
                        works_ratio=p.works_ratio, sweep_rtol=p.sweep_rtol,
                        time_convention=TIME_CONVENTION,
                        **{f"{n}_{k}": v for n, st in stats.items() for k, v in st.items()})
        lo, hi = _band(freqs, ratio[:, iref], f0, p.works_ratio)
        i0 = int(np.argmin(np.abs(freqs - f0)))
        sc = stats["cloak"]
        sweep_cloak = sc["setup_s"] + sc["sweep_s"] + sc["metric_s"]
        summary = dict(
            model=p.model, frequencies_hz=freqs.tolist(),
            incidence_deg=np.rad2deg(angles).round(3).tolist(),
            incidence_ref_deg=float(np.rad2deg(angles[iref])),
            ratio_at_f0=float(ratio[i0, iref]), s_object_at_f0=float(out["object"][i0, iref]),
            s_cloak_at_f0=float(out["cloak"][i0, iref]),
            band_low_hz=lo, band_high_hz=hi,
            band_width_hz=float(hi - lo) if np.isfinite(lo) else 0.0,
            band_width_hz_by_ratio={f"{r:g}": _band_width(freqs, ratio[:, iref], f0, r)
                                    for r in (0.3, 0.5, 0.6, 0.8)},  # other readings of "well"
            works_ratio=p.works_ratio,
            works_fraction=float(np.mean(ratio <= p.works_ratio)),
            ratio_mean=float(ratio.mean()), ratio_min=float(ratio.min()),
            ratio_max=float(ratio.max()),
            sweep_method=sc["method"], sweep_rtol=p.sweep_rtol, sweep_workers=p.sweep_workers,
            sweep_cloak_s=sweep_cloak, one_solve_cloak_s=one_s,
            sweep_over_one_solve=sweep_cloak / one_s,
            n_factorisations_cloak=sc["n_factorisations"],
            iterations_max_cloak=sc["iterations_max"],
            sweep_total_s=sum(st["setup_s"] + st["sweep_s"] + st["metric_s"]
                              for st in stats.values()),
            residual_max=max(st["residual_max"] for st in stats.values()),
            n_dof_cloak=sc["n_dof"], n_dof_object=stats["object"]["n_dof"],
            lu_memory_one_solve_bytes=one["memory"], s_cloak_one_solve=one["s"],
            pipeline_wall_s=time.perf_counter() - t0)
        return PipelineResult(ds, summary, dict(bandwidth=figures.bandwidth_figure(ds)))


# ----------------------------------------------------------------------- deployment
@dataclass(frozen=True)
class DeploymentParams(CloakParams):
    thetas: tuple[float, ...] = param(tuple(_D([0, 5, 10, 15, 20, 30, 45, 60, 75, 85]).tolist()),
                                      "fold angles (0 = deployed)", angle=True, lo=0, hi=90)
    model: str = param("impedance", "plate model", choices=("impedance", "impedance_slit",
                                                            "rigid"))
    works_ratio: float = param(0.6, "the cloak 'works' where s_cloak / s_object <= this", lo=0,
                               hi=1e3,
                               lo_open=True)


class CloakDeployment(Pipeline):
    name = "cloak_deployment"
    description = "s_cloak of the same Stack at fold angles between stowed and deployed"
    Params = DeploymentParams

    def stack(self, p: DeploymentParams) -> Stack:
        """The origami Stack of the derived cloak (one Miura sheet per plate)."""
        return derive_design(p.spec()).stack

    def run(self, p: DeploymentParams, ctx: RunContext) -> PipelineResult:
        limit_meshes(not ctx.yes)  # --yes lifts the mesh-size guard (acoustics.solve)
        t0 = time.perf_counter()
        thetas = np.array(sorted(p.thetas))
        if ctx.quick:
            thetas = thetas[np.linspace(0, thetas.size - 1, min(3, thetas.size)).astype(int)]
        design = derive_design(p.spec())
        lay = p.layout()
        opts = p.options(ctx.quick)
        obj = solve_point(object_scene(design, lay), p.frequency, opts, p.obs_step)
        s, spacing, tilt, length, gap, ndof, valid, why = [], [], [], [], [], [], [], []
        profiles = {}
        for th in thetas:
            lines, _, state = plate_polylines(design, float(th))
            g = _geometry_summary(design, lines)
            spacing.append(g["plate_spacing_m"])
            tilt.append(g["plate_tilt_deg"])
            length.append(float(np.sum(g["plate_lengths_m"])))
            gap.append(float(state.gaps.min()))
            profiles[float(th)] = lines[: len(lines) // 2]
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("error", category=UserWarning)
                    r = solve_point(cloak_scene(design, lay, p.model, theta=float(th),
                                             plate_volume=False), p.frequency, opts, p.obs_step)
                s.append(r["s"])
                ndof.append(r["n_dof"])
                valid.append(True)
                why.append("")
            except (ValueError, UserWarning) as exc:  # geometry the scene rejects: say so
                s.append(np.nan)
                ndof.append(0)
                valid.append(False)
                why.append(str(exc))
        s = np.array(s)
        ratio = s / obj["s"]
        ds = xr.Dataset(
            dict(s_cloak=(("theta",), s, dict(units="1",
                                               long_name=f"s of the cloak ({p.model})")),
                 ratio=(("theta",), ratio, dict(units="1", long_name="s_cloak / s_object")),
                 plate_spacing=(("theta",), np.array(spacing),
                                dict(units="m", long_name="mean normal spacing of the plates")),
                 plate_tilt=(("theta",), np.array(tilt),
                             dict(units="deg", long_name="mean tilt of the plate chords")),
                 plate_length=(("theta",), np.array(length),
                               dict(units="m", long_name="total plate profile length, half")),
                 min_gap=(("theta",), np.array(gap), dict(units="m", long_name="min clearance")),
                 valid=(("theta",), np.array(valid), dict(long_name="scene built and solved")),
                 n_dof=(("theta",), np.array(ndof), dict(units="1", long_name="DOF of the scene")),
                 s_object=((), obj["s"], dict(units="1", long_name="s of the bare object"))),
            coords=dict(theta=("theta", np.rad2deg(thetas),
                               dict(units="deg", long_name="fold angle (0 = deployed)"))))
        ds.attrs.update(model=p.model, frequency_hz=p.frequency, time_convention=TIME_CONVENTION,
                        invalid_reasons="; ".join(w for w in why if w))
        ok = np.isfinite(ratio)
        works = thetas[ok & (ratio <= p.works_ratio)]
        helps = thetas[ok & (ratio < 1.0)]
        summary = dict(
            model=p.model, frequency_hz=p.frequency, theta_deg=np.rad2deg(thetas).tolist(),
            s_cloak=[None if not np.isfinite(v) else float(v) for v in s],
            ratio=[None if not np.isfinite(v) else float(v) for v in ratio],
            s_object=obj["s"], s_cloak_deployed=float(s[0]) if thetas[0] == 0 else None,
            ratio_deployed=float(ratio[0]) if thetas[0] == 0 else None,
            theta_works_max_deg=float(np.rad2deg(works.max())) if works.size else None,
            theta_helps_max_deg=float(np.rad2deg(helps.max())) if helps.size else None,
            works_ratio=p.works_ratio, n_invalid=int(np.sum(~np.array(valid))),
            invalid_reasons=[w for w in why if w],
            plate_spacing_m=np.array(spacing).round(5).tolist(),
            plate_tilt_deg=np.array(tilt).round(3).tolist(),
            pipeline_wall_s=time.perf_counter() - t0)
        return PipelineResult(ds, summary,
                              dict(deployment=figures.deployment_figure(ds, profiles)))
