"""N x n trade study of the heat shield over designs and their sway states.

Designs: the paper's triangular shield with N = N_min .. N_max layers
(:func:`thermal.shield.heat_shield_stack`), each swept over n links per gap.
States: for every design, the sway states that collapse its top k gaps
(k = 0 .. N - 2); for the 7-layer design (``sway_design``) also every subset
of collapsed gaps (2^6 - 1 states).  Each state comes from
``stack.state(0, betas)``; the thermal models read its gaps.  Everything is
solved in two batched Newton calls (:func:`thermal.models.solve_states`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import xarray as xr
from numpy.typing import NDArray

from .constants import ALUMINIUM_DENSITY, PAPER_SHIELD
from .models import ThermalSetup, paper_states, solve_states
from .shield import (
    ShieldState,
    all_collapse_masks,
    heat_shield_stack,
    shield_state,
    sway_betas,
    top_collapse_masks,
)

__all__ = ["TradeDesign", "trade_states", "trade_study"]


@dataclass(frozen=True)
class TradeDesign:
    """Geometry of the designs of a trade study (see :func:`heat_shield_stack`)."""

    nx: int = 12
    ny: int = 9
    gamma: float = np.pi / 3
    area: float = PAPER_SHIELD["area"]
    link_length: float = PAPER_SHIELD["link_length"]
    link_width: float = PAPER_SHIELD["link_width"]
    link_thickness: float = PAPER_SHIELD["link_thickness"]


def trade_states(design: TradeDesign, N_values: NDArray[np.int64], sway_design: int,
                 ) -> tuple[list[ShieldState], list[ShieldState]]:
    """(top-k states of every design, every-subset states of the ``sway_design``) from the core."""
    kw = dict(nx=design.nx, ny=design.ny, gamma=design.gamma, area=design.area,
              link_length=design.link_length, link_width=design.link_width,
              link_thickness=design.link_thickness)
    topk: list[ShieldState] = []
    for N in N_values:
        stack = heat_shield_stack(n_layers=int(N), **kw)
        plan = shield_state(stack.state(0.0, sway_betas(np.zeros(N - 1, bool))))
        for mask in top_collapse_masks(int(N) - 1):
            topk.append(shield_state(stack.state(0.0, sway_betas(mask)), plan))
    stack = heat_shield_stack(n_layers=sway_design, **kw)
    plan = shield_state(stack.state(0.0, sway_betas(np.zeros(sway_design - 1, bool))))
    subsets = [shield_state(stack.state(0.0, sway_betas(m)), plan)
               for m in all_collapse_masks(sway_design - 1)]
    return topk, subsets


def _var(data, dims, units, long_name):
    return xr.Variable(dims, np.asarray(data), attrs=dict(units=units, long_name=long_name))


def trade_study(setup: ThermalSetup, *, design: TradeDesign = TradeDesign(),
                N_values: NDArray[np.int64] | None = None,
                n_values: NDArray[np.int64] | None = None, sway_design: int = 7,
                paper_emissivity: float = PAPER_SHIELD["emissivity"],
                paper_conductivity: float = PAPER_SHIELD["conductivity"],
                paper_sigma: float = PAPER_SHIELD["sigma"]) -> xr.Dataset:
    """The trade Dataset: R of Eq. Thermal_R and of the coupled model over (state, n) and (sway, n).

    ``setup`` drives the coupled model (eps(T), k(T), contact, plates); the
    paper's formula uses ``paper_emissivity``, ``paper_conductivity`` and
    ``paper_sigma`` with collapsed gaps merged.
    """
    N_values = np.arange(2, 21) if N_values is None else np.asarray(N_values)
    n_values = np.arange(0, 101) if n_values is None else np.asarray(n_values)
    t0 = time.perf_counter()
    topk, subsets = trade_states(design, N_values, sway_design)
    t_geom = time.perf_counter() - t0
    paper_setup = ThermalSetup(T_hot=setup.T_hot, T_cold=setup.T_cold, sigma=paper_sigma)

    sol = solve_states(topk, setup, links=n_values)
    sol7 = solve_states(subsets, setup, links=n_values)
    R_paper = paper_states(topk, paper_setup, emissivity=paper_emissivity,
                           conductivity=paper_conductivity, links=n_values)
    R_paper7 = paper_states(subsets, paper_setup, emissivity=paper_emissivity,
                            conductivity=paper_conductivity, links=n_values)
    from .paper import paper_link_share

    share_paper = paper_link_share(
        2, n_values, T_hot=setup.T_hot, T_cold=setup.T_cold, area=design.area,
        link_length=design.link_length, link_width=design.link_width,
        link_thickness=design.link_thickness, emissivity=paper_emissivity,
        conductivity=paper_conductivity, sigma=paper_sigma)

    N_design = np.array([s.n_layers for s in topk])
    n_coll = np.array([int(s.collapsed.sum()) for s in topk])
    N_open = np.array([s.n_open for s in topk])
    link_mass = (n_values[None, :] * (N_open[:, None] - 1) * ALUMINIUM_DENSITY
                 * design.link_width * design.link_thickness * design.link_length)
    deployed = n_coll == 0
    dims = ("state", "n")
    ds = xr.Dataset(
        data_vars=dict(
            R_paper=_var(R_paper, dims, "m2 K W-1", "R of Eq. Thermal_R (collapsed gaps merged)"),
            R_coupled=_var(sol.R, dims, "m2 K W-1",
                           "R of the coupled per-layer model (eps(T), k(T), contact h_c)"),
            q_cold_coupled=_var(sol.q_cold, dims, "W m-2", "heat flux reaching the cold layer"),
            link_share_coupled=_var(sol.link_share, dims, "1",
                                    "share of the heat carried by the links (coupled)"),
            link_share_paper=_var(share_paper, ("n",), "1",
                                  "share of the heat carried by the links (Eq. Thermal_R)"),
            link_mass=_var(link_mass, dims, "kg", "mass of the links in the open gaps"),
            iterations=_var(sol.iterations, dims, "1", "Newton iterations"),
            R_paper_deployed=_var(R_paper[deployed], ("N", "n"), "m2 K W-1",
                                  "R of Eq. Thermal_R, deployed designs"),
            R_coupled_deployed=_var(sol.R[deployed], ("N", "n"), "m2 K W-1",
                                    "R of the coupled model, deployed designs"),
            R_paper_sway=_var(R_paper7, ("sway", "n"), "m2 K W-1",
                              f"R of Eq. Thermal_R, sway states of the {sway_design}-layer design"),
            R_coupled_sway=_var(sol7.R, ("sway", "n"), "m2 K W-1",
                                f"R of the coupled model, sway states of the {sway_design}-layer "
                                "design"),
            N_open_sway=_var([s.n_open for s in subsets], ("sway",), "1",
                             "layers left when the collapsed gaps merge"),
            n_collapsed_sway=_var([int(s.collapsed.sum()) for s in subsets], ("sway",), "1",
                                  "collapsed gaps"),
        ),
        coords=dict(
            n=_var(n_values, ("n",), "1", "links per gap"),
            N=_var(N_values, ("N",), "1", "layers of the design"),
            state=_var(np.arange(len(topk)), ("state",), "1", "design x top-collapse state"),
            N_design=_var(N_design, ("state",), "1", "layers of the design"),
            n_collapsed=_var(n_coll, ("state",), "1", "top gaps collapsed by the sway"),
            N_open=_var(N_open, ("state",), "1", "layers left when the collapsed gaps merge"),
            sway=_var([s.label for s in subsets], ("sway",), "",
                      "collapsed gaps from the bottom (1 = collapsed)"),
        ),
    )
    ds.attrs.update(
        sol.stats(),
        solve_wall_time_s=float(sol.wall_time_s + sol7.wall_time_s),
        geometry_wall_time_s=float(t_geom),
        n_configurations=int(sol.R.size + sol7.R.size),
        newton_iterations_max=int(max(sol.iterations.max(), sol7.iterations.max())),
        residual_max=float(max(sol.residual.max(), sol7.residual.max())),
        sway_design=int(sway_design),
        h_contact_W_per_m2K=float(setup.h_contact),
        plate_model=setup.plate_model,
        hot_side=setup.hot_side,
    )
    return ds
