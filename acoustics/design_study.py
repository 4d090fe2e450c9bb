"""Design study of the realisable cloak: which design freedom lowers s_cloak / s_object?

The ``cloak_design`` pipeline (case ``cases/cloak_design.toml``) evaluates the
transfer-impedance plate cloak (the default, realisable model) at many
designs.  Every point derives its own geometry through the design route
(:func:`acoustics.cloak.derive_design`: plate medium from the unit-cell FEM,
the member of the 23.1-deg map family, the scale, the origami ``Stack``; the
plates come from ``stack.state(0).cross_section()``); nothing is re-typed.
The object is that design's own triangle, so each point records its object
height ``H1`` and half-base ``w`` next to ``s_object``, ``s_cloak`` and the
ratio (the cloak thickness across the plates is fixed, ``n_plates d``, so a
point that shrinks the ratio by shrinking the object says so).

Stages (``ctx.quick``: two hole diameters at the first member scale, one panel
length, no thickness or pitch line, two frequencies and two angles):

1. ``reference``: the paper-geometry design of ``acoustic_cloak`` (Miura panel
   ``reference_a``, ``reference_clearance``), for comparison.
2. ``map``: hole diameter x triangle member, ``member_c = scale * c_matched``
   (``scale = 1``: the member whose anisotropy equals the plates'), at the
   case's panel length ``a`` and ``clearance``.
3. ``lines`` through the map's best point: panel length ``a`` (how well the
   whole-panel plates fill their layer's chord), plate thickness ``t``, hole
   pitch (each with the member scale of the best point applied to its own
   matched member).
4. The overall best design: s over ``robust_frequencies`` x
   ``robust_incidences`` (one mesh for the highest frequency, one
   factorisation per frequency for every angle: :func:`acoustics.sweep.sweep`),
   s at ``fine_ppw`` (mesh convergence), and its fields for the figure.

The points are independent FEM solves of different meshes (about 1 s each on
the shared two-core machine); the object solve is reused between points with
the same triangle.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import xarray as xr

from origami_core.cases import param
from origami_core.runner import PipelineResult, RunContext

from . import figures
from .cloak import cloak_scene, derive_design, object_scene, plate_polylines
from .constants import TIME_CONVENTION, wavenumber
from .fields import GaussianBeam, WithImage, sample_fields
from .metrics import cloak_metric, observation_points
from .pipelines import _Geometry, _solve_s
from .sampling import probe_matrix
from .solve import HelmholtzSystem, mesh_for
from .sweep import sweep

__all__ = ["CloakDesignStudy", "DesignStudyParams", "evaluate_design"]

_D = np.deg2rad
_MODELS = ("impedance", "homogenised")


@dataclass(frozen=True)
class DesignStudyParams(_Geometry):
    model: str = param("impedance", "cloak model of the study", choices=_MODELS)
    reference_a: float = param(0.05, "Miura panel a of the reference (paper-geometry) design",
                               unit="m", lo=0, lo_open=True)
    reference_clearance: float = param(0.01, "plate-end clearance of the reference design",
                                       unit="m", lo=0)
    map_hole_diameters: tuple[float, ...] = param((0.006, 0.008, 0.010, 0.012),
                                                  "map: hole diameters", unit="m", lo=0,
                                                  lo_open=True)
    map_member_scales: tuple[float, ...] = param((1.0, 0.92, 1.08, 1.16),
                                                 "map: member c / c_matched", lo=0,
                                                 lo_open=True)
    line_a: tuple[float, ...] = param((0.05, 0.0125), "line: Miura panel a", unit="m", lo=0,
                                      lo_open=True)
    line_t: tuple[float, ...] = param((0.002, 0.004), "line: plate thickness", unit="m", lo=0)
    line_hole_pitch: tuple[float, ...] = param((0.04, 0.06), "line: hole pitch", unit="m",
                                               lo=0, lo_open=True)
    robust_frequencies: tuple[float, ...] = param((280.0, 290.0, 300.0, 310.0, 320.0),
                                                  "robustness: frequencies", unit="Hz", lo=0,
                                                  lo_open=True)
    robust_incidences: tuple[float, ...] = param(tuple(_D([40.0, 45.0, 50.0]).tolist()),
                                                 "robustness: incidence angles", angle=True,
                                                 lo=-80, hi=80)
    fine_ppw: float = param(14.0, "mesh-convergence check of the best design", lo=4)
    grid_step: float = param(0.05, "spacing of the field grids in the figure", unit="m", lo=0,
                             lo_open=True)


def evaluate_design(p: _Geometry, layout, opts, model: str = "impedance",
                    member_scale: float = 1.0, cache: dict | None = None,
                    grid_step: float | None = None, **spec_kw) -> dict:
    """s_object, s_cloak and the sizes of one design (``spec_kw`` override ``p``).

    ``member_scale``: the triangle member ``c = member_scale * c_matched``
    (``c_matched`` of the same plates).  ``cache`` maps a triangle to its
    object solve.  Raises ValueError when the design cannot be built (e.g. a
    layer holds no whole Miura panel).
    """
    spec = p.spec(**spec_kw)
    if member_scale != 1.0:
        c0 = derive_design(spec, build_stack=False).info["c"]
        spec = p.spec(**spec_kw, member_c=member_scale * c0)
    design = derive_design(spec, build_stack=(model == "impedance"))
    cm = design.cmap
    key = (round(cm.w, 12), round(cm.H1, 12), round(cm.H2, 12), opts)
    obj = cache.get(key) if cache is not None and grid_step is None else None
    if obj is None:
        obj = _solve_s(object_scene(design, layout), p.frequency, opts, p.obs_step,
                       grid_step=grid_step)
        if cache is not None:
            cache[key] = obj
    clk = _solve_s(cloak_scene(design, layout, model), p.frequency, opts, p.obs_step,
                   grid_step=grid_step)
    return dict(design=design, s_object=obj["s"], s_cloak=clk["s"],
                ratio=clk["s"] / obj["s"], object_height_m=cm.H1, half_base_m=cm.w,
                cloak_height_m=cm.H2, c=design.info["c"],
                impedance_ratio=design.info["impedance_ratio"], n_dof=clk["n_dof"],
                residual=max(obj["residual"], clk["residual"]), wall_s=obj["wall"] + clk["wall"],
                grids=(obj["grid"], clk["grid"]))


_KEYS = ("s_object", "s_cloak", "ratio", "object_height_m", "half_base_m", "cloak_height_m",
         "c", "impedance_ratio", "n_dof")
_ATTRS = dict(s_object=("", "s of the bare object"), s_cloak=("", "s of the cloak"),
              ratio=("", "s_cloak / s_object"), object_height_m=("m", "object height H1"),
              half_base_m=("m", "object half-base w"), cloak_height_m=("m", "cloak height H2"),
              c=("", "triangle member det A"), impedance_ratio=("", "plate / map impedance"),
              n_dof=("", "DOF of the cloak scene"))


def _row(r: dict | None) -> dict:
    return {k: (np.nan if r is None else float(r[k])) for k in _KEYS}


def _vars(rows: list[dict], dims: tuple[str, ...], shape: tuple[int, ...], prefix: str) -> dict:
    out = {}
    for k in _KEYS:
        unit, name = _ATTRS[k]
        out[f"{prefix}{k}"] = (dims, np.array([r[k] for r in rows]).reshape(shape),
                               dict(units=unit, long_name=name))
    return out


class CloakDesignStudy:
    name = "cloak_design"
    description = "design study of the transfer-impedance cloak: s_cloak / s_object per design"
    Params = DesignStudyParams

    def run(self, p: DesignStudyParams, ctx: RunContext) -> PipelineResult:
        t0 = time.perf_counter()
        lay = p.layout()
        opts = p.options(ctx.quick)
        cache: dict = {}
        failures: list[str] = []
        n = 2 if ctx.quick else None

        def ev(label, **kw):
            try:
                return evaluate_design(p, lay, opts, p.model, cache=cache, **kw)
            except ValueError as exc:  # a design the Stack or the scene rejects: say so
                failures.append(f"{label}: {exc}")
                return None

        ref = ev("reference", a=p.reference_a, clearance=p.reference_clearance)
        if ref is None:
            raise ValueError(f"the reference design cannot be built: {failures[-1]}")
        holes = list(p.map_hole_diameters)[:n]
        scales = list(p.map_member_scales)[: 1 if ctx.quick else None]
        grid = [[ev(f"map d_h={h:g}, scale={s:g}", hole_diameter=h, member_scale=s)
                 for s in scales] for h in holes]
        flat = [(r["ratio"], i, j) for i, row in enumerate(grid) for j, r in enumerate(row)
                if r is not None]
        if not flat:
            raise ValueError(f"no design of the map could be built: {failures}")
        _, ib, jb = min(flat)
        best_kw = dict(hole_diameter=holes[ib], member_scale=scales[jb])
        candidates = [(grid[ib][jb]["ratio"], "map", dict(best_kw))]
        lines = {}
        for dim, values in (("a", p.line_a), ("t", p.line_t), ("hole_pitch", p.line_hole_pitch)):
            values = list(values)[: (1 if dim == "a" else 0) if ctx.quick else None]
            rs = [ev(f"line {dim}={v:g}", **{**best_kw, dim: v}) for v in values]
            lines[dim] = (values, rs)
            candidates += [(r["ratio"], f"line {dim}", {**best_kw, dim: v})
                           for v, r in zip(values, rs, strict=True) if r is not None]
        ratio_best, stage, kw_best = min(candidates, key=lambda c: c[0])
        step = p.grid_step * (2 if ctx.quick else 1)
        best = evaluate_design(p, lay, opts, p.model, grid_step=step, **kw_best)
        design = best["design"]
        robust = self._robustness(p, ctx, design, lay, opts)
        fine_opts = p.options(False, ppw=(10.0 if ctx.quick else p.fine_ppw),
                              h_plate=p.h_plate * opts.ppw / (10.0 if ctx.quick
                                                              else p.fine_ppw))
        fine = evaluate_design(p, lay, fine_opts, p.model, **kw_best)

        spec = design.spec
        summary = dict(
            model=p.model, frequency_hz=p.frequency,
            incidence_deg=float(np.rad2deg(p.incidence)), ppw=opts.ppw,
            reference_ratio=ref["ratio"], reference_s_object=ref["s_object"],
            reference_s_cloak=ref["s_cloak"], reference_object_height_m=ref["object_height_m"],
            reference_half_base_m=ref["half_base_m"],
            best_ratio=best["ratio"], best_s_object=best["s_object"],
            best_s_cloak=best["s_cloak"], best_stage=stage,
            best_object_height_m=best["object_height_m"], best_half_base_m=best["half_base_m"],
            best_cloak_height_m=best["cloak_height_m"], best_c=best["c"],
            best_impedance_ratio=best["impedance_ratio"],
            best_member_scale=kw_best["member_scale"],
            best_spec=dict(a=spec.a, clearance=spec.clearance, t=spec.t,
                           hole_diameter=spec.hole_diameter, hole_pitch=spec.hole_pitch,
                           member_c=spec.member_c, n_plates=spec.n_plates, d=spec.d),
            best_reaches_target=bool(best["ratio"] <= 0.3),
            map_best_ratio=float(grid[ib][jb]["ratio"]),
            map_ratio_min=float(min(flat)[0]), map_ratio_max=float(max(flat)[0]),
            n_points=1 + sum(len(r) for r in grid) + sum(len(v[0]) for v in lines.values()),
            n_failed=len(failures), failures=failures,
            robust_ratio_min=float(np.nanmin(robust["ratio"])),
            robust_ratio_max=float(np.nanmax(robust["ratio"])),
            robust_ratio_at_f0=float(robust["ratio_f0"]),
            robust_frequencies_hz=robust["freqs"].tolist(),
            robust_incidences_deg=np.rad2deg(robust["angles"]).round(3).tolist(),
            fine_ppw=fine_opts.ppw, fine_ratio=fine["ratio"], fine_s_object=fine["s_object"],
            fine_s_cloak=fine["s_cloak"],
            mesh_change_ratio=abs(fine["ratio"] - best["ratio"]) / fine["ratio"],
            mesh_change_s_cloak=abs(fine["s_cloak"] - best["s_cloak"]) / fine["s_cloak"],
            mesh_change_s_object=abs(fine["s_object"] - best["s_object"]) / fine["s_object"],
            residual_max=max(best["residual"], fine["residual"]),
        )
        ds = self._dataset(p, grid, holes, scales, lines, robust, best, ref)
        lines_xy, _, _ = plate_polylines(design) if design.stack is not None else ([], [], None)
        fields = self._fields(p, best, design)
        summary["pipeline_wall_s"] = time.perf_counter() - t0
        figs = dict(design_map=figures.design_map_figure(ds, summary),
                    best_fields=figures.fields_figure(fields, design, lines_xy))
        return PipelineResult(ds, summary, figs)

    def _robustness(self, p, ctx, design, lay, opts):
        """s_object and s_cloak of ``design`` over the robustness frequencies and angles."""
        freqs = np.array(sorted(p.robust_frequencies))
        angles = np.array(p.robust_incidences)
        if ctx.quick:  # the lowest frequency and the one nearest f0; two angles
            freqs = np.unique(freqs[[0, int(np.argmin(np.abs(freqs - p.frequency)))]])
            angles = angles[:2]
        ks = wavenumber(freqs)
        bgs = [WithImage(GaussianBeam(a, p.waist)) for a in angles]
        out = {}
        for name, scene in (("object", object_scene(design, lay)),
                            ("cloak", cloak_scene(design, lay, p.model))):
            system = HelmholtzSystem(mesh_for(scene, freqs.max(), opts), opts, float(ks.min()))
            x, y = observation_points(scene.observation, p.obs_step)
            P, valid = probe_matrix(system, x, y)
            if not valid.all():
                raise ValueError("observation region leaves the fluid domain")
            r = sweep(system, ks, bgs, P, method="direct")
            refl = sample_fields(x, 2.0 * bgs[0].ground - y, ks, [b.field for b in bgs])[0]
            out[name] = np.array([[cloak_metric(r.values[i, j], refl[i, :, j])
                                   for j in range(angles.size)] for i in range(freqs.size)])
        ratio = out["cloak"] / out["object"]
        i0 = int(np.argmin(np.abs(freqs - p.frequency)))
        j0 = int(np.argmin(np.abs(angles - p.incidence)))
        return dict(freqs=freqs, angles=angles, s_object=out["object"], s_cloak=out["cloak"],
                    ratio=ratio, ratio_f0=ratio[i0, j0])

    def _dataset(self, p, grid, holes, scales, lines, robust, best, ref):
        rows = [_row(r) for row in grid for r in row]
        data = _vars(rows, ("hole_diameter", "member_scale"), (len(holes), len(scales)), "map_")
        coords = dict(hole_diameter=("hole_diameter", np.array(holes), dict(units="m")),
                      member_scale=("member_scale", np.array(scales),
                                    dict(long_name="c / c_matched")))
        for dim, (values, rs) in lines.items():
            cd = f"line_{dim}"
            coords[cd] = (cd, np.array(values), dict(units="m"))
            data.update(_vars([_row(r) for r in rs], (cd,), (len(values),), f"{cd}_"))
        coords.update(robust_frequency=("robust_frequency", robust["freqs"], dict(units="Hz")),
                      robust_incidence=("robust_incidence", robust["angles"], dict(units="rad")))
        for k in ("s_object", "s_cloak", "ratio"):
            data[f"robust_{k}"] = (("robust_frequency", "robust_incidence"), robust[k],
                                   dict(long_name=f"{k} of the best design"))
        ds = xr.Dataset(data, coords=coords)
        ds.attrs.update(model=p.model, frequency_hz=p.frequency, time_convention=TIME_CONVENTION,
                        best_ratio=best["ratio"], reference_ratio=ref["ratio"])
        return ds

    def _fields(self, p, best, design):
        """Ground / object / cloak fields of the best design (for :func:`fields_figure`)."""
        go, gc = best["grids"]
        X, Y = np.meshgrid(go.x.values, go.y.values)
        scene = object_scene(design, p.layout())
        k = wavenumber(p.frequency)
        ground = scene.background(X, Y, k)
        return xr.Dataset(
            dict(p_total=(("scene", "y", "x"),
                          np.array([ground, go.p_total.values, gc.p_total.values])),
                 p_incident=(("y", "x"), scene.incident(X, Y, k)),
                 s_scene=(("scene",), np.array([0.0, best["s_object"], best["s_cloak"]]))),
            coords=dict(scene=["ground", "object", "cloak"], x=go.x, y=go.y),
            attrs=dict(frequency_hz=p.frequency, incidence_deg=float(np.rad2deg(p.incidence))))
