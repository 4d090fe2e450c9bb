"""The heat-shield geometry from origami_core, and what the thermal models read from a state.

The paper's shield (Sec. "Adjustable heat shield"): eta = 90 deg links, seven
triangular layers of Miura cells, links at the three corners of each layer.
Its cell size and panel counts are in the Supplementary Material (not
available), so :func:`heat_shield_stack` takes them as parameters and scales
the cell (a = b) so that each flat layer has the paper's area A = 249.75 m^2
exactly.

A sway state is ``stack.state(theta=0, betas)`` with beta = pi/2 for a
deployed gap and beta = 0 (or pi) for a gap swayed flat; the state's
``gaps`` (clearances) and ``collapsed`` flags are all the thermal models use:
:func:`shield_state` turns a state into a :class:`ShieldState` (number of
layers, per-gap collapse, clearance, link count, layer area and perimeter),
so the number of layers the thermal model sees is always derived from the
geometry, never typed in.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from origami_core import Link, MiuraCell
from origami_core.stack import LinkSite, Sheet, Stack, StackState

from .checks import check_count, check_positive
from .constants import PAPER_SHIELD
from .viewfactor import view_factor_mc

__all__ = [
    "ShieldState",
    "heat_shield_stack",
    "corner_panels",
    "sway_betas",
    "shield_state",
    "top_collapse_masks",
    "all_collapse_masks",
]

Array = NDArray[np.float64]
DEPLOYED_BETA = np.pi / 2  # links upright at theta = 0: the gap is d


def corner_panels(sheet: Sheet) -> list[tuple[int, int]]:
    """Panels (i, j) for links at the three corners of a triangular sheet.

    Links sit on rows with even j (see :class:`origami_core.stack.LinkSite`):
    the two end panels of the lowest row, and the middle panel of the highest
    non-empty even row (the apex).
    """
    m = sheet.mask
    rows = [q for q in range(m.shape[1]) if (q + sheet.j0) % 2 == 0 and m[:, q].any()]
    if not rows:
        raise ValueError("the sheet has no row with even j for links")
    base, top = rows[0], rows[-1]
    b = np.flatnonzero(m[:, base])
    t = np.flatnonzero(m[:, top])
    apex = int(t[(len(t) - 1) // 2])
    picks = [(int(b[0]), base), (int(b[-1]), base), (apex, top)]
    out = [(p + sheet.i0, q + sheet.j0) for p, q in picks]
    if len(set(out)) < 3:
        raise ValueError(f"sheet too small for three distinct corner panels: {out}")
    return out


def heat_shield_stack(*, n_layers: int = 7, nx: int = 12, ny: int = 9, gamma: float = np.pi / 3,
                      area: float = PAPER_SHIELD["area"],
                      link_length: float = PAPER_SHIELD["link_length"],
                      link_width: float = PAPER_SHIELD["link_width"],
                      link_thickness: float = PAPER_SHIELD["link_thickness"]) -> Stack:
    """The paper's shield: ``n_layers`` triangular sheets, eta = 90 deg links at three corners.

    Parameters
    ----------
    n_layers : number of layers (>= 2).
    nx, ny : the triangle's base width and height in panels (:meth:`Sheet.triangle`).
    gamma : sector angle of the Miura cell [rad].
    area : area of one flat layer [m^2]; the cell (a = b) is scaled to give it exactly.
    link_length, link_width, link_thickness : d, w, t of the links [m].
    """
    n_layers = int(check_count("n_layers", n_layers, 2))
    check_positive("area", area, "m^2")
    sheet = Sheet.triangle(nx, ny)
    # a flat panel is a parallelogram of area a b sin(gamma); with a = b the layer area
    # is n_panels a^2 sin(gamma)
    n_panels = int(sheet.mask.sum())
    a = float(np.sqrt(area / (n_panels * np.sin(gamma))))
    cell = MiuraCell(a, a, gamma)
    link = Link(np.pi / 2, link_length, link_width, link_thickness)
    corners = corner_panels(sheet)
    sites = [LinkSite(g, i, j) for g in range(n_layers - 1) for i, j in corners]
    return Stack(cell, link, [Sheet.triangle(nx, ny) for _ in range(n_layers)], sites)


def sway_betas(collapsed: NDArray[np.bool_], swayed_beta: float = 0.0) -> Array:
    """Per-gap link angles of a sway state: pi/2 deployed, ``swayed_beta`` (0 or pi) collapsed."""
    if not (abs(swayed_beta) < 1e-12 or abs(swayed_beta - np.pi) < 1e-12):
        raise ValueError(f"swayed_beta = {np.rad2deg(swayed_beta):g} deg must be 0 or 180 deg "
                         "(the link lies flat and the gap closes)")
    return np.where(np.asarray(collapsed, dtype=bool), swayed_beta, DEPLOYED_BETA)


def top_collapse_masks(n_gaps: int) -> NDArray[np.bool_]:
    """(n_gaps, n_gaps) masks: row k collapses the top k gaps (k = 0 .. n_gaps - 1)."""
    k = np.arange(n_gaps)[:, None]
    g = np.arange(n_gaps)[None, :]
    return g >= n_gaps - k


def all_collapse_masks(n_gaps: int) -> NDArray[np.bool_]:
    """Every subset of collapsed gaps except all of them: (2^n - 1, n_gaps), ordered by count."""
    masks = np.array(list(itertools.product([False, True], repeat=n_gaps)), dtype=bool)
    masks = masks[masks.sum(axis=1) < n_gaps]
    order = np.lexsort((np.packbits(masks[:, ::-1], axis=1, bitorder="little")[:, 0],
                        masks.sum(axis=1)))
    return masks[order]


@dataclass(frozen=True)
class ShieldState:
    """What the thermal models need from one stack state (all derived from the geometry).

    ``n_layers`` physical layers, ``n_open`` layers left when collapsed gaps merge,
    per-gap ``collapsed``, ``clearance`` [m] and ``links``; ``link_length``,
    ``link_width``, ``link_thickness`` [m]; ``area`` [m^2] and ``perimeter`` [m] of a layer;
    ``cells`` the layer's panels in plan, (n_panels, 4, 2) [m], for view factors.
    """

    n_layers: int
    n_open: int
    collapsed: NDArray[np.bool_]
    clearance: Array
    links: NDArray[np.int64]
    link_length: float
    link_width: float
    link_thickness: float
    area: float
    perimeter: float
    cells: Array

    @property
    def label(self) -> str:
        """Collapsed gaps from the bottom as a string of 0/1, e.g. '000011'."""
        return "".join("1" if c else "0" for c in self.collapsed)

    def view_factor_mc(self, n_rays: int = 200_000, seed: int = 0) -> tuple[float, float]:
        """Monte Carlo view factor (and its standard error) of an open gap of height d."""
        return view_factor_mc(self.cells, self.link_length, n_rays=n_rays, seed=seed)


def shield_state(state: StackState, plan: ShieldState | None = None) -> ShieldState:
    """Read a stack state: layers, collapsed gaps, clearances, links per gap, layer size.

    ``plan``: a ShieldState of another state of the same stack whose layer area,
    perimeter and panels are reused (they do not change with the sway betas).
    """
    st = state.stack
    links = st.links_per_gap
    if plan is not None:
        return ShieldState(
            n_layers=st.n_layers, n_open=state.n_open_layers,
            collapsed=np.asarray(state.collapsed, dtype=bool).copy(),
            clearance=np.asarray(state.gaps, dtype=float).copy(), links=links.astype(np.int64),
            link_length=float(st.link.d), link_width=float(st.link.w),
            link_thickness=float(st.link.t), area=plan.area, perimeter=plan.perimeter,
            cells=plan.cells)
    area, perimeter = state.layer_area(0), state.layer_perimeter(0)
    first = st.sheets[0].mask
    for k, sh in enumerate(st.sheets[1:], start=1):
        if sh.mask.shape != first.shape or not np.array_equal(sh.mask, first):
            a_k = state.layer_area(k)
            if not np.isclose(a_k, area, rtol=1e-9):
                raise ValueError(f"the thermal models need layers of equal area; layer {k} "
                                 f"has {a_k:g} m^2, layer 0 {area:g} m^2")
    v = state.sheet_vertices[0]
    cells = v[state.sheet_panels[0]][..., :2]
    return ShieldState(
        n_layers=st.n_layers,
        n_open=state.n_open_layers,
        collapsed=np.asarray(state.collapsed, dtype=bool).copy(),
        clearance=np.asarray(state.gaps, dtype=float).copy(),
        links=links.astype(np.int64),
        link_length=float(st.link.d),
        link_width=float(st.link.w),
        link_thickness=float(st.link.t),
        area=area,
        perimeter=perimeter,
        cells=cells,
    )
