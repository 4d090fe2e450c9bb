"""Thermal models of shield states: the paper's formula and the coupled solve, batched.

:class:`ThermalSetup` holds the boundary conditions and material models;
:func:`solve_states` solves a list of :class:`thermal.shield.ShieldState`
(each a state of a stack from origami_core) for a vector of link counts in
one batched Newton call; :func:`paper_states` evaluates Eq. Thermal_R for the
same states (collapsed gaps merge, i.e. the paper's N is the state's number of
open layers).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from origami_core.cases import CaseError

from .constants import PAPER_SHIELD, SIGMA, T_SPACE
from .paper import paper_resistance
from .shield import ShieldState
from .solver import LayerSolution, solve_layers
from .viewfactor import disc_view_factor, edge_view_factor

__all__ = ["ThermalSetup", "solve_states", "paper_states", "plate_view_factor", "PLATE_MODELS"]

Array = NDArray[np.float64]
PLATE_MODELS = ("infinite", "disc", "edge", "monte-carlo")


@dataclass(frozen=True)
class ThermalSetup:
    """Boundary conditions and material models of a thermal solve.

    ``emissivity`` / ``conductivity``: a constant or a model of
    :mod:`thermal.materials`; ``h_contact`` [W/m^2/K] of collapsed gaps
    (``inf``: merge the layers); ``plate_model`` one of :data:`PLATE_MODELS`;
    ``hot_side`` "bottom" (layer 0 faces the sun) or "top".
    """

    T_hot: float = PAPER_SHIELD["T_hot"]
    T_cold: float = PAPER_SHIELD["T_cold"]
    emissivity: Any = PAPER_SHIELD["emissivity"]
    conductivity: Any = PAPER_SHIELD["conductivity"]
    h_contact: float = np.inf
    plate_model: str = "infinite"
    T_env: float = T_SPACE
    cold_boundary: str = "fixed"
    emissivity_outer: float = 1.0
    sigma: float = SIGMA
    hot_side: str = "bottom"
    mc_rays: int = 200_000

    def __post_init__(self) -> None:
        if self.plate_model not in PLATE_MODELS:
            raise CaseError(f"plate_model = {self.plate_model!r} is not one of "
                            + ", ".join(repr(m) for m in PLATE_MODELS))
        if self.hot_side not in ("bottom", "top"):
            raise CaseError(f"hot_side = {self.hot_side!r} is not one of 'bottom', 'top'")


def plate_view_factor(state: ShieldState, plate_model: str, mc_rays: int = 200_000) -> float:
    """View factor of an open gap (height d) of the state's layers under ``plate_model``."""
    if plate_model == "infinite":
        return 1.0
    if plate_model == "disc":
        return float(disc_view_factor(np.sqrt(state.area / np.pi), state.link_length))
    if plate_model == "edge":
        return float(edge_view_factor(state.area, state.perimeter, state.link_length))
    if plate_model == "monte-carlo":
        return state.view_factor_mc(n_rays=mc_rays)[0]
    raise CaseError(f"plate_model = {plate_model!r} is not one of "
                    + ", ".join(repr(m) for m in PLATE_MODELS))


def _flip_index(n: NDArray[np.int64], size: int) -> NDArray[np.int64]:
    """Index map reversing the first n entries of each row of length ``size``."""
    g = np.arange(size)[None, :]
    n = n[:, None]
    return np.where(g < n, n - 1 - g, g)


def solve_states(states: list[ShieldState], setup: ThermalSetup,
                 links: ArrayLike | None = None, view_factors: ArrayLike | None = None,
                 **solver_kw: Any) -> LayerSolution:
    """Coupled solve of every state for every link count; batch shape (n_states, n_links).

    ``links``: link counts per gap to sweep, shape (n_links,); default: each
    state's own per-gap counts (batch shape (n_states, 1)).  ``view_factors``:
    per-state F of the open gaps (default from ``setup.plate_model``).  With
    ``hot_side = "top"`` the layers are renumbered from the top before the
    solve and the results are mapped back (index 0 is always the bottom layer).
    """
    if not states:
        raise CaseError("states is empty; allowed: at least one shield state")
    ns = len(states)
    N = np.array([s.n_layers for s in states], dtype=np.int64)
    G = int(N.max()) - 1

    def pad(arrs, fill):
        out = np.full((ns, G), fill, dtype=np.asarray(arrs[0]).dtype)
        for k, a in enumerate(arrs):
            out[k, :len(a)] = a
        return out

    contact = pad([s.collapsed for s in states], False)
    d = pad([np.full(s.n_layers - 1, s.link_length) for s in states], 1.0)
    own = pad([s.links for s in states], 0)
    flip = setup.hot_side == "top"
    if flip:
        idx = _flip_index(N - 1, G)
        contact, d, own = (np.take_along_axis(x, idx, axis=1) for x in (contact, d, own))
    if view_factors is None:
        view_factors = [plate_view_factor(s, setup.plate_model, setup.mc_rays) for s in states]
    Fv = np.asarray(view_factors, dtype=float).reshape(ns, 1, 1)
    if links is None:
        nl = own[:, None, :]
    else:
        nl = np.asarray(links)
        if nl.ndim != 1:
            raise CaseError(f"links must be a 1-D array of link counts, got shape {nl.shape}")
        nl = nl[None, :, None]
    first = states[0]
    for s in states[1:]:
        if (s.area, s.link_width, s.link_thickness) != (first.area, first.link_width,
                                                       first.link_thickness):
            raise CaseError("solve_states needs states of one design (area, link width, "
                            "thickness); solve different designs separately")
    sol = solve_layers(
        N[:, None], T_hot=setup.T_hot, T_cold=setup.T_cold, area=first.area,
        link_length=d[:, None, :], link_width=first.link_width,
        link_thickness=first.link_thickness, links=nl, emissivity=setup.emissivity,
        conductivity=setup.conductivity, contact=contact[:, None, :],
        h_contact=setup.h_contact, view_factor=Fv, T_env=setup.T_env, sigma=setup.sigma,
        cold_boundary=setup.cold_boundary, emissivity_outer=setup.emissivity_outer,
        **solver_kw)
    if not flip:
        return sol
    nb = sol.R.shape[1]
    lidx = np.broadcast_to(_flip_index(N, G + 1)[:, None, :], (ns, nb, G + 1))
    gidx = np.broadcast_to(_flip_index(N - 1, G)[:, None, :], (ns, nb, G))
    # a gap's "lower layer" flips too: the heat now flows downwards (reported positive)
    return LayerSolution(
        T=np.take_along_axis(sol.T, lidx, axis=-1), n_layers=sol.n_layers,
        n_effective=sol.n_effective,
        q_gap=np.take_along_axis(sol.q_gap, gidx, axis=-1),
        q_rad=np.take_along_axis(sol.q_rad, gidx, axis=-1),
        q_link=np.take_along_axis(sol.q_link, gidx, axis=-1),
        q_contact=np.take_along_axis(sol.q_contact, gidx, axis=-1),
        q_hot=sol.q_hot, q_cold=sol.q_cold, R=sol.R, link_share=sol.link_share,
        T_cold=sol.T_cold, iterations=sol.iterations, residual=sol.residual,
        wall_time_s=sol.wall_time_s, rescue_steps=sol.rescue_steps)


def paper_states(states: list[ShieldState], setup: ThermalSetup, *, emissivity: float,
                 conductivity: float, links: ArrayLike | None = None) -> Array:
    """Eq. Thermal_R for each state (N = its open layers), shape (n_states, n_links).

    The paper's formula needs one link count for all gaps: with ``links`` None
    each state's open gaps must carry the same number of links.
    """
    N_open = np.array([s.n_open for s in states])
    if N_open.min() < 2:
        raise CaseError("a state with every gap collapsed has no open gap; Eq. Thermal_R "
                        "needs N >= 2 open layers")
    if links is None:
        per = []
        for s in states:
            open_links = s.links[~s.collapsed]
            if open_links.size and np.any(open_links != open_links[0]):
                raise CaseError(f"state {s.label} has different link counts per gap "
                                f"{open_links.tolist()}; Eq. Thermal_R needs one n")
            per.append(int(open_links[0]) if open_links.size else 0)
        n = np.array(per)[:, None]
    else:
        n = np.asarray(links)[None, :]
    first = states[0]
    # Eq. Thermal_R with N = the open layers of each state (collapsed gaps merge)
    return paper_resistance(
        N_open[:, None], n, T_hot=setup.T_hot, T_cold=setup.T_cold, area=first.area,
        link_length=first.link_length, link_width=first.link_width,
        link_thickness=first.link_thickness, emissivity=emissivity,
        conductivity=conductivity, sigma=setup.sigma)
