"""Pipelines of the bar-and-hinge mechanics: ``folding_paths`` and ``stiffness``."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import xarray as xr

from ..assembly import AssemblyParams
from ..cases import param
from ..geometry import Link, MiuraCell
from ..pipeline import Pipeline, PipelineResult, RunContext
from ..stack import Stack
from .materials import Material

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


class Stiffness(Pipeline):
    name = "stiffness"
    description = "locked-state linear stiffness K_x, K_y, K_z vs eta, eta*, K*, sensitivity"
    Params = StiffnessParams

    def stack(self, p: StiffnessParams) -> Stack:
        """The basic assembly at the paper's isotropic link angle eta* = 56 deg (the study
        sweeps eta; this is the design its headline is about)."""
        return Stack.basic_assembly(p.cell(), p.link(np.deg2rad(PAPER_ETA_STAR_DEG)))

    def run(self, p: StiffnessParams, ctx: RunContext) -> PipelineResult:
        from ..kinematics import locking_angle_grid
        from . import figures
        from .stiffness import (
            ENERGY_GROUPS,
            energy_shares,
            eta_sweep,
            isotropic_point,
            polar_stiffness,
        )

        t0 = time.perf_counter()
        quick = ctx.quick
        cell = MiuraCell(p.a, p.b, p.gamma)
        sheet = Material(p.E1, p.nu, p.t1)
        base = dict(supports=p.supports, locks=p.locks, lock_factor=p.lock_factor,
                    sheet_bending_factor=p.sheet_bending_factor,
                    u=(p.u1, p.u2), v=p.v, sheet=sheet)
        n_eta = min(p.n_eta, 37) if quick else p.n_eta
        eta = np.linspace(0.0, np.pi, n_eta)

        def lmat(t: float) -> Material:
            return Material(p.E2, p.nu, t)

        C = eta_sweep(cell, eta, p.theta, p.d, p.w, p.t, link_material=lmat(p.t), **base)
        K = 1.0 / np.einsum("nii->ni", C)
        step = np.deg2rad(3.0) if quick else p.search_step
        search = np.arange(step, np.pi / 2 + 1e-12, step)

        def star(cell_=cell, theta=p.theta, d=p.d, w=p.w, t=p.t, coarse=False, **over):
            kw = {**base, **over}
            ok, rows = [], []
            for e in search[1::2] if coarse else search:  # coarse: the exponent fits
                try:
                    rows.append(eta_sweep(cell_, [e], theta, d, w, t,
                                          link_material=lmat(t), **kw)[0])
                    ok.append(e)
                except ValueError:  # wide links do not fit the panel at this eta: drop it
                    pass
            if len(ok) < 2:
                return np.nan, np.nan
            grid, Cs = np.array(ok), np.array(rows)
            try:  # a choice with no K_x = K_y crossing gives NaN (reported)
                ip = isotropic_point(grid, 1 / Cs[:, 0, 0], 1 / Cs[:, 1, 1])
            except ValueError:
                return np.nan, np.nan
            return ip.eta, ip.K

        ip = isotropic_point(eta, K[:, 0], K[:, 1])
        eta_star, K_star = star()  # refined on the search grid
        C_star = eta_sweep(cell, [eta_star], p.theta, p.d, p.w, p.t, link_material=lmat(p.t),
                           **base)[0]
        phi = np.linspace(0.0, 2 * np.pi, 73)
        polar_eta = np.array(sorted(set(np.round(list(p.polar_eta) + [eta_star], 12))))
        Cp = eta_sweep(cell, polar_eta, p.theta, p.d, p.w, p.t, link_material=lmat(p.t), **base)
        Kxy = polar_stiffness(Cp, phi)
        Kxy_all = polar_stiffness(C, phi)
        coupling = abs(0.5 * (C_star[0, 1] + C_star[1, 0])) / np.sqrt(C_star[0, 0] * C_star[1, 1])
        # where the strain energy goes at eta* (why the K* exponents differ from the paper's)
        shares = {ax: energy_shares(cell, Link(eta_star, p.d, p.w, p.t), p.theta, i,
                                    link_material=lmat(p.t), **base)
                  for i, ax in enumerate("xy")}

        gammas = np.array(p.gammas[::3] if quick else p.gammas)
        gs = [star(cell_=MiuraCell(p.a, p.b, float(g))) for g in gammas]
        eta_g = np.array([s[0] for s in gs])
        K_g = np.array([s[1] for s in gs])

        sens_rows: list[tuple[str, str, float, float]] = []
        exps: dict[str, float] = {}
        exps_stiff: dict[str, float] = {}
        if p.sensitivity:
            thetas = p.sens_theta[::2] if quick else p.sens_theta
            for th in thetas:
                sens_rows.append(("theta_deg", f"{np.rad2deg(th):g}", *star(theta=th)))
            for s in (("axis", "clamped") if quick else ("axis", "edge", "corner", "clamped")):
                sens_rows.append(("supports", s, *star(supports=s)))
            for lk in (("a_line", "all") if quick else ("a_line", "mixed_j1", "mixed_j2", "all",
                                                        "none")):
                sens_rows.append(("locks", lk, *star(locks=lk)))
            for lf in (p.sens_lock_factor[::2] if quick else p.sens_lock_factor):
                sens_rows.append(("lock_factor", f"{lf:g}", *star(lock_factor=lf)))
            for u1 in p.sens_u1:
                sens_rows.append(("u1", f"{u1:.3g}", *star(u=(u1, 1 - u1))))
            for sb in (p.sens_sheet_bending[-1:] if quick else p.sens_sheet_bending):
                sens_rows.append(("sheet_bending_factor", f"{sb:g}",
                                  *star(sheet_bending_factor=sb)))
            facs = np.array(p.scale_factors)

            def exponent(name: str, tag: str = "", **over) -> float:
                vals = {"d": p.d, "w": p.w, "t": p.t}[name] * facs
                ks = np.array([star(**{name: float(v)}, coarse=True, **over)[1]
                               for v in vals])
                ok = np.isfinite(ks)
                for v, kk in zip(vals, ks, strict=True):
                    sens_rows.append((f"scale_{name}{tag}", f"{v:g}", np.nan, kk))
                return (float(np.polyfit(np.log(vals[ok]), np.log(ks[ok]), 1)[0])
                        if ok.sum() >= 2 else float("nan"))

            for name in ("d", "w", "t"):
                exps[name] = exponent(name)
            if p.sens_sheet_bending and not quick:
                sb = max(p.sens_sheet_bending)
                exps_stiff = {name: exponent(name, f"_kb{sb:g}", sheet_bending_factor=sb)
                              for name in ("d", "w", "t")}

        # a self-locking design cannot deploy past its locking angle: at a larger theta
        # the rigid state interpenetrates (no contact model), so such points are flagged
        lock = locking_angle_grid(cell, eta, p.d)
        reach = p.theta <= lock + 1e-12
        ds = xr.Dataset(
            {
                "K_x": ("eta", K[:, 0], dict(units="N/m", long_name="stiffness along x")),
                "K_y": ("eta", K[:, 1], dict(units="N/m", long_name="stiffness along y")),
                "K_z": ("eta", K[:, 2], dict(units="N/m", long_name="stiffness along z")),
                "locking_angle": ("eta", np.rad2deg(lock), dict(
                    units="deg", long_name="self-locking angle (90: flat-foldable)")),
                "reachable": ("eta", reach, dict(
                    long_name="theta <= locking angle (else the rigid state interpenetrates)")),
                "compliance": (("eta", "axis", "load"), C,
                               dict(units="m/N", long_name="mean top-node displacement per N")),
                "K_xy": (("eta_polar", "phi"), Kxy,
                         dict(units="N/m", long_name="in-plane stiffness by load direction")),
                "eta_star_gamma": ("gamma", np.rad2deg(eta_g),
                                   dict(units="deg", long_name="isotropic link orientation")),
                "K_star_gamma": ("gamma", K_g, dict(units="N/m",
                                                    long_name="isotropic in-plane stiffness")),
            },
            coords={
                "eta": ("eta", np.rad2deg(eta), dict(units="deg", long_name="link orientation")),
                "axis": ["x", "y", "z"], "load": ["x", "y", "z"],
                "eta_polar": ("eta_polar", np.rad2deg(polar_eta), dict(units="deg")),
                "phi": ("phi", np.rad2deg(phi), dict(units="deg", long_name="load direction")),
                "gamma": ("gamma", np.rad2deg(gammas), dict(units="deg")),
            },
        )
        if sens_rows:
            ds["sens_eta_star"] = ("run", np.rad2deg([r[2] for r in sens_rows]),
                                   dict(units="deg", long_name="eta* of the sensitivity run"))
            ds["sens_K_star"] = ("run", np.array([r[3] for r in sens_rows]),
                                 dict(units="N/m", long_name="K* of the sensitivity run"))
            ds = ds.assign_coords(run=[f"{r[0]}={r[1]}" for r in sens_rows])
        wall = time.perf_counter() - t0
        ds.attrs.update(solver="sparse LU (SuperLU), one factorisation per eta, 3 load cases",
                        mesh_nodes=56, wall_s=wall, theta_deg=float(np.rad2deg(p.theta)),
                        supports=p.supports, locks=p.locks, lock_factor=p.lock_factor)

        # K* / max K_xy over all eta (no reachability filter) at other fold angles too
        ratio_theta = {}
        for th_deg in (15.0, 30.0):
            th = float(np.deg2rad(th_deg))
            C_th = eta_sweep(cell, eta, th, p.d, p.w, p.t, link_material=lmat(p.t), **base)
            known = [r[3] for r in sens_rows if r[:2] == ("theta_deg", f"{th_deg:g}")]
            k_th = known[0] if known else star(theta=th)[1]
            ratio_theta[f"K_star_over_K_xy_max_theta{th_deg:g}"] = float(
                k_th / np.nanmax(polar_stiffness(C_th, phi)))
        finite = [r for r in sens_rows if np.isfinite(r[2]) and np.isfinite(r[3])]
        closest_eta = min(finite, key=lambda r: abs(np.rad2deg(r[2]) - PAPER_ETA_STAR_DEG),
                          default=None)
        closest_K = min(finite, key=lambda r: abs(np.log(r[3] / PAPER_K_STAR)), default=None)
        summary = {
            "eta_star_deg": float(np.rad2deg(eta_star)),
            "K_star_N_per_m": float(K_star),
            "eta_star_coarse_deg": float(np.rad2deg(ip.eta)),
            "eta_crossings_deg": np.rad2deg(ip.crossings).tolist(),
            "K_xy_max_N_per_m": float(np.nanmax(Kxy_all)),
            "K_xy_max_reachable_N_per_m": float(np.nanmax(Kxy_all[reach])),
            "K_star_over_K_xy_max": float(K_star / np.nanmax(Kxy_all)),
            "K_star_over_K_xy_max_reachable": float(K_star / np.nanmax(Kxy_all[reach])),
            **ratio_theta,
            "eta_unreachable_deg": [float(np.rad2deg(eta[~reach].min())),
                                    float(np.rad2deg(eta[~reach].max()))] if (~reach).any()
            else None,
            "K_z_min_N_per_m": float(K[:, 2].min()),
            "Kz_over_Kxy_min": float(np.min(K[:, 2] / K[:, :2].max(axis=1))),
            "coupling_at_eta_star": float(coupling),
            "energy_shares_at_eta_star": {ax: {g: sh[g] for g in ENERGY_GROUPS}
                                          for ax, sh in shares.items()},
            "sheet_bending_share_at_eta_star": float(np.mean(
                [sh["bending_link_panels"] + sh["bending_plain_panels"]
                 for sh in shares.values()])),
            "paper_eta_star_deg": PAPER_ETA_STAR_DEG,
            "paper_K_star_N_per_m": PAPER_K_STAR,
            "K_star_over_paper": float(K_star / PAPER_K_STAR),
            "eta_star_gamma_deg": dict(zip(np.rad2deg(gammas).round(6).tolist(),
                                           np.rad2deg(eta_g).tolist(), strict=True)),
            "K_star_gamma_N_per_m": dict(zip(np.rad2deg(gammas).round(6).tolist(),
                                             K_g.tolist(), strict=True)),
            "exponent_d": exps.get("d"), "exponent_w": exps.get("w"),
            "exponent_t": exps.get("t"),
            "exponents_stiff_sheet_panels": exps_stiff or None,
            "sheet_bending_factor_of_stiff_panels": (max(p.sens_sheet_bending)
                                                     if exps_stiff else None),
            "sensitivity": {f"{r[0]}={r[1]}": {"eta_star_deg": float(np.rad2deg(r[2])),
                                               "K_star_N_per_m": float(r[3])}
                            for r in sens_rows},
            "closest_eta_star": None if closest_eta is None else
            f"{closest_eta[0]}={closest_eta[1]}: {np.rad2deg(closest_eta[2]):.2f} deg",
            "closest_K_star": None if closest_K is None else
            f"{closest_K[0]}={closest_K[1]}: {closest_K[3]:.3g} N/m",
            "wall_s_pipeline": wall,
        }
        figs = {
            "stiffness_vs_eta": figures.stiffness_vs_eta(ds, eta_star, K_star),
            "polar_stiffness": figures.polar(ds, eta_star),
            "eta_star_gamma": figures.eta_star_gamma(ds),
        }
        if sens_rows:
            figs["sensitivity"] = figures.sensitivity(ds, PAPER_ETA_STAR_DEG, PAPER_K_STAR)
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


class FoldingPaths(Pipeline):
    name = "folding_paths"
    description = "elastic folding paths (MGDCM) vs the rigid paths for eta = 60, 120, 90 deg"
    Params = FoldingPathsParams

    def stack(self, p: FoldingPathsParams) -> Stack:
        """The basic assembly of the first path's link angle ``etas[0]``."""
        return Stack.basic_assembly(p.cell(), p.link(p.etas[0]))

    def run(self, p: FoldingPathsParams, ctx: RunContext) -> PipelineResult:
        from ..kinematics import classify
        from ..stack import Stack
        from . import figures
        from .folding import flat_buckling, fold_path, folding_setup, miura_misfit

        t0 = time.perf_counter()
        cell = MiuraCell(p.a, p.b, p.gamma)
        n_steps = min(p.n_steps, 40) if ctx.quick else p.n_steps
        sheet0 = Material(p.E1, p.nu, p.t1)
        link0 = Material(p.E2, p.nu, p.t)
        n_steps_90 = min(p.n_steps_90, 450) if ctx.quick else p.n_steps_90

        def path(eta: float, f: float = 1.0, kb: float = 1.0):
            st = Stack.basic_assembly(cell, Link(float(eta), p.d, p.w, p.t))
            sm = sheet0.scaled(f) if p.E_scaled in ("sheets", "both") else sheet0
            lm = link0.scaled(f) if p.E_scaled in ("links", "both") else link0
            if abs(eta - np.pi / 2) < 1e-9:
                # double branch: start flat on the sway branch (rigid, stress-free); its
                # sway-to-fold snap-back needs smaller steps than lam0 = 0.2 (with 0.2 the
                # path after the snap depends on the step: docs/mechanics.md)
                setup = folding_setup(st, sheet=sm, link=lm, supports=p.supports,
                                      perturb=p.perturb, beta0=p.beta0_90)
                return fold_path(setup, n_steps=n_steps_90, lam0=p.lam0_90,
                                 theta_max=p.theta_max)
            setup = folding_setup(st, sheet=sm, link=lm, supports=p.supports,
                                  perturb=p.perturb, theta0=p.theta0, sheet_bending_factor=kb)
            return fold_path(setup, n_steps=n_steps, lam0=p.lam0, theta_max=p.theta_max)

        runs = [(f"eta={np.rad2deg(eta):g}", float(eta), 1.0, path(float(eta)))
                for eta in p.etas]
        if p.sens_sheet_bending != 1.0:
            runs += [(f"eta={np.rad2deg(eta):g},KB={p.sens_sheet_bending:g}", float(eta), 1.0,
                      path(float(eta), kb=p.sens_sheet_bending))
                     for eta in p.etas if abs(eta - np.pi / 2) > 1e-9]
        if any(abs(e - np.pi / 2) < 1e-9 for e in p.etas):
            for f in (p.E_factors[::2] if ctx.quick else p.E_factors):
                if f != 1.0:
                    runs.append((f"eta=90,E={f:g}E0", np.pi / 2, f, path(np.pi / 2, f)))
        n = max(len(r[3].theta) for r in runs)

        def pad(a):
            out = np.full(n, np.nan)
            out[: len(a)] = a
            return out

        ds = xr.Dataset(
            {
                "theta": (("path", "step"), np.rad2deg([pad(r[3].theta) for r in runs]),
                          dict(units="deg", long_name="fold angle of the bottom sheet")),
                "beta": (("path", "step"), np.rad2deg([pad(r[3].beta) for r in runs]),
                         dict(units="deg", long_name="mean link rotation angle")),
                "beta_rigid": (("path", "step"), np.rad2deg([pad(r[3].beta_rigid) for r in runs]),
                               dict(units="deg", long_name="rigid-path beta at that theta")),
                "beta_spread": (("path", "step"),
                                np.rad2deg([pad(r[3].beta_spread) for r in runs]),
                                dict(units="deg", long_name="max - min beta over the links")),
                "force": (("path", "step"), [pad(r[3].lam) for r in runs],
                         dict(units="N", long_name="folding force per load node")),
                "delta": (("path", "step"), [pad(r[3].delta) for r in runs],
                          dict(units="m", long_name="mean displacement along -x")),
                "iterations": (("path", "step"),
                               [pad(r[3].path.iterations.astype(float)) for r in runs],
                               dict(units="1", long_name="MGDCM iterations")),
            },
            coords={"path": [r[0] for r in runs], "step": np.arange(n),
                    "eta": ("path", [np.rad2deg(r[1]) for r in runs], dict(units="deg")),
                    "E_factor": ("path", [r[2] for r in runs])},
        )
        wall = time.perf_counter() - t0
        ds.attrs.update(solver="MGDCM", wall_s=wall, supports=p.supports, perturb=p.perturb,
                        messages="; ".join(f"{r[0]}: {r[3].path.message}" for r in runs))
        summary: dict = {"wall_s_pipeline": wall}
        transitions: dict[float, float | None] = {}  # E factor -> eta = 90 deg limit point
        for name, eta, e_factor, fp in runs:
            key = name.replace("=", "").replace(",", "_")
            lock = classify(cell, Link(eta, p.d, p.w, p.t)).locking_angle
            before = fp.theta <= lock  # past self-locking the layers would interpenetrate
            dev = np.abs(fp.beta - fp.beta_rigid)[before]
            summary[f"{key}_locking_angle_deg"] = float(np.rad2deg(lock))
            summary[f"{key}_max_beta_dev_deg"] = float(np.rad2deg(dev.max()))
            # is the bottom sheet still a rigid Miura? (12 increments before locking)
            if abs(eta - np.pi / 2) > 1e-9:
                ks = np.unique(np.linspace(0, np.flatnonzero(before)[-1], 12).astype(int))
                summary[f"{key}_max_miura_misfit"] = max(
                    miura_misfit(fp.mesh, fp.path.x[k]) for k in ks)
            summary[f"{key}_theta_end_deg"] = float(np.rad2deg(fp.theta[-1]))
            summary[f"{key}_converged"] = bool(fp.path.converged)
            summary[f"{key}_increments"] = fp.path.n_increments
            summary[f"{key}_wall_s"] = fp.path.wall_s
            if abs(eta - np.pi / 2) < 1e-9:
                k_tr = fp.transition_increment()
                theta_tr = None if k_tr is None else float(np.rad2deg(fp.theta[k_tr]))
                transitions[e_factor] = theta_tr
                summary[f"{key}_transition_theta_deg"] = theta_tr
                summary[f"{key}_transition_force_N"] = (None if k_tr is None else
                                                        float(fp.lam[k_tr]))
                summary[f"{key}_miura_misfit_at_transition"] = (
                    None if k_tr is None else miura_misfit(fp.mesh, fp.path.x[k_tr]))
        # why the exactly flat start fails (docs/mechanics.md): linear buckling of the
        # flat assembly under the folding load, against the pure Miura folding field
        for eta in p.etas:
            st = Stack.basic_assembly(cell, Link(float(eta), p.d, p.w, p.t))
            fb = flat_buckling(folding_setup(st, sheet=sheet0, link=link0, supports=p.supports,
                                             perturb=p.perturb, theta0=0.0))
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
            summary["eta90_transition_trend_with_E"] = "decreasing" if falls else "not decreasing"
        figs = {"folding_paths": figures.folding_paths(ds),
                "load_displacement": figures.load_displacement(ds)}
        return PipelineResult(dataset=ds, summary=summary, figures=figs)
