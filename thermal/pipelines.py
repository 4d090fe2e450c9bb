"""Pipelines of the heat shield: ``heat_shield`` (deployed and swayed states) and
``heat_shield_trade`` (the N x n x sway-state trade study).

Both build the shield's :class:`origami_core.stack.Stack` (eta = 90 deg, triangular
layers, links at three corners) and read the number of layers, the collapsed
gaps and the link counts from its states; nothing thermal is typed in twice.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import xarray as xr

from origami_core.cases import param
from origami_core.pipeline import Pipeline, PipelineResult, RunContext
from origami_core.stack import Stack

from .constants import ALUMINIUM_DENSITY, PAPER_SHIELD, SIGMA, T_SPACE
from .materials import CONDUCTIVITIES, conductivity_model, emissivity_model
from .models import PLATE_MODELS, ThermalSetup, paper_states, plate_view_factor, solve_states
from .paper import paper_link_share
from .shield import heat_shield_stack, shield_state, sway_betas, top_collapse_masks

__all__ = ["ShieldParams", "HeatShieldParams", "TradeParams", "HeatShield", "HeatShieldTrade"]

_CONDUCTIVITY_MODELS = ("constant", *CONDUCTIVITIES)
_P = PAPER_SHIELD  # the defaults: the paper's shield, Eq. Thermal_R inputs


@dataclass(frozen=True)
class ShieldParams:
    """Design, materials and boundary conditions shared by both heat-shield pipelines."""

    nx: int = param(12, "triangle base width in panels (Sheet.triangle)", lo=2, hi=200)
    ny: int = param(9, "triangle height in panel rows (Sheet.triangle)", lo=2, hi=200)
    gamma: float = param(np.deg2rad(60.0), "Miura sector angle", angle=True, lo=0, hi=90,
                         lo_open=True, hi_open=True)
    area: float = param(_P["area"], "area of one layer; the cell (a = b) is scaled to give it",
                        unit="m^2", lo=0.0, hi=1e4, lo_open=True)
    link_length: float = param(_P["link_length"], "link length d = layer spacing", unit="m",
                               lo=0.0, hi=100.0, lo_open=True)
    link_width: float = param(_P["link_width"], "link width w", unit="m", lo=0.0, hi=100.0,
                              lo_open=True)
    link_thickness: float = param(_P["link_thickness"], "link thickness t", unit="m", lo=0.0,
                                  hi=1.0, lo_open=True)
    T_hot: float = param(_P["T_hot"], "hot (sun) side temperature T1", unit="K", lo=0.0, hi=1e5,
                         lo_open=True)
    T_cold: float = param(_P["T_cold"], "cold (instrument) side temperature T2 (> 0: eps(T) "
                          "and k(T) of the coupled model vanish at 0 K)", unit="K",
                          lo=0.0, hi=1e5, lo_open=True)
    emissivity: float = param(_P["emissivity"], "emissivity of the sheets (paper: aluminium)",
                              lo=0.0, hi=1.0, lo_open=True)
    conductivity: float = param(_P["conductivity"], "conductivity of the links (paper: aluminium)",
                                unit="W/m/K", lo=0.0, hi=1e4)
    sigma: float = param(_P["sigma"], "Stefan-Boltzmann constant of Eq. Thermal_R (the paper's "
                         "rounded value; the coupled models use CODATA 5.670374419e-8)",
                         unit="W/m^2/K^4", lo=0.0, hi=1e-6, lo_open=True)
    emissivity_model: str = param("hagen-rubens", "eps(T) of the coupled model",
                                  choices=("constant", "hagen-rubens"))
    emissivity_exponent: float = param(0.5, "eps ~ T^exponent (Hagen-Rubens: 0.5)", lo=0.0,
                                       hi=4.0)
    emissivity_T_ref: float = param(300.0, "temperature at which eps = emissivity", unit="K",
                                    lo=0.0, hi=1e5, lo_open=True)
    conductivity_model: str = param("al1100", "k(T) of the coupled model (NIST fits)",
                                    choices=_CONDUCTIVITY_MODELS)
    h_contact: float = param(100.0, "contact conductance of a collapsed gap (inf: merge)",
                             unit="W/m^2/K", lo=0.0, hi=1e12, lo_open=True, allow_inf=True)
    hot_side: str = param("bottom", "which outer layer faces the sun", choices=("bottom", "top"))
    T_env: float = param(T_SPACE, "temperature of space seen through the rims", unit="K",
                         lo=0.0, hi=1e5)

    def __post_init__(self) -> None:
        if self.T_cold >= self.T_hot:
            raise ValueError(f"T_cold = {self.T_cold:g} K must be below T_hot = "
                             f"{self.T_hot:g} K; allowed range (0, T_hot) K")

    def setup(self, **over) -> ThermalSetup:
        """The coupled model's setup (eps(T), k(T), CODATA sigma, contact h_c)."""
        kw = dict(T_hot=self.T_hot, T_cold=self.T_cold,
                  emissivity=emissivity_model(self.emissivity_model, self.emissivity,
                                              T_ref=self.emissivity_T_ref,
                                              exponent=self.emissivity_exponent),
                  conductivity=conductivity_model(self.conductivity_model, self.conductivity),
                  h_contact=self.h_contact, T_env=self.T_env, sigma=SIGMA,
                  hot_side=self.hot_side)
        kw.update(over)
        return ThermalSetup(**kw)

    def paper_setup(self, **over) -> ThermalSetup:
        """The paper's model as a coupled solve: constant eps, k, its sigma, merged contacts."""
        kw = dict(T_hot=self.T_hot, T_cold=self.T_cold, emissivity=self.emissivity,
                  conductivity=self.conductivity, h_contact=np.inf, sigma=self.sigma,
                  hot_side=self.hot_side)
        kw.update(over)
        return ThermalSetup(**kw)

    def stack_for(self, n_layers: int) -> Stack:
        return heat_shield_stack(n_layers=n_layers, nx=self.nx, ny=self.ny, gamma=self.gamma,
                                 area=self.area, link_length=self.link_length,
                                 link_width=self.link_width, link_thickness=self.link_thickness)


@dataclass(frozen=True)
class HeatShieldParams(ShieldParams):
    n_layers: int = param(7, "layers of the shield", lo=2, hi=200)
    swayed_gaps: int = param(2, "top gaps collapsed by the 90 deg sway in the swayed state",
                             lo=0, hi=198)
    swayed_beta: float = param(0.0, "link angle of a swayed gap (0 or 180 deg: lying flat)",
                               angle=True, choices=(0.0, 180.0))
    plate_model: str = param("monte-carlo", "view factor of the finite-plate model",
                             choices=PLATE_MODELS)
    mc_rays: int = param(200_000, "rays of the Monte Carlo view factor", lo=1000, hi=100_000_000)
    emissivity_outer: float = param(1.0, "emissivity of the cold layer's outer face (passive "
                                    "radiator variant)", lo=0.0, hi=1.0, lo_open=True)
    h_sweep_min: float = param(1e-3, "smallest h_c of the contact sweep", unit="W/m^2/K",
                               lo=0.0, hi=1e12, lo_open=True)
    h_sweep_max: float = param(1e6, "largest h_c of the contact sweep", unit="W/m^2/K",
                               lo=0.0, hi=1e12, lo_open=True)
    n_h_sweep: int = param(37, "points of the contact sweep", lo=2, hi=10_000)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.swayed_gaps > self.n_layers - 2:
            raise ValueError(f"swayed_gaps = {self.swayed_gaps} must leave one open gap; "
                             f"allowed range [0, {self.n_layers - 2}] for n_layers = "
                             f"{self.n_layers}")
        if self.h_sweep_max <= self.h_sweep_min:
            raise ValueError(f"h_sweep_max = {self.h_sweep_max:g} must exceed h_sweep_min = "
                             f"{self.h_sweep_min:g}")


@dataclass(frozen=True)
class TradeParams(ShieldParams):
    N_min: int = param(2, "fewest layers of the trade", lo=2, hi=200)
    N_max: int = param(20, "most layers of the trade", lo=2, hi=200)
    n_max: int = param(100, "most links per gap of the trade", lo=0, hi=10_000)
    sway_design: int = param(7, "design whose every sway state is solved", lo=2, hi=12)
    n_marks: tuple[int, ...] = param((3, 12, 48), "link counts reported in the summary", lo=0,
                                     hi=10_000)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.N_max < self.N_min:
            raise ValueError(f"N_max = {self.N_max} must be >= N_min = {self.N_min}")


def _v(dims, data, units, long_name):
    """A Dataset variable; ``units=None`` for flags (no unit), "1" for dimensionless."""
    attrs = dict(long_name=long_name) if units is None else dict(units=units,
                                                                  long_name=long_name)
    return (dims, np.asarray(data), attrs)


class HeatShield(Pipeline):
    name = "heat_shield"
    description = ("heat shield: deployed and swayed states, layer temperatures, R and heat "
                   "load (Eq. Thermal_R and a coupled eps(T), k(T) model)")
    Params = HeatShieldParams

    def stack(self, p: HeatShieldParams) -> Stack:
        return p.stack_for(p.n_layers)

    def run(self, p: HeatShieldParams, ctx: RunContext) -> PipelineResult:
        from . import figures

        t0 = time.perf_counter()
        stack = self.stack(p)
        G = stack.n_gaps
        masks = np.stack([np.zeros(G, bool), top_collapse_masks(G)[p.swayed_gaps]])
        deployed = shield_state(stack.state(0.0, sway_betas(masks[0], p.swayed_beta)))
        swayed = shield_state(stack.state(0.0, sway_betas(masks[1], p.swayed_beta)), deployed)
        states = [deployed, swayed]
        names = ["deployed", "swayed"]

        # 1. the paper's formula, N and n read from the states
        ctx.stage("paper formula and coupled solves", total=4)
        R_paper = paper_states(states, p.paper_setup(), emissivity=p.emissivity,
                               conductivity=p.conductivity)[:, 0]
        # 2. the same physics as a coupled per-layer solve (must equal 1.)
        const = solve_states(states, p.paper_setup())
        # 3. beyond the paper: eps(T), k(T), CODATA sigma, contact h_c, infinite plates
        setup = p.setup()
        coupled = solve_states(states, setup)
        # 4. finite plates: view factor from the layer geometry, rim losses to space
        ctx.stage("view factors and finite plates")
        rays = min(p.mc_rays, 20_000) if ctx.quick else p.mc_rays
        vf = {m: plate_view_factor(deployed, m, rays) for m in ("disc", "edge")}
        vf_mc, vf_se = deployed.view_factor_mc(n_rays=rays)
        vf["monte-carlo"] = vf_mc
        F_used = vf.get(p.plate_model, 1.0) if p.plate_model != "infinite" else 1.0
        finite = solve_states(states, setup, view_factors=[F_used, F_used])
        # 5. a passive cold side: the cold layer radiates to space instead of being held
        radiating = solve_states(states, p.setup(cold_boundary="radiating",
                                                 emissivity_outer=p.emissivity_outer))
        radiating_f = solve_states(states, p.setup(cold_boundary="radiating",
                                                   emissivity_outer=p.emissivity_outer),
                                   view_factors=[F_used, F_used])
        # 6. link share vs n (Eq. Thermal_R; independent of N) and contact sweep
        ctx.stage("link share and contact sweep")
        marks = np.array([3, 12, 48])
        pkw = dict(T_hot=p.T_hot, T_cold=p.T_cold, area=deployed.area,
                   link_length=deployed.link_length, link_width=deployed.link_width,
                   link_thickness=deployed.link_thickness, emissivity=p.emissivity,
                   conductivity=p.conductivity, sigma=p.sigma)
        share = paper_link_share(deployed.n_open, marks, **pkw)
        coupled_share = solve_states([deployed], setup, links=marks).link_share[0]
        n_h = min(p.n_h_sweep, 10) if ctx.quick else p.n_h_sweep
        h = np.logspace(np.log10(p.h_sweep_min), np.log10(p.h_sweep_max), n_h)
        sweeps = [solve_states([swayed], p.setup(h_contact=float(hv))) for hv in h]
        R_h = np.array([s.R[0, 0] for s in sweeps])
        R_h_merged = solve_states([swayed], p.setup(h_contact=np.inf)).R[0, 0]

        models = ["paper", "coupled", "finite"]
        sols = [const, coupled, finite]
        T = np.stack([s.T[:, 0, :] for s in sols])
        q_gap = np.stack([s.q_gap[:, 0, :] for s in sols])
        R = np.stack([R_paper, coupled.R[:, 0], finite.R[:, 0]])
        q_cold = np.stack([s.q_cold[:, 0] for s in sols])
        q_hot = np.stack([s.q_hot[:, 0] for s in sols])
        A = deployed.area
        rel = np.abs(const.R[:, 0] / R_paper - 1.0)
        ds = xr.Dataset(
            {
                "T": _v(("model", "state", "layer"), T, "K", "layer temperature"),
                "q_gap": _v(("model", "state", "gap"), q_gap, "W m-2",
                            "heat flux leaving the lower layer of each gap"),
                "R": _v(("model", "state"), R, "m2 K W-1",
                        "thermal resistance (T_hot - T_cold) / q_cold"),
                "q_cold": _v(("model", "state"), q_cold, "W m-2",
                             "heat flux reaching the cold layer"),
                "q_hot": _v(("model", "state"), q_hot, "W m-2", "heat flux leaving the hot layer"),
                "Q_cold": _v(("model", "state"), q_cold * A, "W",
                             "heat load on the cold side, q_cold A"),
                "collapsed": _v(("state", "gap"), masks, None, "gap collapsed by the sway"),
                "clearance": _v(("state", "gap"), np.stack([s.clearance for s in states]), "m",
                                "clearance between neighbouring layers (Stack state)"),
                "links": _v(("state", "gap"), np.stack([s.links for s in states]), "1",
                            "links in each gap (Stack link sites)"),
                "N_open": _v(("state",), [s.n_open for s in states], "1",
                             "layers left when collapsed gaps merge"),
                "T_cold_passive": _v(("plate", "state"),
                                     np.stack([radiating.T_cold[:, 0], radiating_f.T_cold[:, 0]]),
                                     "K", "cold-layer temperature when it radiates to space"),
                "link_share_paper": _v(("n_mark",), share, "1",
                                       "share of the heat through the links (Eq. Thermal_R)"),
                "link_share_coupled": _v(("n_mark",), coupled_share, "1",
                                         "share of the heat through the links (coupled)"),
                "R_swayed_vs_h": _v(("h_contact",), R_h, "m2 K W-1",
                                    "R of the swayed state vs contact conductance (coupled)"),
                "view_factor": _v(("plate_model",), [vf["disc"], vf["edge"], vf["monte-carlo"]],
                                  "1", "view factor between neighbouring layers"),
            },
            coords={
                "model": ("model", models, {"long_name": "paper: Eq. Thermal_R constants; "
                                            "coupled: eps(T), k(T), h_c; finite: + view factor"}),
                "state": ("state", names),
                "layer": ("layer", np.arange(p.n_layers), {"long_name": "layer (0: bottom)"}),
                "gap": ("gap", np.arange(G), {"long_name": "gap between layers g and g+1"}),
                "n_mark": ("n_mark", marks, {"units": "1", "long_name": "links per gap"}),
                "h_contact": ("h_contact", h, {"units": "W m-2 K-1"}),
                "plate": ("plate", ["infinite", p.plate_model]),
                "plate_model": ("plate_model", ["disc", "edge", "monte-carlo"]),
            },
            attrs={
                **coupled.stats(),
                "newton_iterations_max": int(max(s.iterations.max() for s in
                                                 sols + [radiating, radiating_f])),
                "view_factor_mc_stderr": vf_se,
                "view_factor_mc_rays": rays,
                "cell_a_m": float(stack.cell.a),
                "layer_perimeter_m": deployed.perimeter,
                "paper_vs_solver_max_rel_diff": float(rel.max()),
                "compute_time_s": time.perf_counter() - t0,
            },
        )
        summary = {
            "N_deployed": deployed.n_open,
            "N_swayed": swayed.n_open,
            "n_links_per_gap": int(deployed.links[0]),
            "layer_area_m2": A,
            "layer_perimeter_m": deployed.perimeter,
            "cell_a_m": float(stack.cell.a),
            "R_deployed_m2K_per_W": float(R_paper[0]),
            "R_swayed_m2K_per_W": float(R_paper[1]),
            "q_deployed_W_per_m2": float(const.q_cold[0, 0]),
            "Q_deployed_W": float(const.q_cold[0, 0] * A),
            "Q_swayed_W": float(const.q_cold[1, 0] * A),
            "R_solver_vs_paper_max_rel_diff": float(rel.max()),
            "link_share_n3": float(share[0]),
            "link_share_n12": float(share[1]),
            "link_share_n48": float(share[2]),
            "link_share_coupled_n3": float(coupled_share[0]),
            "R_deployed_coupled_m2K_per_W": float(coupled.R[0, 0]),
            "R_swayed_coupled_m2K_per_W": float(coupled.R[1, 0]),
            "R_swayed_merged_coupled_m2K_per_W": float(R_h_merged),
            "Q_deployed_coupled_W": float(coupled.q_cold[0, 0] * A),
            "view_factor_disc": vf["disc"],
            "view_factor_edge": vf["edge"],
            "view_factor_mc": vf_mc,
            "view_factor_mc_stderr": vf_se,
            "plate_model": p.plate_model,
            "R_deployed_finite_m2K_per_W": float(finite.R[0, 0]),
            "Q_deployed_finite_cold_W": float(finite.q_cold[0, 0] * A),
            "Q_deployed_finite_hot_W": float(finite.q_hot[0, 0] * A),
            "T_cold_passive_infinite_K": float(radiating.T_cold[0, 0]),
            "T_cold_passive_finite_K": float(radiating_f.T_cold[0, 0]),
            "T_layers_deployed_K": const.T[0, 0].tolist(),
            "T_layers_swayed_K": const.T[1, 0].tolist(),
            "T_layers_deployed_coupled_K": coupled.T[0, 0].tolist(),
            "newton_iterations_max": ds.attrs["newton_iterations_max"],
        }
        ctx.stage("figures")
        figs = {
            "layer_temperatures": figures.layer_temperatures_figure(ds),
            "contact_conductance": figures.contact_conductance_figure(ds, R_paper, R_h_merged),
            "states": figures.states_figure(stack, [stack.state(0.0, sway_betas(m, p.swayed_beta))
                                                    for m in masks], names),
        }
        return PipelineResult(ds, summary, figs)


class HeatShieldTrade(Pipeline):
    name = "heat_shield_trade"
    description = ("heat shield trade study: R over N layers x n links x sway states "
                   "(Eq. Thermal_R and the coupled eps(T), k(T) model)")
    Params = TradeParams

    def stack(self, p: TradeParams) -> Stack:
        return p.stack_for(p.sway_design)

    def run(self, p: TradeParams, ctx: RunContext) -> PipelineResult:
        from . import figures
        from .trade import TradeDesign, trade_study

        t0 = time.perf_counter()
        N_values = np.arange(p.N_min, p.N_max + 1)
        n_values = np.arange(0, p.n_max + 1)
        if ctx.quick:
            N_values = N_values[N_values <= max(p.N_min + 8, p.sway_design)]
            n_values = np.unique(np.concatenate([n_values[::5], [v for v in p.n_marks
                                                                 if v <= p.n_max]]))
        design = TradeDesign(nx=p.nx, ny=p.ny, gamma=p.gamma, area=p.area,
                             link_length=p.link_length, link_width=p.link_width,
                             link_thickness=p.link_thickness)
        ctx.stage("trade study", total=2)
        ds = trade_study(p.setup(), design=design, N_values=N_values, n_values=n_values,
                         sway_design=p.sway_design, paper_emissivity=p.emissivity,
                         paper_conductivity=p.conductivity, paper_sigma=p.sigma)
        # the (N - 1) scaling of Eq. Thermal_R: R / (N - 1) is the same for every N
        Rn = ds.R_paper_deployed
        per_gap = Rn / (ds.N - 1)
        linear_dev = float(np.max(np.abs(per_gap / per_gap.isel(N=0) - 1.0)))
        share = ds.link_share_paper
        n_cross = {}
        for lvl in (0.1, 0.5):
            above = share.values >= lvl
            n_cross[lvl] = int(ds.n.values[np.argmax(above)]) if above.any() else None
        sw = ds.R_coupled_sway
        summary = {
            "n_configurations": ds.attrs["n_configurations"],
            "solve_wall_time_s": ds.attrs["solve_wall_time_s"],
            "newton_iterations_max": ds.attrs["newton_iterations_max"],
            "R_paper_max_linear_deviation": linear_dev,
            "n_sway_states": int(ds.sizes["sway"]),
            "h_contact_W_per_m2K": p.h_contact,
        }
        for N in (5, 7):
            if N in ds.N.values and 3 in ds.n.values:
                summary[f"R_paper_N{N}_n3"] = float(ds.R_paper_deployed.sel(N=N, n=3))
                summary[f"R_coupled_N{N}_n3"] = float(ds.R_coupled_deployed.sel(N=N, n=3))
        for m in p.n_marks:
            if m in ds.n.values:
                summary[f"link_share_n{m}"] = float(share.sel(n=m))
        summary["n_link_share_10pct"] = n_cross[0.1]
        summary["n_link_share_50pct"] = n_cross[0.5]
        if 3 in ds.n.values:
            s3 = sw.sel(n=3)
            summary["R_sway_min_m2K_per_W"] = float(s3.min())
            summary["R_sway_max_m2K_per_W"] = float(s3.max())
            # same open-layer count, different positions of the contacts: spread of R
            spread = []
            for k in np.unique(ds.N_open_sway.values):
                vals = s3.values[ds.N_open_sway.values == k]
                spread.append(float(vals.max() / vals.min() - 1.0))
            summary["R_sway_same_N_max_rel_spread"] = max(spread)
        ds.attrs["compute_time_s"] = time.perf_counter() - t0
        ds.attrs["link_density_kg_per_m3"] = ALUMINIUM_DENSITY
        ctx.stage("figures")
        figs = {
            "R_vs_N": figures.R_vs_N_figure(ds),
            "R_vs_n": figures.R_vs_n_figure(ds),
            "pareto": figures.pareto_figure(ds),
            "sway_states": figures.sway_states_figure(ds),
        }
        return PipelineResult(ds, summary, figs)
