"""The kinematics pipeline: rigid folding paths, classification, packing, design space."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import xarray as xr

from .assembly import AssemblyParams
from .cases import param
from .geometry import MiuraCell
from .kinematics import (
    cell_grid,
    classify,
    flat_foldable_grid,
    link_grid,
    locking_angle_grid,
    sway_angle,
)
from .packing import packing_ratio_grid
from .pipeline import Pipeline, PipelineResult, RunContext
from .stack import Stack

__all__ = ["KinematicsParams", "Kinematics", "design_fraction", "flat_foldable_lower_edge"]


@dataclass(frozen=True)
class KinematicsParams(AssemblyParams):
    eta: float = param(np.deg2rad(60), "link orientation of the case's design", angle=True,
                       lo=0, hi=180)
    eta_paths: tuple[float, ...] = param(tuple(np.deg2rad(np.arange(0, 181, 15)).tolist()),
                                         "eta of the beta-theta curves", angle=True,
                                         lo=0, hi=180)
    n_theta: int = param(91, "fold angles on each path", lo=2, hi=10_001)
    n_eta: int = param(181, "eta samples of the maps", lo=2, hi=3601)
    n_d: int = param(50, "d/a samples of the maps", lo=2, hi=1000)
    d_over_a_max: float = param(2.0, "largest d/a of the maps", lo=0.0, hi=100.0, lo_open=True)
    n_gamma: int = param(45, "gamma samples of the design-space map", lo=2, hi=1000)
    design_d_ratios: tuple[float, ...] = param((0.5, 1.0, 2.0), "d/a of the design-space maps",
                                               lo=0.0, hi=100.0, lo_open=True)
    design_gamma_bounds: tuple[float, ...] = param(
        tuple(np.deg2rad([0.0, 90.0, 30.0, 90.0, 40.0, 80.0]).tolist()),
        "(lo, hi) pairs of stated gamma ranges for the design fractions (the paper does not "
        "state its range)", angle=True, lo=0, hi=90)
    block_m: int = param(4, "cells along x of the packing block", lo=1, hi=100)
    block_n: int = param(3, "cells along y of the packing block", lo=1, hi=100)
    block_layers: int = param(2, "layers of the packing block", lo=2, hi=100)


def design_fraction(a: float, b: float, gamma: np.ndarray, eta: np.ndarray,
                    d: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Flat-foldable mask over (eta, gamma) [rad] and its area fraction for spacing d [m].

    ``d`` may be a 1-D array: then one mask per spacing, shape (d, eta, gamma), and one
    fraction each.  One classification call over the whole grid (``flat_foldable_grid``,
    the same as ``locking_angle_grid >= pi/2``).
    """
    d = np.asarray(d, dtype=float)
    cells = cell_grid(a, b, np.asarray(gamma, dtype=float)[None, :])
    ff = flat_foldable_grid(cells, np.asarray(eta, dtype=float)[:, None], d[..., None, None])
    return ff, ff.mean(axis=(-2, -1))


def flat_foldable_lower_edge(cell: MiuraCell, d: float, tol: float = 1e-10,
                             points: int = 33) -> float:
    """Smallest eta [rad] in (0, pi/2) that is flat-foldable: the boundary of the paper's
    blue cluster (Fig. Kinematics), to ``tol``.

    Each round classifies ``points`` etas of the bracket in one vectorised call and keeps
    the interval where the classification flips (a (points - 1)-section search: 7 calls
    instead of 34 bisection steps).
    """
    lo, hi = 1e-9, np.pi / 2 - 1e-9  # lo self-locking, hi flat-foldable (eta -> 90 deg)
    if flat_foldable_grid(cell, lo, d):
        return 0.0
    while hi - lo > tol:
        eta = np.linspace(lo, hi, points)
        flat = flat_foldable_grid(cell, eta[1:-1], d)
        k = int(np.argmax(flat)) if flat.any() else points - 2  # first flat-foldable inner
        lo, hi = eta[k], eta[k + 1]
    return float(hi)


_GRID_KEYS = ("a", "b", "gamma_deg", "eta_deg", "d")
_GRID_NAMES = {"a": "Miura panel side a", "b": "Miura panel side b",
               "gamma_deg": "sector angle gamma", "eta_deg": "link orientation eta",
               "d": "link length d"}


class Kinematics(Pipeline):
    name = "kinematics"
    description = "rigid folding paths, classification, packing ratio and design-space maps"
    Params = KinematicsParams

    def stack(self, p: KinematicsParams) -> Stack:
        return Stack.basic_assembly(p.cell(), p.link(p.eta))

    def run_grid(self, p: KinematicsParams, grid: dict[str, list], ctx: RunContext
                 ) -> xr.Dataset:
        """Evaluate a [sweep] over a, b, gamma_deg, eta_deg, d at once.

        Vectorised over gamma, eta and d; one pass per (a, b).  Returns the
        locking angle, the classification and the packing ratio of the case's
        block on the full grid (dims in the order of the [sweep] table).
        """
        from .cases import CaseError

        for key in grid:
            if key not in _GRID_KEYS:
                raise CaseError(f"[sweep] {key}: the kinematics grid sweeps only "
                                f"{', '.join(_GRID_KEYS)}")
        base = {"a": p.a, "b": p.b, "gamma_deg": np.rad2deg(p.gamma),
                "eta_deg": np.rad2deg(p.eta), "d": p.d}
        axes = {k: np.asarray(grid.get(k, [base[k]]), dtype=float) for k in _GRID_KEYS}
        shape = tuple(len(v) for v in axes.values())
        lock = np.empty(shape)
        ratio = np.empty(shape)
        gamma = np.deg2rad(axes["gamma_deg"])[:, None, None]
        eta = np.deg2rad(axes["eta_deg"])[:, None]
        d = axes["d"][None, :]
        for ia, a in enumerate(axes["a"]):
            for ib, b in enumerate(axes["b"]):
                cells = cell_grid(float(a), float(b), gamma)
                lock[ia, ib] = locking_angle_grid(cells, eta, d)
                ratio[ia, ib] = packing_ratio_grid(
                    cells, eta, d, m=p.block_m, n=p.block_n, n_layers=p.block_layers)[0]
        dims = list(_GRID_KEYS)
        ds = xr.Dataset(
            {"locking_angle": (dims, np.rad2deg(lock),
                               {"units": "deg", "long_name": "self-locking fold angle"}),
             "flat_foldable": (dims, lock >= np.pi / 2, {"long_name": "flat-foldable"}),
             "packing_ratio": (dims, ratio, {"units": "1",
                                             "long_name": "packing ratio at 85 deg"})},
            coords={k: (k, v, {"units": "deg" if k.endswith("_deg") else "m",
                               "long_name": _GRID_NAMES[k]})
                    for k, v in axes.items()},
        )
        ds = ds.squeeze([k for k in _GRID_KEYS if k not in grid], drop=False)
        return ds.transpose(*grid.keys())

    def run(self, p: KinematicsParams, ctx: RunContext) -> PipelineResult:
        from . import figures

        t0 = time.perf_counter()
        cell, link = p.cell(), p.link(p.eta)
        stack = self.stack(p)
        cls = classify(cell, link)
        n_eta, n_d, n_gamma = (p.n_eta, p.n_d, p.n_gamma)
        if ctx.quick:
            n_eta, n_d, n_gamma = min(n_eta, 37), min(n_d, 12), min(n_gamma, 10)

        ctx.stage("rigid folding paths", total=4)
        theta = np.linspace(0, np.pi / 2, p.n_theta)
        eta_p = np.asarray(p.eta_paths)
        beta = sway_angle(cell, link_grid(eta_p[:, None]), theta[None, :])
        beta_case = sway_angle(cell, link, theta)
        lock_p = locking_angle_grid(cell, eta_p, p.d)

        ctx.stage("classification and packing maps")
        eta = np.linspace(0, np.pi, n_eta)
        d_over_a = np.linspace(p.d_over_a_max / n_d, p.d_over_a_max, n_d)
        lock_map = locking_angle_grid(cell, eta[:, None], d_over_a[None, :] * p.a)
        pr_map, reach = packing_ratio_grid(cell, eta[:, None], d_over_a[None, :] * p.a,
                                           m=p.block_m, n=p.block_n, n_layers=p.block_layers)
        ctx.stage("eta-gamma design space")
        if len(p.design_gamma_bounds) % 2:
            raise ValueError(f"design_gamma_bounds_deg has {len(p.design_gamma_bounds)} "
                             "entries: give (lo, hi) pairs")
        # two gamma grids: the map's (n_gamma points over [2, 88] deg; design_fraction_d*a)
        # and, for the fraction over each stated gamma range, the midpoints of n_gamma equal
        # gamma cells of (0, 90) deg averaged over the cells inside each range (exact cell
        # cover where the bounds are multiples of the cell width, 2 deg by default); the
        # two share one classification call over (d/a, eta, gamma)
        gam = np.linspace(np.deg2rad(2), np.deg2rad(88), n_gamma)
        gm = (np.arange(n_gamma) + 0.5) * (np.pi / 2) / n_gamma
        both, _ = design_fraction(p.a, p.b, np.concatenate([gam, gm]), eta,
                                  np.asarray(p.design_d_ratios) * p.a)
        ff = both[..., :n_gamma]
        frac = ff.mean(axis=(-2, -1))
        masks = dict(zip(p.design_d_ratios, both[..., n_gamma:], strict=True))
        ranged = {}
        for g1, g2 in zip(p.design_gamma_bounds[::2], p.design_gamma_bounds[1::2],
                          strict=True):
            sel = (gm >= g1) & (gm <= g2)
            for r, mask in masks.items():
                key = (f"design_fraction_d{r:g}a_gamma{np.rad2deg(g1):.4g}"
                       f"-{np.rad2deg(g2):.4g}")
                ranged[key] = float(mask[:, sel].mean()) if sel.any() else None
        pr_case, reach_case = packing_ratio_grid(cell, p.eta, p.d, m=p.block_m, n=p.block_n,
                                                 n_layers=p.block_layers)
        edge = flat_foldable_lower_edge(cell, p.d)
        deployed = stack.state(0.0)

        deg = np.rad2deg
        ds = xr.Dataset(
            {
                "beta_path": (("eta_path", "theta"), deg(beta),
                              {"units": "deg", "long_name": "link rotation angle beta"}),
                "lock_path": ("eta_path", deg(lock_p),
                              {"units": "deg", "long_name": "self-locking fold angle"}),
                "locking_angle_map": (("eta", "link_length_over_a"), deg(lock_map),
                                      {"units": "deg",
                                       "long_name": "self-locking fold angle (90: flat-foldable)"}),
                "packing_ratio_map": (("eta", "link_length_over_a"), pr_map,
                                      {"units": "1", "long_name": "packing ratio at 85 deg"}),
                "flat_foldable_map": (("eta", "link_length_over_a"), reach,
                                      {"long_name": "reaches 85 deg without contact"}),
                "flat_foldable_design": (("design_link_length_over_a", "eta", "gamma"),
                                         np.stack(ff),
                                         {"long_name": "rigid and flat-foldable"}),
                "design_fraction": ("design_link_length_over_a", np.array(frac),
                                    {"units": "1",
                                     "long_name": "flat-foldable fraction of eta-gamma space"}),
            },
            coords={
                "eta_path": ("eta_path", deg(eta_p), {"units": "deg"}),
                "theta": ("theta", deg(theta), {"units": "deg", "long_name": "fold angle"}),
                "eta": ("eta", deg(eta), {"units": "deg", "long_name": "link orientation"}),
                "link_length_over_a": ("link_length_over_a", d_over_a,
                                       {"units": "1", "long_name": "link length d / a"}),
                "gamma": ("gamma", deg(gam), {"units": "deg", "long_name": "sector angle"}),
                "design_link_length_over_a": ("design_link_length_over_a",
                                              np.asarray(p.design_d_ratios),
                                              {"units": "1", "long_name": "link length d / a "
                                               "of the design-space maps"}),
            },
            attrs={"gamma_deg": float(deg(p.gamma)),
                   "block": f"{p.block_m} x {p.block_n} x {p.block_layers}",
                   "solver": "closed form (Eq. GeneralSolution) + contact bisection"},
        )
        ds["beta_case"] = ("theta", deg(beta_case),
                           {"units": "deg", "long_name": "link rotation angle beta of the "
                            "case's design (eta_deg, d)"})
        # the case's own design point, marked on every figure
        ds.attrs.update(case=ctx.label, design_eta_deg=float(deg(p.eta)),
                        design_d_over_a=float(p.d / p.a),
                        design_locking_angle_deg=float(deg(cls.locking_angle)),
                        design_packing_ratio=float(pr_case))
        ds.attrs["compute_time_s"] = time.perf_counter() - t0
        summary = {
            "classification": cls.kind,
            "locking_angle_deg": float(deg(cls.locking_angle)),
            "double_branch": cls.double_branch,
            "packing_ratio": float(pr_case),
            "packing_ratio_reachable": bool(reach_case),
            "flat_foldable_lower_edge_deg": float(deg(edge)),
            "n_links": len(stack.sites),
            "deployed_volume_m3": deployed.volume,
            **{f"design_fraction_d{r:g}a": float(f)
               for r, f in zip(p.design_d_ratios, frac, strict=True)},
            **ranged,
        }
        ctx.stage("figures")
        figs = {
            "beta_vs_theta": figures.beta_theta_figure(ds),
            "classification_map": figures.classification_map_figure(ds),
            "packing_ratio_map": figures.packing_map_figure(ds),
            "design_space": figures.design_space_figure(ds),
        }
        return PipelineResult(ds, summary, figs)
