"""Stacks of Miura sheets joined by links: geometry of N layers in any state.

A :class:`Stack` is a set of :class:`Sheet` layers on one Miura lattice (panel
(i, j) has corner vertex (i, j), see :mod:`origami_core.geometry`), joined
through each gap by links (:class:`LinkSite`) of one common ``eta`` and ``d``.
Rigid folding moves every layer as a rigid translation of the one below by the
offset of :func:`origami_core.kinematics.top_offset` (Tu & Filipov, Eq.
Geometry_3: corresponding panels stay parallel), so a state is fixed by the fold
angle theta and one link angle beta per gap.

Links may sit on any panel of a row with rising a-edges (j even; the paper's
"alternating panels along y", Fig. 2(f)): on the other rows the same eta would
ask for a different offset.  Panels with i odd are the paper's reference panel
(sector-angle corner at vertex (i+1, j), b-edge towards -x); panels with i even
are its mirror image about the a-crease line, and their hinges are mirrored.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .geometry import SNAP, Link, MiuraCell, check_theta, hinge_direction, triangle_wave
from .kinematics import (
    classify,
    contact_margin,
    is_double_branch,
    sway_angle,
    top_offset,
)
from .validation import check_count, check_range

__all__ = ["Sheet", "LinkSite", "Stack", "StackState", "CrossSection"]

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Sheet:
    """One layer: a boolean mask of the panels present, placed at panel (i0, j0).

    ``mask[p, q]`` is panel ``(i0 + p, j0 + q)``.  ``hole_pitch`` and
    ``hole_diameter`` [m] describe a perforation (holes along the a-direction at
    that pitch); ``thickness`` [m] is the plate thickness (0: a thin sheet).
    """

    mask: NDArray[np.bool_]
    i0: int = 0
    j0: int = 0
    hole_pitch: float | None = None
    hole_diameter: float | None = None
    thickness: float = 0.0

    def __post_init__(self) -> None:
        m = np.asarray(self.mask, dtype=bool)
        if m.ndim != 2 or not m.any():
            raise ValueError(f"Sheet mask must be a non-empty 2-D boolean array, got {m.shape}")
        object.__setattr__(self, "mask", m)
        if (self.hole_pitch is None) != (self.hole_diameter is None):
            raise ValueError("Sheet: give both hole_pitch and hole_diameter, or neither")
        if self.hole_pitch is not None:
            check_range("hole_pitch", self.hole_pitch, 0.0, lo_open=True, unit="m")
            check_range("hole_diameter", self.hole_diameter, 0.0, self.hole_pitch,
                        lo_open=True, hi_open=True, unit="m")
        check_range("thickness", self.thickness, 0.0, unit="m")

    @classmethod
    def rect(cls, nx: int, ny: int, i0: int = 0, j0: int = 0, **kw) -> Sheet:
        """A rectangular sheet of ``nx`` x ``ny`` panels (a unit cell is 2 x 2)."""
        nx, ny = int(check_count("nx", nx, 1)), int(check_count("ny", ny, 1))
        return cls(np.ones((nx, ny), dtype=bool), i0, j0, **kw)

    @classmethod
    def triangle(cls, nx: int, ny: int, i0: int = 0, j0: int = 0, **kw) -> Sheet:
        """Panels whose centres lie in the isosceles triangle with base along x
        (``nx`` panels wide) and apex ``ny`` panel rows up."""
        Sheet.rect(nx, ny)  # validates the sizes
        p = (np.arange(nx)[:, None] + 0.5) / nx  # 0..1 across the base
        q = (np.arange(ny)[None, :] + 0.5) / ny  # 0..1 up to the apex
        return cls(np.abs(p - 0.5) <= 0.5 * (1.0 - q), i0, j0, **kw)

    @cached_property
    def panels(self) -> NDArray[np.int64]:
        """Global (i, j) indices of the panels present, shape (n_panels, 2)."""
        p, q = np.nonzero(self.mask)
        return np.stack([p + self.i0, q + self.j0], axis=1)

    @cached_property
    def topology(self) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """(vertex (i, j) indices (nv, 2), quads (n_panels, 4) into them, counter-clockwise)."""
        i, j = self.panels.T
        corners = np.stack([np.stack([i, j], 1), np.stack([i + 1, j], 1),
                            np.stack([i + 1, j + 1], 1), np.stack([i, j + 1], 1)], axis=1)
        verts, inv = np.unique(corners.reshape(-1, 2), axis=0, return_inverse=True)
        return verts, inv.reshape(-1, 4)

    def has_panel(self, i: int, j: int) -> bool:
        p, q = i - self.i0, j - self.j0
        return bool(0 <= p < self.mask.shape[0] and 0 <= q < self.mask.shape[1]
                    and self.mask[p, q])


@dataclass(frozen=True)
class LinkSite:
    """A link in gap ``gap`` (between layers gap and gap+1) hinged on panel (i, j).

    ``(u, v)`` is the hinge midpoint in panel-local coordinates measured from
    the panel's sector-angle corner: ``u`` along the a-edge (0..1), ``v`` along
    the b-edge (0..1).  Panel-local coordinates do not change when folding.
    """

    gap: int
    i: int
    j: int
    u: float = 0.5
    v: float = 0.5


@dataclass(frozen=True)
class CrossSection:
    """Cut of the stack by a plane x = const, in that plane's (y, z) coordinates [m].

    ``polylines[k]``: the plate profiles (one list entry per connected piece,
    ``layer[k]`` says which layer); ``hole_centres[k]``: (y, z) of hole
    centres on that piece; ``hole_diameter[k]`` and ``thickness[k]`` per piece.
    """

    x: float
    polylines: list[Array]
    layer: list[int]
    hole_centres: list[Array]
    hole_diameter: list[float | None]
    thickness: list[float]


@dataclass(frozen=True, eq=False)
class StackState:
    """Geometry of a stack at fold angle ``theta`` with link angles ``betas`` (per gap)."""

    stack: Stack
    theta: float
    betas: Array
    offsets: Array  # (n_gaps, 3) offset of layer k+1 over layer k [m]

    @cached_property
    def layer_origins(self) -> Array:
        """Cumulative translation of each layer, shape (n_layers, 3) [m]."""
        return np.vstack([np.zeros(3), np.cumsum(self.offsets, axis=0)])

    @cached_property
    def sheet_vertices(self) -> list[Array]:
        """Vertex coordinates of each layer, a list of (nv_k, 3) arrays [m]."""
        cell = self.stack.cell
        return [cell.lattice(self.theta, s.topology[0]) + o
                for s, o in zip(self.stack.sheets, self.layer_origins, strict=True)]

    @property
    def sheet_panels(self) -> list[NDArray[np.int64]]:
        """Quads of each layer as indices into that layer's ``sheet_vertices``."""
        return [s.topology[1] for s in self.stack.sheets]

    @property
    def link_sites(self) -> tuple[LinkSite, ...]:
        return self.stack.sites

    @cached_property
    def link_vertices(self) -> Array:
        """Corners (o, p, q, r) of every link, shape (n_links, 4, 3) [m].

        o -> p is the hinge on the lower panel (length w), r = o + offset and
        q = p + offset lie on the upper panel; the link is a w x d rectangle.
        """
        st = self.stack
        if not st.sites:
            return np.zeros((0, 4, 3))
        cell, w = st.cell, st.link.w
        sites = st.sites
        ij = np.array([[s.i, s.j] for s in sites])
        uv = np.array([[s.u, s.v] for s in sites])
        odd = ij[:, 0] % 2 == 1
        corner_ij = ij + np.stack([odd.astype(int), np.zeros_like(ij[:, 1])], axis=1)
        corner = cell.lattice(self.theta, corner_ij)
        a_end = cell.lattice(self.theta, corner_ij + [0, 1])
        b_end = cell.lattice(self.theta, np.stack([ij[:, 0] + (~odd), ij[:, 1]], axis=1))
        ea = (a_end - corner) / cell.a
        eb = (b_end - corner) / cell.b
        # Eq. Geometry_1: every hinge o-p (and r-q) parallel, at eta from the a-edge
        hinge = hinge_direction(cell.gamma, st.link.eta, ea, eb)
        mid = corner + uv[:, :1] * cell.a * ea + uv[:, 1:] * cell.b * eb
        gaps = np.array([s.gap for s in sites])
        base = self.layer_origins[gaps]
        o = mid - 0.5 * w * hinge + base
        p = mid + 0.5 * w * hinge + base
        off = self.offsets[gaps]
        return np.stack([o, p, p + off, o + off], axis=1)

    @cached_property
    def gaps(self) -> Array:
        """Clearance between neighbouring layers (Eq. Condition_Contact margin) [m]."""
        st = self.stack
        return np.atleast_1d(contact_margin(st.cell, st.link, self.theta, self.betas))

    @property
    def collapsed(self) -> NDArray[np.bool_]:
        """Gaps whose layers touch (clearance below 1e-9 d)."""
        return self.gaps <= 1e-9 * self.stack.link.d

    @property
    def n_open_layers(self) -> int:
        """Layers separated by open gaps: collapsed gaps merge their two layers."""
        return int(1 + np.count_nonzero(~self.collapsed))

    def layer_area(self, k: int = 0) -> float:
        """Area [m^2] of layer ``k``: the sum of its panels (|d1 x d2| / 2 of each planar
        quad's diagonals; rigid folding keeps it at the flat value)."""
        p = self.sheet_vertices[k][self.sheet_panels[k]]  # (n_panels, 4, 3)
        return float(0.5 * np.linalg.norm(np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1]),
                                          axis=1).sum())

    def layer_outline(self, k: int = 0) -> Array:
        """Outline of layer ``k``: every panel edge used by exactly one panel, as segments
        of shape (n_edges, 2, 3) [m] (unordered; ``layer_perimeter`` sums their lengths)."""
        quads = self.sheet_panels[k]
        edges = np.stack([quads, np.roll(quads, -1, axis=1)], axis=-1).reshape(-1, 2)
        uniq, count = np.unique(np.sort(edges, axis=1), axis=0, return_counts=True)
        rim = uniq[count == 1]
        return self.sheet_vertices[k][rim]

    def layer_perimeter(self, k: int = 0) -> float:
        """Length [m] of the outline of layer ``k`` (:meth:`layer_outline`)."""
        seg = self.layer_outline(k)
        return float(np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1).sum())

    @cached_property
    def bounding_box(self) -> tuple[Array, Array]:
        """(lower, upper) corners of the circumscribed axis-aligned cuboid [m]."""
        pts = np.vstack(self.sheet_vertices + [self.link_vertices.reshape(-1, 3)])
        return pts.min(axis=0), pts.max(axis=0)

    @property
    def volume(self) -> float:
        """Volume of the circumscribed cuboid [m^3] (the paper's packing-ratio volume)."""
        lo, hi = self.bounding_box
        return float(np.prod(hi - lo))

    def cross_section(self, x: float | None = None) -> CrossSection:
        """Cut every layer by the plane x = ``x`` [m] (default: the middle of the stack).

        Each panel column is cut along its a-direction: the profile is the
        Miura zig-zag ``z = H tri((y - v(x)) / L)`` with ``v(x)`` the b-zig-zag
        offset.  Holes are placed along each piece at arc-length
        ``pitch/2 + k pitch`` (arc length in the cut equals length in the panel).
        """
        g = self.stack.cell.geometry(self.theta)
        S, L, V, H = float(g.S), float(g.L), float(g.V), float(g.H)
        if x is None:
            lo, hi = self.bounding_box
            x = 0.5 * (lo[0] + hi[0])
        polys, layers, holes, diam, thick = [], [], [], [], []
        for k, (sheet, origin) in enumerate(zip(self.stack.sheets, self.layer_origins,
                                                strict=True)):
            xs = x - origin[0]
            col = int(np.floor(xs / S)) if S > 0 else sheet.i0
            if S > 0 and np.isclose(xs / S, round(xs / S)) and not sheet.has_panel(col, 0):
                col = int(round(xs / S)) - 1  # a cut through a crease: take the left column
            p = col - sheet.i0
            if not 0 <= p < sheet.mask.shape[0]:
                continue
            v = V * float(triangle_wave(xs / S)) if S > 0 else 0.0
            rows = np.flatnonzero(sheet.mask[p])
            # split the column into runs of consecutive panels
            for run in np.split(rows, np.flatnonzero(np.diff(rows) > 1) + 1):
                j = np.arange(run[0], run[-1] + 2) + sheet.j0
                pts = np.stack([j * L + v, H * (j % 2)], axis=1) + origin[1:]
                polys.append(pts)
                layers.append(k)
                thick.append(sheet.thickness)
                diam.append(sheet.hole_diameter)
                holes.append(_holes_along(pts, sheet.hole_pitch))
        return CrossSection(float(x), polys, layers, holes, diam, thick)


def _holes_along(pts: Array, pitch: float | None) -> Array:
    """Points at arc length pitch/2 + k pitch along a polyline, shape (h, 2)."""
    if pitch is None:
        return np.zeros((0, 2))
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    at = np.arange(0.5 * pitch, s[-1], pitch)
    return np.stack([np.interp(at, s, pts[:, 0]), np.interp(at, s, pts[:, 1])], axis=1)


@dataclass(frozen=True, eq=False)
class Stack:
    """N layers of Miura sheets joined by links with one common ``eta`` and ``d``."""

    cell: MiuraCell
    link: Link
    sheets: tuple[Sheet, ...]
    sites: tuple[LinkSite, ...] = field(default=())

    def __post_init__(self) -> None:
        object.__setattr__(self, "sheets", tuple(self.sheets))
        object.__setattr__(self, "sites", tuple(self.sites))
        if len(self.sheets) < 1:
            raise ValueError("Stack needs at least one sheet")
        a_loc, b_loc = self._hinge_local()
        for n, s in enumerate(self.sites):
            where = f"sites[{n}] = {s}"
            if not 0 <= s.gap < self.n_gaps:
                raise ValueError(f"{where}: gap must be in [0, {self.n_gaps - 1}]")
            if s.j % 2:
                raise ValueError(f"{where}: links must sit on panels with even j "
                                 "(rising a-edge rows; Fig. 2(f) alternating panels)")
            for layer in (s.gap, s.gap + 1):
                if not self.sheets[layer].has_panel(s.i, s.j):
                    raise ValueError(f"{where}: layer {layer} has no panel ({s.i}, {s.j})")
            for end in (-0.5, 0.5):
                u, v = s.u + end * a_loc, s.v + end * b_loc
                if not (-1e-12 <= u <= 1 + 1e-12 and -1e-12 <= v <= 1 + 1e-12):
                    raise ValueError(f"{where}: a hinge of width w = {self.link.w:g} m at "
                                     f"eta = {np.rad2deg(self.link.eta):g} deg leaves the panel")

    def _hinge_local(self) -> tuple[float, float]:
        """Hinge vector (length w) in panel-local (u, v) units (edge fractions)."""
        u, v = self.link.w * hinge_direction(self.cell.gamma, self.link.eta,
                                             [1.0 / self.cell.a, 0.0], [0.0, 1.0 / self.cell.b])
        return float(u), float(v)

    @property
    def n_layers(self) -> int:
        return len(self.sheets)

    @property
    def n_gaps(self) -> int:
        return len(self.sheets) - 1

    @cached_property
    def links_per_gap(self) -> NDArray[np.int64]:
        """Number of links in each gap, shape (n_gaps,)."""
        gaps = np.array([s.gap for s in self.sites], dtype=np.int64)
        return np.bincount(gaps, minlength=self.n_gaps)[: self.n_gaps].astype(np.int64)

    @cached_property
    def link_class(self):
        """:class:`origami_core.kinematics.LinkClass` of the design (cached)."""
        return classify(self.cell, self.link)

    # ------------------------------------------------------------------ builders
    @classmethod
    def uniform(cls, cell: MiuraCell, link: Link, n_layers: int, nx: int, ny: int,
                sites_per_panel: int = 1, every: int = 1, **sheet_kw) -> Stack:
        """``n_layers`` identical nx x ny sheets with links on every ``every``-th
        panel of each even row of every gap (``sites_per_panel`` links along u, at
        v = 1/3 in even gaps and 2/3 in odd gaps)."""
        n_layers = int(check_count("n_layers", n_layers, 1))
        sheets = [Sheet.rect(nx, ny, **sheet_kw) for _ in range(n_layers)]
        us = (np.arange(sites_per_panel) + 0.5) / sites_per_panel
        # stagger v by gap parity so that the links above and below a middle layer
        # do not share hinge points on its two faces
        sites = [LinkSite(k, i, j, float(u), 1 / 3 if k % 2 == 0 else 2 / 3)
                 for k in range(int(n_layers) - 1) for i in range(0, nx, every)
                 for j in range(0, ny, 2) for u in us]
        return cls(cell, link, sheets, sites)

    @classmethod
    def basic_assembly(cls, cell: MiuraCell, link: Link, u: tuple[float, float] = (1 / 3, 2 / 3),
                       v: float = 0.5) -> Stack:
        """The paper's basic assembly (Fig. 2(c, d)): two sheets of 2 x 3 panels
        (12 vertices each), eight links, two on each rising panel of rows j = 0
        and j = 2, placed symmetrically about the s-s axis (the crease x = S)."""
        sheets = [Sheet.rect(2, 3), Sheet.rect(2, 3)]
        sites = [LinkSite(0, i, j, uu, v) for i in (0, 1) for j in (0, 2) for uu in u]
        return cls(cell, link, sheets, sites)

    # ------------------------------------------------------------------- states
    def state(self, theta: float, betas: ArrayLike | None = None, *,
              check_contact: bool = True, on_path: bool = True) -> StackState:
        """The stack at fold angle ``theta`` [rad] with per-gap link angles ``betas`` [rad].

        ``betas`` (one per gap, or one for all) defaults to the rigid folding path.
        Other values are sway states and exist only at theta = 0 for double-branch
        designs (eta = 0, pi/2, pi; Fig. Kinematics Path (i)); anything else, or a
        theta past the self-locking angle, raises ValueError.  ``check_contact=False``
        skips the self-locking check (the rigid geometry past contact, e.g. as a
        reference or starting guess for an elastic model whose sheets may
        interpenetrate).  ``on_path=False`` accepts any ``betas`` in [0, pi] at any
        theta (a geometric placement off the rigid path: the links keep their length
        and the layers stay parallel, but the kinematic compatibility of Eq.
        Condition_1 is not asked for).
        """
        th = float(check_theta(theta))
        lock = self.link_class.locking_angle if check_contact else np.pi / 2
        if th > lock + 1e-12:
            raise ValueError(
                f"theta = {np.rad2deg(th):g} deg is past the self-locking angle "
                f"{np.rad2deg(lock):.4f} deg of this design: the sheets would interpenetrate; "
                f"allowed range [0, {np.rad2deg(lock):.4f}] deg")
        rigid = float(sway_angle(self.cell, self.link, th))
        if betas is None:
            b = np.full(self.n_gaps, rigid)
        else:
            b = np.broadcast_to(np.asarray(betas, dtype=float), (self.n_gaps,)).copy()
            check_range("betas", np.rad2deg(b), 0.0, 180.0, unit="deg")
            sway_ok = (th == 0.0 and is_double_branch(self.link)) or not on_path
            off_path = np.abs(b - rigid) > 1e-9
            if off_path.any() and not sway_ok:
                k = int(np.argmax(off_path))
                raise ValueError(
                    f"betas[{k}] = {np.rad2deg(b[k]):g} deg is not on the rigid path "
                    f"(beta = {np.rad2deg(rigid):g} deg at theta = {np.rad2deg(th):g} deg); "
                    "sway states exist only at theta = 0 for eta in {0, 90, 180} deg")
        # Eq. Geometry_3: each layer is the one below translated by Eq. Delta_xyz's offset
        offsets = (top_offset(self.cell, self.link, th, b) if self.n_gaps
                   else np.zeros((0, 3)))
        if abs(self.link.eta - np.pi / 2) < SNAP and self.n_gaps:
            offsets[:, 0] = 0.0  # exactly symmetric (cos(pi/2) rounding)
        return StackState(self, th, b, np.atleast_2d(offsets).reshape(-1, 3))
