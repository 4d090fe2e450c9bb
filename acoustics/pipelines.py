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
    ACRYLIC_THICKNESSES,
    ARRANGEMENTS,
    PLATE_MODELS,
    READING_2D,
    cloak_scene,
    derive_design,
    object_scene,
    plate_polylines,
)
from .constants import C0, TIME_CONVENTION, wavenumber
from .design import equivalent_slit_width, slit_inertance
from .evaluate import (
    Detector,
    ObjectCache,
    band_ratio,
    band_summary,
    detector_scores,
    point_ratio,
    solve_band,
    solve_point,
)
from .metrics import SECTORS, circle_points, pattern_radius
from .params import CloakParams
from .plates import PLATE_MATERIALS, PLATE_MOTIONS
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
    band_f_min: float = param(250.0, "band scores: lowest frequency (f0 - 50 Hz)", unit="Hz",
                              lo=0, hi=1e6, lo_open=True)
    band_f_max: float = param(350.0, "band scores: highest frequency (f0 + 50 Hz)", unit="Hz",
                              lo=0, hi=1e6, lo_open=True)
    band_n_frequencies: int = param(5, "band scores: frequencies (quick: 2, the ends)", lo=1,
                                    hi=1000)
    band_incidence_min: float = param(_D(35.0), "band scores: smallest incidence", angle=True,
                                      lo=-80, hi=80)
    band_incidence_max: float = param(_D(55.0), "band scores: largest incidence", angle=True,
                                      lo=-80, hi=80)
    band_n_incidence: int = param(5, "band scores: incidences (quick: 2, the ends)", lo=1,
                                  hi=1000)
    pattern_fraction: float = param(0.5, "pattern circle: this fraction of the way from the "
                                    "cloak's circumscribed radius to the nearest box edge",
                                    lo=0, hi=1, lo_open=True, hi_open=True)
    pattern_samples: int = param(256, "samples of u on the pattern half circle", lo=16,
                                 hi=100_000)
    reading2d_thicknesses: tuple[float, ...] = param(
        ACRYLIC_THICKNESSES, "2-D reading: plate thicknesses of the ratio-vs-thickness line "
        "(the paper prints none: 1.5 mm, its one printed acrylic thickness, to 6 mm; quick: "
        "the case's t and the last)", unit="m", lo=0, hi=0.05, lo_open=True)
    variant_materials: tuple[str, ...] = param(tuple(PLATE_MATERIALS), "plate materials of "
                                               "the material x motion table (quick: the "
                                               "first)", choices=None)
    variant_motions: tuple[str, ...] = param(("limp", "flexural"), "plate motions of the "
                                             "material x motion table (quick: the first)",
                                             choices=None)
    compare_arrangements: tuple[str, ...] = param(("chevron",), "other plate arrangements "
                                                  "solved beside the case's (band scores "
                                                  "too)", choices=None)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.band_f_max < self.band_f_min:
            raise ValueError(f"band_f_max = {self.band_f_max:g} Hz must not be below band_f_min "
                             f"= {self.band_f_min:g} Hz")
        if self.band_incidence_max < self.band_incidence_min:
            raise ValueError("band_incidence_max_deg must not be below band_incidence_min_deg")
        bad = [m for m in self.models if m not in PLATE_MODELS]
        if bad:
            raise ValueError(f"models: {bad} not among {', '.join(PLATE_MODELS)}")
        for name, vals, allowed in (("variant_materials", self.variant_materials,
                                     tuple(PLATE_MATERIALS)),
                                    ("variant_motions", self.variant_motions, PLATE_MOTIONS),
                                    ("compare_arrangements", self.compare_arrangements,
                                     ARRANGEMENTS)):
            bad = [v for v in vals if v not in allowed]
            if bad:
                raise ValueError(f"{name}: {bad} not among {', '.join(allowed)}")
        if self.opening != "hole":
            raise ValueError(f"opening = {self.opening!r}: acoustic_cloak's own cloak is the "
                             "physical one (opening = 'hole'); it derives the 2-D slit reading "
                             "itself")
        if self.default_model not in self.models:
            raise ValueError(f"default_model = {self.default_model!r} must be one of models")

    def band(self, quick: bool) -> tuple[np.ndarray, np.ndarray]:
        """Band frequencies [Hz] and incidences [rad] of the band scores (quick: the ends)."""
        nf, na = ((min(self.band_n_frequencies, 2), min(self.band_n_incidence, 2)) if quick
                  else (self.band_n_frequencies, self.band_n_incidence))
        return (np.linspace(self.band_f_min, self.band_f_max, nf),
                np.linspace(self.band_incidence_min, self.band_incidence_max, na))

    def detector(self, design) -> Detector:
        """Pattern circle and sectors for ``design``: the circle encloses both cloak halves
        (circumscribed radius max(w, H2) about the origin) inside the physical box."""
        r_s = float(max(design.cmap.w, design.cmap.H2))
        box = self.layout().box(design)
        return Detector(pattern_radius(box, r_s, self.pattern_fraction), r_s, self.incidence,
                        n_circle=self.pattern_samples)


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
        det = p.detector(design)
        obj = solve_point(object_scene(design, lay), f, opts, p.obs_step, grid_step=step,
                          detector=det)
        summary.update(s_object=obj["s"], n_dof_object=obj["n_dof"], wall_object_s=obj["wall"],
                       residual_object=obj["residual"])
        grids = {"object": obj["grid"]}
        solved = {"object": obj}
        for m in models:
            o = opts if m != "literal_slit" else p.options(ctx.quick, h_plate=p.literal_h_plate)
            want = step if m in (p.default_model, "ideal") else None
            r = solve_point(cloak_scene(design, lay, m), f, o, p.obs_step, grid_step=want,
                            detector=det)
            solved[m] = r
            summary.update({f"s_cloak_{m}": r["s"], f"n_dof_{m}": r["n_dof"],
                            f"wall_{m}_s": r["wall"], f"residual_{m}": r["residual"],
                            f"lu_memory_{m}_bytes": r["memory"]})
            if m == p.default_model:
                grids["cloak"] = r["grid"]
            if m == "ideal":
                grids["ideal"] = r["grid"]
        scores = detector_scores(solved, det)
        summary.update(self._detector_summary(scores, det, models, p.default_model))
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
        t_band = time.perf_counter()
        freqs, angles = p.band(ctx.quick)
        band_objects = ObjectCache()  # the chevron cloak covers the same triangle
        bands = {"physical": band_ratio(design, lay, p.default_model, freqs, angles, opts,
                                        p.obs_step, band_objects)["ratio"]}
        b = band_summary(bands["physical"])
        summary.update(band_mean_ratio=b["mean"], band_worst_ratio=b["worst"],
                       band_best_ratio=b["best"], band_frequencies_hz=freqs.tolist(),
                       band_incidences_deg=np.rad2deg(angles).round(6).tolist(),
                       wall_band_physical_s=time.perf_counter() - t_band)
        t_more = time.perf_counter()
        more, more_bands, s_obj2d = self._reading2d(p, ctx, lay, freqs, angles)
        summary.update(more)
        bands.update(more_bands)
        summary["wall_reading2d_s"] = time.perf_counter() - t_more
        for arr in p.compare_arrangements:
            if arr == p.arrangement:
                continue
            d_arr = derive_design(p.spec(arrangement=arr))
            scene = cloak_scene(d_arr, lay, p.default_model)
            r = solve_point(scene, f, opts, p.obs_step)["s"]
            summary.update({f"ratio_{arr}": r / obj["s"],
                            f"n_plates_{arr}": len(plate_polylines(d_arr)[0]),
                            f"n_links_{arr}": len(d_arr.stack.sites)})
            if not ctx.quick:  # the quick run keeps to the cloaks of the keys
                bands[arr] = band_ratio(d_arr, lay, p.default_model, freqs, angles, opts,
                                        p.obs_step, band_objects)["ratio"]
                b = band_summary(bands[arr])
                summary.update({f"band_mean_ratio_{arr}": b["mean"],
                                f"band_worst_ratio_{arr}": b["worst"]})
        t_var = time.perf_counter()
        summary["plate_variants"] = self._plate_variants(p, ctx, lay, obj["s"], s_obj2d)
        summary["wall_plate_variants_s"] = time.perf_counter() - t_var
        summary["wall_readings_s"] = time.perf_counter() - t_more
        scan = self._scan(p, ctx, lay, opts)
        if scan is not None:
            summary.update(scan_best_ratio=float(np.nanmin(scan["ratio_all"])),
                           scan_best=scan["best"])
        ds = self._dataset(grids, summary, models, p, design, lay)
        ds = xr.merge([ds, self._detector_dataset(scores, det, design, lay, p, solved),
                       self._band_dataset(bands, freqs, angles)], compat="override")
        figs = dict(fields=figures.fields_figure(ds, design, lines),
                    geometry=figures.geometry_figure(design, lines, holes, summary),
                    models=figures.models_figure(summary, models),
                    pattern=figures.pattern_figure(ds, summary),
                    sectors=figures.sectors_figure(ds, summary),
                    readings=figures.readings_figure(summary))
        if scan is not None:
            figs["design_scan"] = figures.scan_figure(scan["ds"])
            ds = xr.merge([ds, scan["ds"]], compat="override")
        summary["pipeline_wall_s"] = time.perf_counter() - t0
        return PipelineResult(ds, summary, figs)

    def _reading2d(self, p, ctx, lay, freqs, angles) -> tuple[dict, dict, float]:
        """The paper-2D reading (``acoustics.cloak.READING_2D``, docs/acoustics_readings.md):
        the slit-matched triangle with the openings as 8 mm slits on nine chevron plates,
        resolved (``literal_slit``), as their zero-thickness impedance twin, and as the
        design's 3 mm impedance plates;
        its own object; the 300 Hz point, the detector scores, the band, and the ratio
        against the plate thickness (impedance model, 300 Hz: the thickness is not printed,
        so it is shown, never chosen).  Returns (summary keys, band ratios, s_object)."""
        f, opts = p.frequency, p.options(ctx.quick)
        lit = p.options(ctx.quick, h_plate=p.literal_h_plate)
        d2 = derive_design(p.spec(**READING_2D))
        det = p.detector(d2)
        obj = solve_point(object_scene(d2, lay), f, opts, p.obs_step, detector=det)
        spec = d2.spec
        ell0 = slit_inertance(0.0, spec.hole_diameter, spec.hole_pitch)
        scenes = dict(literal_slit=(cloak_scene(d2, lay, "literal_slit"), lit),
                      twin=(cloak_scene(d2, lay, "impedance", plate_volume=False, ell=ell0),
                            opts),
                      impedance=(cloak_scene(d2, lay, "impedance"), opts))
        res = {"object": obj}
        res.update({name: solve_point(scene, f, o, p.obs_step, detector=det)
                    for name, (scene, o) in scenes.items()})
        sc = detector_scores(res, det)
        out = dict(ratio_reading2d=res["literal_slit"]["s"] / obj["s"],
                   ratio_reading2d_twin=res["twin"]["s"] / obj["s"],
                   ratio_reading2d_impedance=res["impedance"]["s"] / obj["s"],
                   s_object_reading2d=obj["s"], s_cloak_reading2d=res["literal_slit"]["s"],
                   s_cloak_reading2d_twin=res["twin"]["s"],
                   s_cloak_reading2d_impedance=res["impedance"]["s"],
                   reading2d_twin_ell_m=ell0,
                   n_dof_reading2d=res["literal_slit"]["n_dof"],
                   specular_ratio_reading2d=sc["literal_slit"]["specular_ratio"],
                   backscatter_ratio_reading2d=sc["literal_slit"]["backscatter_ratio"],
                   echo_reduction_dB_reading2d=sc["literal_slit"]["echo_reduction_dB"],
                   reading2d_design=dict(
                       c=d2.info["c"], w=d2.cmap.w, H1=d2.cmap.H1, H2=d2.cmap.H2,
                       plate_anisotropy=d2.plates.anisotropy, ell_slit_m=d2.plates.ell,
                       impedance_ratio=d2.info["impedance_ratio"],
                       rho_ratio=d2.info["rho_ratio"], a=p.a, t=p.t,
                       arrangement=d2.spec.arrangement, n_plates=len(plate_polylines(d2)[0]),
                       n_links=len(d2.stack.sites)))
        bo = solve_band(object_scene(d2, lay), freqs, angles, opts, p.obs_step, p.waist)[0]
        # resolved slits over the band in the full run; quick: their zero-thickness impedance
        # twin stands in (1.5 % apart on chevron plates, docs/acoustics_readings.md), and
        # band_model_reading2d says which
        band_model = "twin" if ctx.quick else "literal_slit"
        todo = (("reading2d", band_model),) + ((("reading2d_impedance", "impedance"),)
                                                if not ctx.quick else ())  # quick: skipped
        bands = {name: solve_band(scenes[model][0], freqs, angles, scenes[model][1],
                                  p.obs_step, p.waist)[0] / bo for name, model in todo}
        out["band_model_reading2d"] = band_model
        for name in bands:
            b = band_summary(bands[name])
            out.update({f"band_mean_ratio_{name}": b["mean"],
                        f"band_worst_ratio_{name}": b["worst"]})
        ts = list(p.reading2d_thicknesses)
        ts = sorted({p.t, ts[-1]}) if ctx.quick else ts  # quick: the case's t and the last
        line = []
        for t in ts:
            if np.isclose(t, p.t, rtol=0.0, atol=1e-12):  # the reading's own t: solved above
                line.append((t, out["ratio_reading2d_impedance"], d2.cmap.H1, d2.info["c"],
                             d2.info["impedance_ratio"]))
                continue
            dt = derive_design(p.spec(**READING_2D, t=t))
            r = point_ratio(dt, lay, "impedance", f, opts, p.obs_step)["ratio"]
            line.append((t, r, dt.cmap.H1, dt.info["c"], dt.info["impedance_ratio"]))
        out.update(reading2d_thickness_m=[r[0] for r in line],
                   reading2d_ratio_vs_thickness=[r[1] for r in line],
                   reading2d_H1_vs_thickness_m=[r[2] for r in line],
                   reading2d_c_vs_thickness=[r[3] for r in line],
                   reading2d_impedance_ratio_vs_thickness=[r[4] for r in line])
        return out, bands, obj["s"]

    def _plate_variants(self, p, ctx, lay, s_object, s_obj2d) -> dict:
        """s_cloak / s_object at 300 Hz of both cloaks (impedance model) for each plate
        material x motion (acoustics.plates); the triangles do not change (designed for
        rigid plates), so each cloak's object solve is reused (quick: the first material
        and motion, the 2-D reading only)."""
        f, opts = p.frequency, p.options(ctx.quick)
        mats = list(p.variant_materials)[: 1 if ctx.quick else None]
        mots = list(p.variant_motions)[: 1 if ctx.quick else None]
        cloaks = (("physical", {}, s_object),
                  ("reading2d", READING_2D, s_obj2d))
        out = {}
        for mat in mats:
            for mot in mots:
                row = {}
                for name, kw, so in cloaks[1:] if ctx.quick else cloaks:
                    d = derive_design(p.spec(plate_material=mat, plate_motion=mot, **kw))
                    row[name] = solve_point(cloak_scene(d, lay, "impedance"), f, opts,
                                            p.obs_step)["s"] / so
                out[f"{mat}/{mot}"] = row
        return out

    @staticmethod
    def _detector_summary(scores, det, models, default) -> dict:
        """Summary keys of the detector scores: the physical (default-model) cloak's at the
        top level, every model's in ``detector_models``."""
        phys, ob = scores[default], scores["object"]
        out = dict(specular_ratio=phys["specular_ratio"],
                   backscatter_ratio=phys["backscatter_ratio"],
                   echo_reduction_dB=phys["echo_reduction_dB"],
                   backscatter_reduction_dB=phys["backscatter_reduction_dB"],
                   s_object_specular=ob["s_specular"], s_object_backscatter=ob["s_backscatter"],
                   s_cloak_specular=phys["s_specular"], s_cloak_backscatter=phys["s_backscatter"],
                   echo_object=ob["echo"], echo_cloak=phys["echo"],
                   specular_lobe_object=ob["specular_lobe"],
                   specular_lobe_cloak=phys["specular_lobe"],
                   pattern_radius_m=det.radius, pattern_scatter_radius_m=det.r_scatter,
                   echo_direction_deg=float(np.rad2deg(det.echo_angle)),
                   sector_points=ob["n_points"])
        out["detector_models"] = {m: {k: scores[m][k] for k in ("specular_ratio",
                                                                 "backscatter_ratio",
                                                                 "echo_reduction_dB",
                                                                 "backscatter_reduction_dB")}
                                  for m in models}
        return out

    @staticmethod
    def _detector_dataset(scores, det, design, lay, p, solved) -> xr.Dataset:
        """Far-field patterns, the fields on the pattern circle and the sector s of the
        ground (zero: the background is the exact flat-ground solution), the object and
        the physical cloak."""
        k = wavenumber(p.frequency)
        cx, cy, cphi = circle_points(det.radius, det.n_circle, ground=True)
        scene0 = object_scene(design, lay)
        refl = scene0.background(cx, cy, k) - scene0.incident(cx, cy, k)
        names = {"ground": None, "object": "object", "cloak": p.default_model}
        ff = [np.zeros(det.n_pattern, complex) if n is None else scores[n]["pattern"]
              for n in names.values()]
        circ = [refl if n is None else refl + solved[n]["detector"]["circle_u"]
                for n in names.values()]
        sec = [[0.0] * len(SECTORS) if n is None else [scores[n][f"s_{q}"] for q in SECTORS]
               for n in names.values()]
        ds = xr.Dataset(
            dict(far_field=(("pattern_scene", "pattern_angle"), np.array(ff),
                            dict(units="Pa", long_name="far-field pattern F of p_scene - "
                                 "p_ground (|u| ~ |F| sqrt(2 / (pi k r)))")),
                 p_reflected_circle=(("pattern_scene", "circle_angle"), np.array(circ),
                                     dict(units="Pa", long_name="p_scene - p_incident on the "
                                          "pattern circle")),
                 s_sector=(("pattern_scene", "sector"), np.array(sec),
                           dict(units="1", long_name="s of each sector (whole-region "
                                "reference)"))),
            coords=dict(pattern_scene=list(names), sector=list(SECTORS),
                        pattern_angle=("pattern_angle", np.rad2deg(det.pattern_angles),
                                       dict(units="deg", long_name="direction from +x")),
                        circle_angle=("circle_angle", np.rad2deg(cphi),
                                      dict(units="deg", long_name="direction from +x"))))
        for v in ("far_field", "p_reflected_circle"):  # variable attrs survive the merge
            ds[v].attrs.update(pattern_radius_m=det.radius,
                               echo_direction_deg=float(np.rad2deg(det.echo_angle)),
                               specular_direction_deg=float(np.rad2deg(det.specular_angle)))
        return ds

    @staticmethod
    def _band_dataset(bands, freqs, angles) -> xr.Dataset:
        """s_cloak / s_object of every reported cloak over the band."""
        return xr.Dataset(
            dict(band_ratio=(("band_cloak", "band_frequency", "band_incidence"),
                             np.array(list(bands.values())),
                             dict(units="1", long_name="s_cloak / s_object over the band"))),
            coords=dict(band_cloak=list(bands),
                        band_frequency=("band_frequency", freqs, dict(units="Hz")),
                        band_incidence=("band_incidence", np.rad2deg(angles),
                                        dict(units="deg", long_name="beam incidence"))))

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
