"""Pipelines of the bar-and-hinge mechanics: ``folding_paths`` and ``stiffness``."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..assembly import AssemblyParams
from ..cases import param
from ..pipeline import Pipeline, PipelineResult, RunContext
from ..stack import Stack

__all__ = ["StiffnessParams", "Stiffness", "FoldingPathsParams", "FoldingPaths"]

PAPER_ETA_STAR_DEG = 56.0  # Sec. "Directional stiffness", Fig. Stiffness(b)
PAPER_K_STAR = 6.9e4  # N/m, same place
PAPER_K_MAX = 1.1e5  # N/m, "the highest K_xy among all polar plots"


@dataclass(frozen=True)
class StiffnessParams(AssemblyParams):
    t1: float = param(0.8e-3, "sheet thickness", unit="m", lo=0.0, hi=1.0, lo_open=True)
    E1: float = param(1.5e9, "sheet Young's modulus", unit="Pa", lo=0.0, hi=1e13, lo_open=True)
    E2: float = param(4.0e9, "link Young's modulus", unit="Pa", lo=0.0, hi=1e13, lo_open=True)
    nu: float = param(0.3, "Poisson's ratio of both materials", lo=-1.0, hi=0.5,
                      lo_open=True, hi_open=True)
    theta: float = param(np.deg2rad(45.0), "fold angle of the locked deployed state",
                         angle=True, lo=0, hi=90, lo_open=True, hi_open=True)
    supports: str = param("axis", "six base constraints",
                          choices=("axis", "edge", "corner", "clamped"))
    locks: str = param("a_line", "locked bottom creases",
                       choices=("a_line", "mixed_j1", "mixed_j2", "all", "none"))
    lock_factor: float = param(1e6, "K_F multiplier of locked creases", lo=1.0, hi=1e12)
    u1: float = param(1 / 3, "panel-local u of the first link on a panel", lo=0.0, hi=1.0)
    u2: float = param(2 / 3, "panel-local u of the second link on a panel", lo=0.0, hi=1.0)
    v: float = param(0.5, "panel-local v of the links", lo=0.0, hi=1.0)
    n_eta: int = param(181, "eta samples over [0, 180] deg", lo=3, hi=3601)
    polar_eta: tuple[float, ...] = param(
        tuple(np.deg2rad([30.0, 56.0, 90.0, 120.0, 150.0]).tolist()),
        "eta of the polar plots (the computed eta* is added)", angle=True, lo=0, hi=180)
    gammas: tuple[float, ...] = param(
        tuple(np.deg2rad([40.0, 45.0, 50.0, 55.0, 60.0, 65.0, 70.0]).tolist()),
        "sector angles of the eta*(gamma) study", angle=True, lo=0, hi=90,
        lo_open=True, hi_open=True)
    search_step: float = param(np.deg2rad(1.0), "eta step of the eta* searches", angle=True,
                               lo=0, hi=10, lo_open=True)
    sens_theta: tuple[float, ...] = param(
        tuple(np.deg2rad([15.0, 30.0, 45.0, 54.0, 60.0, 75.0]).tolist()),
        "fold angles of the sensitivity study", angle=True, lo=0, hi=90, lo_open=True,
        hi_open=True)
    sens_lock_factor: tuple[float, ...] = param((1e2, 1e3, 1e4, 1e6, 1e8),
                                                "lock factors of the sensitivity study", lo=1.0,
                                                hi=1e12)
    sens_u1: tuple[float, ...] = param((0.25, 1 / 3), "u1 (u2 = 1 - u1) of the sensitivity study",
                                       lo=0.0, hi=0.5)
    scale_factors: tuple[float, ...] = param((0.5, 0.75, 1.0, 1.5),
                                             "factors on d, w, t for the K* exponents",
                                             lo=0.0, hi=100.0, lo_open=True)
    sensitivity: bool = param(True, "run the sensitivity and scaling studies")
    sheet_bending_factor: float = param(1.0, "multiplier of the sheets' K_B (1: Eq. "
                                        "FBStiffness)", lo=0.0, hi=1e6, lo_open=True)
    sens_sheet_bending: tuple[float, ...] = param(
        (10.0, 1000.0), "sheet K_B multipliers of the sensitivity study (the largest also "
        "gets the d, w, t exponents)", lo=0.0, hi=1e6, lo_open=True)
    bar_area: str = param("paper", "reading of the bar areas: Eq. BarArea as printed, or "
                          "matched to the continuum membrane (MERLIN2/SWOMPS-like, ~E t)",
                          choices=("paper", "merlin"))
    sheets: str = param("elastic", "reading of the sheets: elastic (Eqs. FBStiffness, "
                        "BarArea) or rigid (only the creases and the links deform)",
                        choices=("elastic", "rigid"))
    link_panel_mesh: str = param("embedded", "reading of the link-carrying panels: the "
                                 "embedded Delaunay patch as it is, the same patch rigid, or "
                                 "plain (N4B5) panels with the link nodes tied to them",
                                 choices=("embedded", "rigid", "tied"))
    n_layers: int = param(2, "sheets of the locked assembly (2: the paper's basic assembly; "
                          "more: stiffness.layered_assembly, links staggered v = 1/3, 2/3)",
                          lo=2, hi=8)
    readings: bool = param(True, "compute the readings table (eta*, K*, exponents of each "
                           "reading of the bar areas, sheets and link panels)")


class Stiffness(Pipeline):
    name = "stiffness"
    description = "locked-state linear stiffness K_x, K_y, K_z vs eta, eta*, K*, sensitivity"
    Params = StiffnessParams

    def stack(self, p: StiffnessParams) -> Stack:
        """The basic assembly (``n_layers`` sheets) at the paper's isotropic link angle
        eta* = 56 deg (the study sweeps eta; this is the design its headline is about)."""
        from .stiffness import layered_assembly

        return layered_assembly(p.cell(), p.link(np.deg2rad(PAPER_ETA_STAR_DEG)), p.n_layers,
                                u=(p.u1, p.u2), v=p.v)

    def run(self, p: StiffnessParams, ctx: RunContext) -> PipelineResult:
        from . import figures
        from .stiffness import ENERGY_GROUPS, stiffness_study

        ctx.stage("locked-state stiffness study", total=2)
        st = stiffness_study(p, quick=ctx.quick)
        ds, eta, K, eta_star, K_star = st.dataset, st.eta, st.K, st.eta_star, st.K_star
        Kxy_all, reach, sens_rows = st.K_xy_all, st.reachable, st.sensitivity
        gammas = np.rad2deg(st.gammas).round(6).tolist()
        finite = [r for r in sens_rows if np.isfinite(r[2]) and np.isfinite(r[3])]
        closest_eta = min(finite, key=lambda r: abs(np.rad2deg(r[2]) - PAPER_ETA_STAR_DEG),
                          default=None)
        closest_K = min(finite, key=lambda r: abs(np.log(r[3] / PAPER_K_STAR)), default=None)
        summary = {
            "eta_star_deg": float(np.rad2deg(eta_star)),
            "K_star_N_per_m": float(K_star),
            "eta_star_coarse_deg": float(np.rad2deg(st.coarse.eta)),
            "eta_crossings_deg": np.rad2deg(st.coarse.crossings).tolist(),
            "K_xy_max_N_per_m": float(np.nanmax(Kxy_all)),
            "K_xy_max_reachable_N_per_m": float(np.nanmax(Kxy_all[reach])),
            "K_star_over_K_xy_max": float(K_star / np.nanmax(Kxy_all)),
            "K_star_over_K_xy_max_reachable": float(K_star / np.nanmax(Kxy_all[reach])),
            **{f"K_star_over_K_xy_max_theta{th:g}": v
               for th, v in st.K_star_over_K_xy_max_theta.items()},
            "eta_unreachable_deg": [float(np.rad2deg(eta[~reach].min())),
                                    float(np.rad2deg(eta[~reach].max()))] if (~reach).any()
            else None,
            "K_z_min_N_per_m": float(K[:, 2].min()),
            "Kz_over_Kxy_min": float(np.min(K[:, 2] / K[:, :2].max(axis=1))),
            "coupling_at_eta_star": st.coupling,
            "energy_shares_at_eta_star": {ax: {g: sh[g] for g in ENERGY_GROUPS}
                                          for ax, sh in st.energy_shares.items()},
            "sheet_bending_share_at_eta_star": float(np.mean(
                [sh["bending_link_panels"] + sh["bending_plain_panels"]
                 for sh in st.energy_shares.values()])),
            "paper_eta_star_deg": PAPER_ETA_STAR_DEG,
            "paper_K_star_N_per_m": PAPER_K_STAR,
            "K_star_over_paper": float(K_star / PAPER_K_STAR),
            "eta_star_gamma_deg": dict(zip(gammas, np.rad2deg(st.eta_star_gamma).tolist(),
                                           strict=True)),
            "K_star_gamma_N_per_m": dict(zip(gammas, st.K_star_gamma.tolist(), strict=True)),
            "exponent_d": st.exponents.get("d"), "exponent_w": st.exponents.get("w"),
            "exponent_t": st.exponents.get("t"),
            "exponents_stiff_sheet_panels": st.exponents_stiff or None,
            "sheet_bending_factor_of_stiff_panels": st.stiff_factor,
            "sensitivity": {f"{r[0]}={r[1]}": {"eta_star_deg": float(np.rad2deg(r[2])),
                                               "K_star_N_per_m": float(r[3])}
                            for r in sens_rows},
            "closest_eta_star": None if closest_eta is None else
            f"{closest_eta[0]}={closest_eta[1]}: {np.rad2deg(closest_eta[2]):.2f} deg",
            "closest_K_star": None if closest_K is None else
            f"{closest_K[0]}={closest_K[1]}: {closest_K[3]:.3g} N/m",
            "bar_area": p.bar_area, "sheets": p.sheets, "link_panel_mesh": p.link_panel_mesh,
            "n_layers": p.n_layers,
            "readings": st.readings or None,
            "wall_s_pipeline": st.wall_s,
        }
        ctx.stage("figures")
        figs = {
            "stiffness_vs_eta": figures.stiffness_vs_eta_figure(ds, eta_star, K_star),
            "polar_stiffness": figures.polar_stiffness_figure(ds, eta_star),
            "eta_star_gamma": figures.eta_star_gamma_figure(ds),
        }
        if sens_rows:
            figs["sensitivity"] = figures.sensitivity_figure(ds, PAPER_ETA_STAR_DEG,
                                                           PAPER_K_STAR)
        return PipelineResult(dataset=ds, summary=summary, figures=figs)


@dataclass(frozen=True)
class FoldingPathsParams(AssemblyParams):
    t1: float = param(0.8e-3, "sheet thickness", unit="m", lo=0.0, hi=1.0, lo_open=True)
    E1: float = param(1.5e9, "sheet Young's modulus E0 of the sheets", unit="Pa", lo=0.0, hi=1e13,
                      lo_open=True)
    E2: float = param(4.0e9, "link Young's modulus", unit="Pa", lo=0.0, hi=1e13, lo_open=True)
    nu: float = param(0.3, "Poisson's ratio", lo=-1.0, hi=0.5, lo_open=True, hi_open=True)
    etas: tuple[float, ...] = param(tuple(np.deg2rad([60.0, 120.0, 90.0]).tolist()),
                                    "link orientations of the paths", angle=True, lo=0, hi=180)
    E_factors: tuple[float, ...] = param((0.5, 0.8, 1.0, 1.5, 2.0),
                                         "E/E0 of the eta = 90 deg study", lo=0.0, hi=100.0,
                                         lo_open=True)
    E_scaled: str = param("sheets", "which modulus the E study scales",
                          choices=("sheets", "links", "both"))
    n_steps: int = param(200, "MGDCM increments per path", lo=1, hi=100_000)
    lam0: float = param(0.2, "initial load factor (paper: 0.2)", lo=0.0, hi=1e3, lo_open=True)
    theta_max: float = param(np.deg2rad(70.0), "stop a path at this fold angle", angle=True,
                             lo=0, hi=90, lo_open=True)
    theta0: float = param(np.deg2rad(2.0), "stress-free pre-fold of the start state (0: flat)",
                          angle=True, lo=0, hi=30)
    supports: str = param("edge", "three support nodes", choices=("edge", "spread"))
    perturb: str = param("edges_bottom", "perturbation nodes",
                         choices=("edges_both", "edges_bottom", "centre_both", "centre_bottom"))
    beta0_90: float = param(np.deg2rad(88.0), "start of the eta = 90 deg paths: the flat "
                            "sway state at this link angle (exact and stress-free)",
                            angle=True, lo=0, hi=90, lo_open=True, hi_open=True)
    lam0_90: float = param(0.05, "initial load factor of the eta = 90 deg paths", lo=0.0, hi=1e3,
                           lo_open=True)
    n_steps_90: int = param(600, "MGDCM increments of the eta = 90 deg paths", lo=1, hi=100_000)
    sens_sheet_bending: float = param(10.0, "the eta != 90 deg paths again with the sheets' "
                                      "K_B x this factor (a sensitivity check; 1: skip)",
                                      lo=1.0, hi=1e6)
    readings: bool = param(True, "the eta != 90 deg paths again under the other readings of "
                           "the bar areas, sheets and link panels (merlin, rigid_sheets, "
                           "rigid_link_panels; tied_link_panels in the full run only)")


class FoldingPaths(Pipeline):
    name = "folding_paths"
    description = "elastic folding paths (MGDCM) vs the rigid paths for eta = 60, 120, 90 deg"
    Params = FoldingPathsParams

    def stack(self, p: FoldingPathsParams) -> Stack:
        """The basic assembly of the first path's link angle ``etas[0]``."""
        return Stack.basic_assembly(p.cell(), p.link(p.etas[0]))

    def run(self, p: FoldingPathsParams, ctx: RunContext) -> PipelineResult:
        from . import figures
        from .folding import folding_paths_study

        ctx.stage("elastic folding paths", total=2)
        st = folding_paths_study(p, quick=ctx.quick)
        ds = st.dataset
        summary: dict = {"wall_s_pipeline": st.wall_s}
        transitions: dict[float, float | None] = {}  # E factor -> eta = 90 deg limit point
        for run in st.runs:
            key = run.name.replace("=", "").replace(",", "_")
            fp = run.fold
            summary[f"{key}_locking_angle_deg"] = float(np.rad2deg(run.locking_angle))
            summary[f"{key}_max_beta_dev_deg"] = float(np.rad2deg(run.max_beta_deviation))
            if run.max_miura_misfit is not None:
                summary[f"{key}_max_miura_misfit"] = run.max_miura_misfit
            summary[f"{key}_theta_end_deg"] = float(np.rad2deg(fp.theta[-1]))
            summary[f"{key}_converged"] = bool(fp.path.converged)
            summary[f"{key}_left_branch"] = fp.left_branch()
            summary[f"{key}_increments"] = fp.path.n_increments
            summary[f"{key}_wall_s"] = fp.path.wall_s
            if run.double_branch:
                k_tr = run.transition
                theta_tr = None if k_tr is None else float(np.rad2deg(fp.theta[k_tr]))
                # a flagged path (unconverged or off the physical branch) gives no trend
                transitions[run.E_factor] = theta_tr if fp.ok else None
                summary[f"{key}_transition_theta_deg"] = theta_tr
                summary[f"{key}_transition_force_N"] = (None if k_tr is None else
                                                        float(fp.lam[k_tr]))
                summary[f"{key}_miura_misfit_at_transition"] = run.misfit_at_transition
        for eta in p.etas:
            fb = st.flat[float(eta)]
            key = f"eta{np.rad2deg(eta):g}"
            summary[f"{key}_flat_buckling_N"] = fb.load_factor[:3].tolist()
            summary[f"{key}_flat_mode_miura_overlap"] = fb.miura_overlap[:3].tolist()
            double = abs(eta - np.pi / 2) < 1e-9  # rigid velocity undefined at the branch point
            summary[f"{key}_flat_miura_load_N"] = None if double else fb.miura_load
        if transitions:
            summary["eta90_E_factors"] = sorted(transitions)
            ts = [transitions[f] for f in sorted(transitions)]
            summary["eta90_transition_theta_by_E_deg"] = ts
            falls = None not in ts and bool(np.all(np.diff(ts) < 0))
            summary["eta90_transition_trend_with_E"] = (
                "decreasing" if falls else "not decreasing" if None not in ts else
                "undetermined (flagged or transition-free paths)")
            summary["eta90_flagged_E_factors"] = [f for f in sorted(transitions)
                                                  if transitions[f] is None]
        from .stiffness import READINGS

        readings = {}  # max |beta - beta_rigid| before locking under each reading
        for name in READINGS:
            tag = "" if name == "paper" else f"_{name}"
            row = {}
            for e in p.etas:
                if abs(e - np.pi / 2) > 1e-9:
                    k = f"eta{np.rad2deg(e):g}{tag}"
                    ok = summary.get(f"{k}_converged") and not summary.get(f"{k}_left_branch")
                    # a flagged path gives no deviation (None), its theta range with it
                    row[f"eta{np.rad2deg(e):g}_max_beta_dev_deg"] = (
                        summary.get(f"{k}_max_beta_dev_deg") if ok else None)
                    row[f"eta{np.rad2deg(e):g}_theta_end_deg"] = summary.get(f"{k}_theta_end_deg")
            if any(v is not None for v in row.values()):
                readings[name] = row
        summary["readings"] = readings or None
        ctx.stage("figures")
        figs = {"folding_paths": figures.folding_paths_figure(ds),
                "load_displacement": figures.load_displacement_figure(ds)}
        return PipelineResult(dataset=ds, summary=summary, figures=figs)
