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

Stages (``ctx.quick``: one map point, no lines, the first two candidates, a
2 x 2 band, mesh check ppw 8 -> 10 of the best design only):

1. ``reference``: the paper-geometry design of ``acoustic_cloak`` (Miura panel
   ``reference_a``, ``reference_clearance``), for comparison.
2. ``map``: hole diameter x triangle member, ``member_c = scale * c_matched``
   (``scale = 1``: the member whose anisotropy equals the plates'), at the
   case's panel length ``a`` and ``clearance``.
3. ``lines`` through the map's best point: panel length ``a`` (how well the
   whole-panel plates fill their layer's chord), plate thickness ``t``, hole
   pitch (each with the member scale of the best point applied to its own
   matched member).
4. ``candidates``: explicit designs (``candidate_*``: t, hole diameter, pitch,
   member scale), e.g. the optima of :mod:`acoustics.design_search`.
5. The best design (lowest ratio at ``frequency``, ``incidence`` over stages
   1-4) and every candidate over ``robust_frequencies`` x ``robust_incidences``
   (one mesh for the highest frequency, one factorisation per frequency for
   every angle: :func:`acoustics.evaluate.band_ratio`); the most robust design (the
   lowest worst case over that band); both at ``ppw`` and ``fine_ppw`` (mesh
   convergence); the best design's fields for the figure.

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
from origami_core.pipeline import Pipeline, PipelineResult, RunContext
from origami_core.stack import Stack

from . import figures
from .cloak import derive_design, object_scene, plate_polylines
from .constants import TIME_CONVENTION, wavenumber
from .design_figures import candidates_figure
from .evaluate import ObjectCache, band_ratio, point_ratio, solve_band
from .params import CloakParams
from .solve import limit_meshes

__all__ = ["CloakDesignStudy", "DesignStudyParams", "evaluate_design"]

_D = np.deg2rad
_MODELS = ("impedance", "homogenised")


@dataclass(frozen=True)
class DesignStudyParams(CloakParams):
    model: str = param("impedance", "cloak model of the study", choices=_MODELS)
    reference_a: float = param(0.05, "Miura panel a of the reference (paper-geometry) design",
                               unit="m", lo=0, hi=100.0, lo_open=True)
    reference_clearance: float = param(0.01, "plate-end clearance of the reference design",
                                       unit="m", lo=0, hi=100.0)
    map_hole_diameters: tuple[float, ...] = param((0.006, 0.008, 0.010, 0.012),
                                                  "map: hole diameters", unit="m", lo=0, hi=100.0,
                                                  lo_open=True)
    map_member_scales: tuple[float, ...] = param((1.0, 0.92, 1.08, 1.16),
                                                 "map: member c / c_matched", lo=0, hi=100.0,
                                                 lo_open=True)
    line_a: tuple[float, ...] = param((0.05, 0.0125), "line: Miura panel a", unit="m", lo=0,
                                      hi=100.0,
                                      lo_open=True)
    line_t: tuple[float, ...] = param((0.002, 0.004), "line: plate thickness", unit="m", lo=0,
                                      hi=100.0)
    line_hole_pitch: tuple[float, ...] = param((0.04, 0.06), "line: hole pitch", unit="m",
                                               lo=0, hi=100.0, lo_open=True)
    robust_frequencies: tuple[float, ...] = param((280.0, 290.0, 300.0, 310.0, 320.0),
                                                  "robustness: frequencies", unit="Hz", lo=0,
                                                  hi=1e6,
                                                  lo_open=True)
    robust_incidences: tuple[float, ...] = param(tuple(_D([40.0, 45.0, 50.0]).tolist()),
                                                 "robustness: incidence angles", angle=True,
                                                 lo=-80, hi=80)
    oos_frequencies: tuple[float, ...] = param((250.0, 275.0, 300.0, 325.0, 350.0),
                                               "out-of-sample band: frequencies (f0 +- 50 Hz)",
                                               unit="Hz", lo=0, hi=1e6, lo_open=True)
    oos_incidences: tuple[float, ...] = param(tuple(_D([35.0, 45.0, 55.0]).tolist()),
                                              "out-of-sample band: incidence angles",
                                              angle=True, lo=-80, hi=80)
    candidate_labels: tuple[str, ...] = param((), "candidates: names of explicit designs "
                                              "(e.g. from cloak_design_search)")
    candidate_t: tuple[float, ...] = param((), "candidates: plate thickness", unit="m", lo=0,
                                           hi=100.0,
                                           lo_open=True)
    candidate_hole_diameter: tuple[float, ...] = param((), "candidates: hole diameter",
                                                       unit="m", lo=0, hi=100.0, lo_open=True)
    candidate_hole_pitch: tuple[float, ...] = param((), "candidates: hole pitch", unit="m",
                                                    lo=0, hi=100.0, lo_open=True)
    candidate_member_scale: tuple[float, ...] = param((), "candidates: member c / c_matched",
                                                      lo=0, hi=100.0, lo_open=True)
    fine_ppw: tuple[float, ...] = param((14.0, 18.0), "mesh-convergence levels of the best "
                                        "and the most robust design (after ppw)", lo=4, hi=1000.0)
    grid_step: float = param(0.05, "spacing of the field grids in the figure", unit="m", lo=0,
                             hi=100.0,
                             lo_open=True)


def evaluate_design(p: CloakParams, layout, opts, model: str = "impedance",
                    member_scale: float = 1.0, cache: ObjectCache | None = None,
                    grid_step: float | None = None, **spec_kw) -> dict:
    """s_object, s_cloak and the sizes of one design (``spec_kw`` override ``p``).

    ``member_scale``: the triangle member ``c = member_scale * c_matched``
    (``c_matched`` of the same plates).  ``cache`` maps a triangle to its
    object solve.  Raises ValueError when the design cannot be built (e.g. a
    layer holds no whole Miura panel).
    """
    spec = p.spec(**spec_kw) if member_scale == 1.0 else p.member_spec(member_scale,
                                                                        **spec_kw)[0]
    design = derive_design(spec, build_stack=(model == "impedance"))
    cm = design.cmap
    r = point_ratio(design, layout, model, p.frequency, opts, p.obs_step, cache=cache,
                    grid_step=grid_step)
    return dict(design=design, s_object=r["s_object"], s_cloak=r["s_cloak"],
                ratio=r["ratio"], object_height_m=cm.H1, half_base_m=cm.w,
                cloak_height_m=cm.H2, c=design.info["c"],
                impedance_ratio=design.info["impedance_ratio"], n_dof=r["n_dof"],
                residual=r["residual"], wall_s=r["wall"], grids=r["grids"])


_KEYS = ("s_object", "s_cloak", "ratio", "object_height_m", "half_base_m", "cloak_height_m",
         "c", "impedance_ratio", "n_dof")
_ATTRS = dict(s_object=("1", "s of the bare object"), s_cloak=("1", "s of the cloak"),
              ratio=("1", "s_cloak / s_object"), object_height_m=("m", "object height H1"),
              half_base_m=("m", "object half-base w"), cloak_height_m=("m", "cloak height H2"),
              c=("1", "triangle member det A"), impedance_ratio=("1", "plate / map impedance"),
              n_dof=("1", "DOF of the cloak scene"))


def _row(r: dict | None) -> dict:
    return {k: (np.nan if r is None else float(r[k])) for k in _KEYS}


def _num(r: dict | None, k: str) -> float:
    return np.nan if r is None else float(r[k])


def _describe(r: dict, prefix: str) -> dict:
    """Headline numbers and the spec of one evaluated design, keys ``<prefix>_...``."""
    spec = r["design"].spec
    out = {f"{prefix}_{k}": float(r[k]) for k in ("ratio", "s_object", "s_cloak",
                                                   "object_height_m", "half_base_m",
                                                   "cloak_height_m", "c", "impedance_ratio")}
    out[f"{prefix}_spec"] = dict(a=spec.a, clearance=spec.clearance, t=spec.t,
                                 hole_diameter=spec.hole_diameter, hole_pitch=spec.hole_pitch,
                                 member_c=spec.member_c, n_plates=spec.n_plates, d=spec.d)
    return out


def _candidates(p: DesignStudyParams) -> list[tuple[str, dict]]:
    """The explicit candidate designs of the case: (label, evaluate_design keywords)."""
    cols = dict(t=p.candidate_t, hole_diameter=p.candidate_hole_diameter,
                hole_pitch=p.candidate_hole_pitch, member_scale=p.candidate_member_scale)
    n = len(p.candidate_labels)
    for k, v in cols.items():
        if len(v) != n:
            raise ValueError(f"candidate_{k} has {len(v)} entries, candidate_labels has {n}: "
                             "give one value per candidate")
    return [(lab, {k: v[i] for k, v in cols.items()}) for i, lab in enumerate(p.candidate_labels)]


def _vars(rows: list[dict], dims: tuple[str, ...], shape: tuple[int, ...], prefix: str) -> dict:
    out = {}
    for k in _KEYS:
        unit, name = _ATTRS[k]
        out[f"{prefix}{k}"] = (dims, np.array([r[k] for r in rows]).reshape(shape),
                               dict(units=unit, long_name=name))
    return out


class CloakDesignStudy(Pipeline):
    name = "cloak_design"
    description = "design study of the transfer-impedance cloak: s_cloak / s_object per design"
    Params = DesignStudyParams

    def stack(self, p: DesignStudyParams) -> Stack:
        """The origami Stack of the case's base design (one Miura sheet per plate)."""
        return derive_design(p.spec()).stack

    def run(self, p: DesignStudyParams, ctx: RunContext) -> PipelineResult:
        limit_meshes(not ctx.yes)  # --yes lifts the mesh-size guard (acoustics.solve)
        t0 = time.perf_counter()
        lay = p.layout()
        opts = p.options(ctx.quick)
        cache = ObjectCache()
        failures: list[str] = []
        cands = _candidates(p)[: 2 if ctx.quick else None]

        def ev(label, **kw):
            ctx.stage(label)
            try:
                return evaluate_design(p, lay, opts, p.model, cache=cache, **kw)
            except ValueError as exc:  # a design the Stack or the scene rejects: say so
                failures.append(f"{label}: {exc}")
                return None

        ref = ev("reference", a=p.reference_a, clearance=p.reference_clearance)
        if ref is None:
            raise ValueError(f"the reference design cannot be built: {failures[-1]}")
        holes = list(p.map_hole_diameters)[: 1 if ctx.quick else None]
        scales = list(p.map_member_scales)[: 1 if ctx.quick else None]
        grid = [[ev(f"map d_h={h:g}, scale={s:g}", hole_diameter=h, member_scale=s)
                 for s in scales] for h in holes]
        flat = [(r["ratio"], i, j) for i, row in enumerate(grid) for j, r in enumerate(row)
                if r is not None]
        if not flat:
            raise ValueError(f"no design of the map could be built: {failures}")
        _, ib, jb = min(flat)
        map_kw = dict(hole_diameter=holes[ib], member_scale=scales[jb])
        designs = [(grid[ib][jb]["ratio"], "map", dict(map_kw))]
        lines = {}
        for dim, values in (("a", p.line_a), ("t", p.line_t), ("hole_pitch", p.line_hole_pitch)):
            values = [] if ctx.quick else list(values)
            rs = [ev(f"line {dim}={v:g}", **{**map_kw, dim: v}) for v in values]
            lines[dim] = (values, rs)
            designs += [(r["ratio"], f"line {dim}", {**map_kw, dim: v})
                        for v, r in zip(values, rs, strict=True) if r is not None]
        step = p.grid_step * (2 if ctx.quick else 1)
        # candidates keep their field grids: the best design is usually one of them
        cand_rows = [ev(f"candidate {lab}", grid_step=step, **kw) for lab, kw in cands]
        labels = [f"candidate {lab}" for lab, _ in cands]
        designs += [(r["ratio"], lab, dict(kw))
                    for lab, (_, kw), r in zip(labels, cands, cand_rows, strict=True)
                    if r is not None]
        _, stage, kw_best = min(designs, key=lambda c: c[0])
        best = (cand_rows[labels.index(stage)] if stage in labels
                else evaluate_design(p, lay, opts, p.model, grid_step=step, **kw_best))
        design = best["design"]
        # every candidate over the band (the best's band reused when it is a candidate);
        # the most robust design: the lowest worst case
        bands = [self._robustness(p, ctx, r["design"], lay, opts) if r is not None else None
                 for r in cand_rows]
        robust = (bands[labels.index(stage)] if stage in labels
                  else self._robustness(p, ctx, design, lay, opts))
        pool = [(robust["ratio"].max(), stage, kw_best, best, robust)]
        pool += [(b["ratio"].max(), f"candidate {lab}", kw, r, b)
                 for (lab, kw), r, b in zip(cands, cand_rows, bands, strict=True)
                 if r is not None]
        _, rstage, kw_rob, rob, rband = min(pool, key=lambda c: c[0])
        levels = (opts.ppw,) + ((10.0,) if ctx.quick else tuple(p.fine_ppw))
        mesh = {"best": self._mesh(p, lay, opts, levels, kw_best, best)}
        if not ctx.quick:
            mesh["robust"] = self._mesh(p, lay, opts, levels, kw_rob, rob)

        oos = self._out_of_sample(p, ctx, ref, {"best": (stage, best), "robust_best":
                                                (rstage, rob)}, lay, opts)
        summary = dict(
            model=p.model, frequency_hz=p.frequency,
            incidence_deg=float(np.rad2deg(p.incidence)), ppw=opts.ppw,
            reference_ratio=ref["ratio"], reference_s_object=ref["s_object"],
            reference_s_cloak=ref["s_cloak"], reference_object_height_m=ref["object_height_m"],
            reference_half_base_m=ref["half_base_m"],
            **_describe(best, "best"), best_stage=stage,
            best_member_scale=kw_best.get("member_scale", 1.0),
            best_reaches_target=bool(best["ratio"] <= 0.3),
            map_best_ratio=float(grid[ib][jb]["ratio"]),
            map_ratio_min=float(min(flat)[0]), map_ratio_max=float(max(flat)[0]),
            candidate_labels=[lab for lab, _ in cands],
            candidate_ratio=[_num(r, "ratio") for r in cand_rows],
            candidate_object_height_m=[_num(r, "object_height_m") for r in cand_rows],
            candidate_worst_ratio=[np.nan if b is None else float(b["ratio"].max())
                                   for b in bands],
            candidate_mean_ratio=[np.nan if b is None else float(b["ratio"].mean())
                                  for b in bands],
            n_points=1 + sum(len(r) for r in grid) + sum(len(v[0]) for v in lines.values())
            + len(cands),
            n_failed=len(failures), failures=failures,
            robust_ratio_min=float(np.nanmin(robust["ratio"])),
            robust_ratio_max=float(np.nanmax(robust["ratio"])),
            robust_ratio_mean=float(np.nanmean(robust["ratio"])),
            robust_ratio_at_f0=float(robust["ratio_f0"]),
            robust_frequencies_hz=robust["freqs"].tolist(),
            robust_incidences_deg=np.rad2deg(robust["angles"]).round(3).tolist(),
            **_describe(rob, "robust_best"), robust_best_stage=rstage,
            robust_best_member_scale=kw_rob.get("member_scale", 1.0),
            robust_best_worst=float(rband["ratio"].max()),
            robust_best_mean=float(rband["ratio"].mean()),
            robust_best_min=float(rband["ratio"].min()),
            robust_best_reaches_target=bool(rband["ratio"].max() <= 0.3),
            mesh_ppw=list(levels),
            residual_max=max(best["residual"], *(r["residual"] for r in cand_rows
                                                 if r is not None)),
            best_ratio_vs_paper_object=float(best["s_cloak"] / ref["s_object"]),
            robust_best_ratio_vs_paper_object=float(rob["s_cloak"] / ref["s_object"]),
            **oos,
        )
        for name, m in mesh.items():
            pre = "" if name == "best" else "robust_"
            summary.update({f"{pre}mesh_{k}": m[k] for k in ("ratio", "s_cloak", "s_object")})
            fin = m["ratio"][-1]
            summary[f"{pre}mesh_change_ratio"] = abs(m["ratio"][0] - fin) / fin
            summary[f"{pre}mesh_change_s_cloak"] = abs(m["s_cloak"][0] - m["s_cloak"][-1]) \
                / m["s_cloak"][-1]
            summary[f"{pre}mesh_change_s_object"] = abs(m["s_object"][0] - m["s_object"][-1]) \
                / m["s_object"][-1]
            summary[f"{pre}fine_ratio"] = fin
        ds = self._dataset(p, grid, holes, scales, lines, robust, best, ref, cands, cand_rows,
                           bands, rband, mesh, levels)
        lines_xy, _, _ = plate_polylines(design) if design.stack is not None else ([], [], None)
        fields = self._fields(p, best, design)
        summary["pipeline_wall_s"] = time.perf_counter() - t0
        figs = dict(design_map=figures.design_map_figure(ds, summary),
                    best_fields=figures.fields_figure(fields, design, lines_xy),
                    candidates=candidates_figure(ds, summary))
        return PipelineResult(ds, summary, figs)

    @staticmethod
    def _mesh(p, lay, opts, levels, kw, first) -> dict:
        """s_object, s_cloak and the ratio at 300 Hz over the mesh levels (h_plate scaled
        with ppw); the first level is ``first`` (already solved)."""
        rows = [first]
        for q in levels[1:]:
            o = p.options(False, ppw=q, h_plate=p.h_plate * opts.ppw / q)
            rows.append(evaluate_design(p, lay, o, p.model, **kw))
        return {k: [float(r[k]) for r in rows] for k in ("ratio", "s_cloak", "s_object")}

    @staticmethod
    def _out_of_sample(p, ctx, ref, chosen: dict, lay, opts) -> dict:
        """The chosen designs over the band the optimiser did not see (``oos_*``: mean and
        worst case of s_cloak / s_object), against their own object and against the fixed
        paper-geometry object of ``ref`` (a reference that does not move with the design).
        Quick: the band's corners only."""
        freqs = np.array(sorted(p.oos_frequencies))
        angles = np.array(sorted(p.oos_incidences))
        if ctx.quick:
            freqs, angles = freqs[[0, -1]], angles[[0, -1]]
        ref_obj = solve_band(object_scene(ref["design"], lay), freqs, angles, opts, p.obs_step,
                             lay.waist)[0]
        out: dict = dict(oos_frequencies_hz=freqs.tolist(),
                         oos_incidences_deg=np.rad2deg(angles).round(3).tolist(),
                         oos_reference_s_object_mean=float(ref_obj.mean()))
        done: dict = {}
        for name, (stage, r) in chosen.items():
            if stage not in done:
                done[stage] = band_ratio(r["design"], lay, p.model, freqs, angles, opts,
                                         p.obs_step)
            b = done[stage]
            own, paper = b["ratio"], b["s_cloak"] / ref_obj
            out.update({f"{name}_oos_mean": float(own.mean()),
                        f"{name}_oos_worst": float(own.max()),
                        f"{name}_oos_mean_vs_paper_object": float(paper.mean()),
                        f"{name}_oos_worst_vs_paper_object": float(paper.max())})
        return out

    def _robustness(self, p, ctx, design, lay, opts):
        """s_object and s_cloak of ``design`` over the robustness frequencies and angles."""
        freqs = np.array(sorted(p.robust_frequencies))
        angles = np.array(p.robust_incidences)
        if ctx.quick:  # the lowest frequency and the one nearest f0; two angles
            freqs = np.unique(freqs[[0, int(np.argmin(np.abs(freqs - p.frequency)))]])
            angles = angles[:2]
        r = band_ratio(design, lay, p.model, freqs, angles, opts, p.obs_step)
        i0 = int(np.argmin(np.abs(freqs - p.frequency)))
        j0 = int(np.argmin(np.abs(angles - p.incidence)))
        return dict(freqs=freqs, angles=angles, s_object=r["s_object"], s_cloak=r["s_cloak"],
                    ratio=r["ratio"], ratio_f0=r["ratio"][i0, j0])

    def _dataset(self, p, grid, holes, scales, lines, robust, best, ref, cands, cand_rows,
                 bands, rband, mesh, levels):
        rows = [_row(r) for row in grid for r in row]
        data = _vars(rows, ("hole_diameter", "member_scale"), (len(holes), len(scales)), "map_")
        coords = dict(hole_diameter=("hole_diameter", np.array(holes), dict(units="m")),
                      member_scale=("member_scale", np.array(scales),
                                    dict(units="1", long_name="c / c_matched")))
        for dim, (values, rs) in lines.items():
            cd = f"line_{dim}"
            coords[cd] = (cd, np.array(values), dict(units="m"))
            data.update(_vars([_row(r) for r in rs], (cd,), (len(values),), f"{cd}_"))
        band_dims = ("robust_frequency", "robust_incidence")
        coords.update(robust_frequency=("robust_frequency", robust["freqs"], dict(units="Hz")),
                      robust_incidence=("robust_incidence", np.rad2deg(robust["angles"]),
                                        dict(units="deg", long_name="beam incidence")),
                      candidate=("candidate", [lab for lab, _ in cands]),
                      ppw_level=("ppw_level", np.array(levels),
                                 dict(units="1", long_name="mesh points per wavelength")))
        for k in ("s_object", "s_cloak", "ratio"):
            data[f"robust_{k}"] = (band_dims, robust[k],
                                   dict(units="1", long_name=f"{k} of the best design"))
        data["robust_best_ratio"] = (band_dims, rband["ratio"],
                                     dict(units="1", long_name="s_cloak / s_object of the most "
                                          "robust design (lowest worst case)"))
        data.update(_vars([_row(r) for r in cand_rows], ("candidate",), (len(cands),),
                          "candidate_"))
        for k in ("t", "hole_diameter", "hole_pitch", "member_scale"):
            data[f"candidate_{k}"] = (("candidate",), np.array([kw[k] for _, kw in cands]),
                                      dict(units="1" if k == "member_scale" else "m"))
        nf, na = robust["freqs"].size, robust["angles"].size
        data["candidate_band_ratio"] = (
            ("candidate",) + band_dims,
            np.array([b["ratio"] if b is not None else np.full((nf, na), np.nan)
                      for b in bands]).reshape(len(cands), nf, na),
            dict(units="1", long_name="s_cloak / s_object of each candidate over the band"))
        for name, m in mesh.items():
            pre = "mesh" if name == "best" else "robust_mesh"
            for k in ("ratio", "s_cloak", "s_object"):
                data[f"{pre}_{k}"] = (("ppw_level",), np.array(m[k]),
                                      dict(units="1",
                                           long_name=f"{k} of the {name} design, 300 Hz"))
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
