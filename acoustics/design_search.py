"""Combined search for the realisable cloak: plate thickness x holes x pitch x triangle member.

The ``cloak_design_search`` pipeline (case ``cases/cloak_design_search.toml``)
searches the transfer-impedance plate cloak at the design study's best panels
(Miura ``a`` = 2.5 cm, 5 mm plate-end clearance) over plate thickness ``t``,
hole diameter, hole pitch and the triangle member ``c = member_scale *
c_matched`` (``c_matched``: the member whose anisotropy equals that plate's).
Every design derives its own plates, triangle, object and origami ``Stack``
through :func:`acoustics.cloak.derive_design`; the object is that design's own
triangle, so each point records ``H1`` and ``w``.

Two objectives, both from one band evaluation per design
(:func:`acoustics.evaluate.band_ratio`: one mesh for the highest band frequency,
one factorisation per frequency for all angles):

* ``point``: ``s_cloak / s_object`` at the case's frequency and incidence
  (300 Hz, 45 deg; an entry of the band);
* ``worst``: the largest ratio over the band (280, 300, 320 Hz x 40, 45,
  50 deg), a robust objective; ``mean`` is reported too.

Designs whose object is lower than ``min_height_fraction`` times the
reference height (the case's own plates at the matched member: the paper
geometry, H1 = 0.754 m) are excluded before any solve and counted.

Stages:

1. ``grid``: pitch x t x hole diameter x member scale, feasible points solved
   in a process pool of ``workers``;
2. ``refine``: for each objective, Nelder-Mead (scipy) from its best grid
   point in ``(t, hole diameter, member scale)`` at that point's pitch, scaled
   by ``refine_steps``; infeasible points (object too low, holes wider than
   the pitch, a layer without a whole panel) get a penalty without a solve.
   The two refinements run side by side in the pool.

Hole diameter and pitch enter the impedance model only through the unit-cell
inertance ``ell`` and the porosity in ``kappa`` (``t (1 - phi)``, a 1-3 %
effect), so they are nearly redundant; the grid keeps both to show it.
"""

from __future__ import annotations

import itertools
import multiprocessing
import time
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass, replace

import numpy as np
import xarray as xr
from scipy.optimize import minimize

from origami_core.cases import param
from origami_core.pipeline import Pipeline, PipelineResult, RunContext
from origami_core.stack import Stack

from .cloak import derive_design
from .constants import TIME_CONVENTION
from .design_figures import search_figure
from .evaluate import ObjectCache, band_ratio
from .params import CloakParams
from .solve import limit_meshes

__all__ = ["CloakDesignSearch", "DesignSearchParams", "evaluate_band_design", "OBJECTIVES"]

_D = np.deg2rad
OBJECTIVES = ("point", "worst")
_VARS = ("t", "hole_diameter", "member_scale")


@dataclass(frozen=True)
class DesignSearchParams(CloakParams):
    model: str = param("impedance", "cloak model of the search", choices=("impedance",
                                                                          "homogenised"))
    band_frequencies: tuple[float, ...] = param((280.0, 300.0, 320.0),
                                                "band of the robust objective: frequencies",
                                                unit="Hz", lo=0, hi=1e6, lo_open=True)
    band_incidences: tuple[float, ...] = param(tuple(_D([40.0, 45.0, 50.0]).tolist()),
                                               "band of the robust objective: incidences",
                                               angle=True, lo=-80, hi=80)
    grid_t: tuple[float, ...] = param((0.001, 0.002, 0.003, 0.004), "grid: plate thickness",
                                      unit="m", lo=0, hi=100.0, lo_open=True)
    grid_hole_diameters: tuple[float, ...] = param((0.006, 0.008, 0.010, 0.012),
                                                   "grid: hole diameters", unit="m", lo=0, hi=100.0,
                                                   lo_open=True)
    grid_hole_pitch: tuple[float, ...] = param((0.04, 0.05, 0.06), "grid: hole pitch",
                                               unit="m", lo=0, hi=100.0, lo_open=True)
    grid_member_scales: tuple[float, ...] = param((0.96, 1.0, 1.04),
                                                  "grid: member c / c_matched", lo=0, hi=100.0,
                                                  lo_open=True)
    min_height_fraction: float = param(0.7, "exclude designs whose object height H1 is below "
                                       "this fraction of the reference design's", lo=0, hi=1)
    refine_evaluations: int = param(30, "designs per Nelder-Mead refinement (its start "
                                    "included; 0: no refinement)", lo=0, hi=100_000)
    refine_steps: tuple[float, ...] = param((0.5e-3, 1e-3, 0.02),
                                            "Nelder-Mead scales of (t [m], hole diameter [m], "
                                            "member scale)", lo=0, hi=100.0, lo_open=True)
    refine_bounds_t: tuple[float, ...] = param((0.5e-3, 5e-3), "refinement bounds of t",
                                               unit="m", lo=0, hi=100.0, lo_open=True)
    refine_bounds_scale: tuple[float, ...] = param((0.85, 1.15),
                                                   "refinement bounds of the member scale",
                                                   lo=0, hi=100.0, lo_open=True)
    workers: int = param(2, "processes of the pool", lo=1, hi=256)


_OBJECT_CACHE = ObjectCache()  # per process: triangle -> object band


def _spec(p: CloakParams, x: dict):
    """CloakSpec of the design ``x`` (t, hole_diameter, hole_pitch, member_scale)."""
    return p.member_spec(x["member_scale"], t=x["t"], hole_diameter=x["hole_diameter"],
                         hole_pitch=x["hole_pitch"])


def design_height(p: CloakParams, x: dict) -> float:
    """Object height H1 [m] of the design ``x`` (no Stack, no solve)."""
    spec, _ = _spec(p, x)
    return float(derive_design(spec, build_stack=False).cmap.H1)


def evaluate_band_design(p: DesignSearchParams, x: dict, quick: bool = False) -> dict:
    """Band ratio of the design ``x`` and its objectives, sizes and solver stats.

    Raises ValueError when the design cannot be built.
    """
    t0 = time.perf_counter()
    spec, c0 = _spec(p, x)
    design = derive_design(spec, build_stack=(p.model == "impedance"))
    freqs = np.asarray(p.band_frequencies)
    angles = np.asarray(p.band_incidences)
    r = band_ratio(design, p.layout(), p.model, freqs, angles, p.options(quick), p.obs_step,
                   _OBJECT_CACHE)
    i0 = int(np.argmin(np.abs(freqs - p.frequency)))
    j0 = int(np.argmin(np.abs(angles - p.incidence)))
    cm = design.cmap
    return dict(x=dict(x), point=float(r["ratio"][i0, j0]), worst=float(r["ratio"].max()),
                mean=float(r["ratio"].mean()), band_ratio=r["ratio"],
                s_object=float(r["s_object"][i0, j0]), s_cloak=float(r["s_cloak"][i0, j0]),
                object_height_m=cm.H1, half_base_m=cm.w, cloak_height_m=cm.H2,
                c=design.info["c"], c_matched=c0, impedance_ratio=design.info["impedance_ratio"],
                ell=design.plates.ell, porosity=spec.porosity, n_dof=r["n_dof"],
                residual=r["residual"], wall_s=time.perf_counter() - t0)


def _safe_evaluate(args) -> dict:
    p, x, quick = args
    try:
        return evaluate_band_design(p, x, quick)
    except ValueError as exc:
        return dict(x=dict(x), error=str(exc))


def _refine(args) -> list[dict]:
    """Nelder-Mead on one objective from ``x0``; every evaluation (solved or not) in order."""
    p, objective, start, h_min, quick = args
    x0 = start["x"]
    steps = np.asarray(p.refine_steps, float)
    z_of = np.array([x0[k] for k in _VARS])
    history: list[dict] = [start]  # the start point (already solved) comes first
    memo: dict = {tuple(np.round([x0[k] for k in _VARS], 9)): start[objective]}

    def unpack(z):
        v = z_of + z * steps
        return dict(x0, t=float(v[0]), hole_diameter=float(v[1]), member_scale=float(v[2]))

    def fun(z):
        x = unpack(np.asarray(z, float))
        key = tuple(np.round([x[k] for k in _VARS], 9))
        if key in memo:
            return memo[key]
        if len(history) >= p.refine_evaluations:
            raise _BudgetSpent
        row = None
        if not (0.0 < x["hole_diameter"] < x["hole_pitch"]):
            row = dict(x=x, error="hole diameter outside (0, pitch)", infeasible=True)
        else:
            try:
                h = design_height(p, x)
            except ValueError as exc:
                row = dict(x=x, error=str(exc))
            else:
                if h < h_min:
                    row = dict(x=x, error=f"object height {h:.3f} m < {h_min:.3f} m",
                               object_height_m=h, infeasible=True)
        if row is None:
            row = _safe_evaluate((p, x, quick))
        history.append(row)
        val = row.get(objective, 10.0 + (h_min - row.get("object_height_m", 0.0)))
        memo[key] = val
        return val

    lo_t, hi_t = p.refine_bounds_t
    lo_s, hi_s = p.refine_bounds_scale
    lo = (np.array([lo_t, 1e-4, lo_s]) - z_of) / steps
    hi = (np.array([hi_t, x0["hole_pitch"] - 1e-4, hi_s]) - z_of) / steps
    simplex = np.vstack([np.zeros(3), np.eye(3)])
    try:
        minimize(fun, np.zeros(3), method="Nelder-Mead", bounds=list(zip(lo, hi, strict=True)),
                 options=dict(initial_simplex=simplex, xatol=0.05, fatol=1e-3))
    except _BudgetSpent:
        pass
    return history


class _BudgetSpent(Exception):
    """The refinement has used its ``refine_evaluations``."""


_KEYS = ("point", "worst", "mean", "s_object", "s_cloak", "object_height_m", "half_base_m",
         "cloak_height_m", "c", "c_matched", "impedance_ratio", "ell", "porosity", "n_dof")
_ATTRS = dict(point=("1", "s_cloak / s_object at the case's frequency and incidence"),
              worst=("1", "largest s_cloak / s_object over the band"),
              mean=("1", "mean s_cloak / s_object over the band"),
              s_object=("1", "s of the bare object (point)"),
              s_cloak=("1", "s of the cloak (point)"), object_height_m=("m", "object height H1"),
              half_base_m=("m", "object half-base w"), cloak_height_m=("m", "cloak height H2"),
              c=("1", "triangle member det A"), c_matched=("1", "anisotropy-matched member"),
              impedance_ratio=("1", "plate / map impedance"),
              ell=("m", "unit-cell inertance of the holes"), porosity=("1", "open-area fraction"),
              n_dof=("1", "DOF of the cloak scene"))


def _val(r: dict, k: str) -> float:
    return float(r[k]) if "error" not in r else np.nan


def _best(rows: list[dict], objective: str) -> dict | None:
    ok = [r for r in rows if "error" not in r]
    return min(ok, key=lambda r: r[objective]) if ok else None


def _describe(r: dict, prefix: str) -> dict:
    x = r["x"]
    out = {f"{prefix}_{k}": float(r[k]) for k in ("point", "worst", "mean", "s_object",
                                                   "s_cloak", "object_height_m", "half_base_m",
                                                   "cloak_height_m", "c", "impedance_ratio")}
    out.update({f"{prefix}_{k}": float(x[k]) for k in ("t", "hole_diameter", "hole_pitch",
                                                        "member_scale")})
    return out


class _Serial:
    """In-process stand-in for the pool (one worker: no process start-up)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def map(self, fn, items):
        return map(fn, items)

    def submit(self, fn, arg) -> Future:
        f: Future = Future()
        f.set_result(fn(arg))
        return f


def _pool(workers: int):
    """A pool of ``workers`` processes (spawned: no fork of a process with BLAS threads)."""
    if workers == 1:
        return _Serial()
    return ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"))


class CloakDesignSearch(Pipeline):
    name = "cloak_design_search"
    description = "combined search of the impedance cloak (t, holes, pitch, member) on a band"
    Params = DesignSearchParams

    def stack(self, p: DesignSearchParams) -> Stack:
        """The origami Stack of the case's base design (one Miura sheet per plate)."""
        return derive_design(p.spec()).stack

    def run(self, p: DesignSearchParams, ctx: RunContext) -> PipelineResult:
        limit_meshes(not ctx.yes)  # --yes lifts the mesh-size guard (acoustics.solve)
        t0 = time.perf_counter()
        freqs = np.asarray(p.band_frequencies)
        angles = np.asarray(p.band_incidences)
        if np.min(np.abs(freqs - p.frequency)) > 1e-9 or \
                np.min(np.abs(angles - p.incidence)) > 1e-12:
            raise ValueError("frequency and incidence_deg must be entries of band_frequencies "
                             "and band_incidences_deg (the point objective is read from the band)")
        if len(p.refine_steps) != 3:
            raise ValueError(f"refine_steps must hold 3 values (t, hole diameter, member scale), "
                             f"got {len(p.refine_steps)}")
        if ctx.quick:  # one grid point, one new point per refinement, a 2 x 1 band
            p = replace(p, grid_t=p.grid_t[:1], grid_hole_diameters=p.grid_hole_diameters[:1],
                        grid_hole_pitch=p.grid_hole_pitch[:1],
                        grid_member_scales=p.grid_member_scales[:1],
                        refine_evaluations=min(p.refine_evaluations, 2),
                        band_frequencies=(p.frequency, float(freqs.max())),
                        band_incidences=(p.incidence,))
        h_ref = float(derive_design(p.spec(), build_stack=False).cmap.H1)
        h_min = p.min_height_fraction * h_ref
        axes = (p.grid_hole_pitch, p.grid_t, p.grid_hole_diameters, p.grid_member_scales)
        points = [dict(hole_pitch=P, t=t, hole_diameter=h, member_scale=s)
                  for P, t, h, s in itertools.product(*axes)]
        heights, todo, excluded = [], [], []
        for i, x in enumerate(points):
            try:
                h = design_height(p, x)
            except ValueError:
                h = np.nan
            heights.append(h)
            (todo if np.isfinite(h) and h >= h_min else excluded).append(i)
        rows: list[dict] = [dict(x=x, error="excluded: object too low or not buildable")
                            for x in points]
        with _pool(1 if ctx.quick else p.workers) as pool:
            done = pool.map(_safe_evaluate, [(p, points[i], ctx.quick) for i in todo])
            for i, r in zip(todo, self._progress(done, len(todo), ctx, "grid"), strict=True):
                rows[i] = r
            starts = {o: _best([rows[i] for i in todo], o) for o in OBJECTIVES}
            if any(s is None for s in starts.values()):
                raise ValueError("no design of the grid could be built or solved")
            ctx.stage(f"Nelder-Mead refinement of {', '.join(OBJECTIVES)}")
            futures = {o: pool.submit(_refine, (p, o, starts[o], h_min, ctx.quick))
                       for o in OBJECTIVES if p.refine_evaluations > 0}
            refined = {o: f.result() for o, f in futures.items()}
        grid_rows = [rows[i] for i in todo]
        every = grid_rows + [r for h in refined.values() for r in h[1:]]
        best = {o: _best(every, o) for o in OBJECTIVES}
        best["mean"] = _best(every, "mean")
        solved = [r for r in every if "error" not in r]
        failures = [f"{r['x']}: {r['error']}" for r in every
                    if "error" in r and not r.get("infeasible")]
        n_infeasible = sum(bool(r.get("infeasible")) for r in every)
        summary = dict(
            model=p.model, frequency_hz=p.frequency,
            incidence_deg=float(np.rad2deg(p.incidence)), ppw=p.options(ctx.quick).ppw,
            a=p.a, clearance=p.clearance, band_frequencies_hz=freqs.tolist(),
            band_incidences_deg=np.rad2deg(angles).round(6).tolist(),
            reference_object_height_m=h_ref, min_object_height_m=h_min,
            n_grid=len(points), n_grid_solved=len(todo), n_grid_excluded=len(excluded),
            n_refine={o: len(h) for o, h in refined.items()},
            n_solved=len(solved), n_failed=len(failures), failures=failures,
            n_refine_infeasible=n_infeasible,
            grid_best_point=float(starts["point"]["point"]),
            grid_best_worst=float(starts["worst"]["worst"]),
            solves_wall_s=float(sum(r["wall_s"] for r in solved)),
            residual_max=float(max(r["residual"] for r in solved)),
            reaches_target_point=bool(best["point"]["point"] <= 0.3),
            reaches_target_worst=bool(best["worst"]["worst"] <= 0.3),
        )
        for o, r in best.items():
            summary.update(_describe(r, f"best_{o}"))
        ds = self._dataset(p, axes, rows, heights, refined, best)
        summary["pipeline_wall_s"] = time.perf_counter() - t0
        figs = dict(search=search_figure(ds, summary))
        return PipelineResult(ds, summary, figs)

    @staticmethod
    def _progress(it, total, ctx, label):
        if not ctx.progress:
            return it
        from tqdm import tqdm
        return tqdm(it, total=total, desc=label, leave=False)

    def _dataset(self, p, axes, rows, heights, refined, best):
        dims = ("hole_pitch", "t", "hole_diameter", "member_scale")
        shape = tuple(len(a) for a in axes)
        coords = dict(hole_pitch=("hole_pitch", np.array(axes[0]), dict(units="m")),
                      t=("t", np.array(axes[1]), dict(units="m", long_name="plate thickness")),
                      hole_diameter=("hole_diameter", np.array(axes[2]), dict(units="m")),
                      member_scale=("member_scale", np.array(axes[3]),
                                    dict(units="1", long_name="c / c_matched")),
                      band_frequency=("band_frequency", np.asarray(p.band_frequencies),
                                      dict(units="Hz")),
                      band_incidence=("band_incidence", np.rad2deg(p.band_incidences),
                                      dict(units="deg", long_name="beam incidence")))
        data = {}
        for k in _KEYS:
            unit, name = _ATTRS[k]
            arr = np.array([_val(r, k) for r in rows]).reshape(shape)
            data[f"grid_{k}"] = (dims, arr, dict(units=unit, long_name=name))
        data["grid_object_height_m"] = (dims, np.array(heights).reshape(shape),
                                        dict(units="m", long_name="object height H1 (every "
                                             "grid point, solved or excluded)"))
        nf, na = len(p.band_frequencies), len(p.band_incidences)
        band = np.array([r["band_ratio"] if "error" not in r else np.full((nf, na), np.nan)
                         for r in rows]).reshape(shape + (nf, na))
        data["grid_band_ratio"] = (dims + ("band_frequency", "band_incidence"), band,
                                   dict(units="1", long_name="s_cloak / s_object over the band"))
        n_eval = max([len(h) for h in refined.values()] + [0])
        if n_eval:
            objs = list(refined)
            coords.update(refine=("refine", objs), evaluation=("evaluation", np.arange(n_eval)))
            for k in _KEYS + _VARS + ("hole_pitch",):
                arr = np.full((len(objs), n_eval), np.nan)
                for i, o in enumerate(objs):
                    for j, r in enumerate(refined[o]):
                        arr[i, j] = r["x"][k] if k in r["x"] else _val(r, k)
                unit, name = _ATTRS.get(k, ("m" if k != "member_scale" else "1", k))
                data[f"refine_{k}"] = (("refine", "evaluation"), arr,
                                       dict(units=unit, long_name=name))
        for o, r in best.items():
            data[f"best_{o}_band_ratio"] = (("band_frequency", "band_incidence"),
                                            r["band_ratio"],
                                            dict(units="1",
                                                 long_name=f"band ratio of the best-{o} design"))
        ds = xr.Dataset(data, coords=coords)
        ds.attrs.update(model=p.model, frequency_hz=p.frequency, time_convention=TIME_CONVENTION,
                        a=p.a, clearance=p.clearance)
        return ds
