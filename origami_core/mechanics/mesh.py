"""Bar-and-hinge mesh of a :class:`origami_core.stack.Stack` (or of a single sheet).

Mesh (our choice; the paper's Fig. 2(g) mesh of 60 nodes / 64 triangles cannot
be pinned down from the text, see docs/mechanics.md):

* every sheet panel (a rigid parallelogram of the core's lattice) is split
  into ``refine`` x ``refine`` sub-parallelograms on a lattice shared with its
  neighbours, each split along its shorter diagonal; ``refine = 1`` with no
  links is the MERLIN-style N4B5 sheet (4 nodes and 5 bars per panel);
* link hinge nodes (o, p on the lower panel, r, q on the upper) are embedded
  in their panels: a panel carrying links is triangulated (Delaunay in its
  flat-state plane) through its lattice points and link nodes, so a link is
  glued to the plate as the paper's tabs are; each hinge o-p (r-q) must come
  out as a mesh edge, else ValueError (links too close);
* each link is a w x d rectangle of two triangles (diagonal o-q, a bending
  hinge), joined to its panels by two folding hinges;
* folding hinges on sheet creases and on link hinges, bending hinges on every
  other interior edge, bars on every edge; stiffness from
  :mod:`origami_core.mechanics.materials` (Eqs. FBStiffness, BarArea).

All geometry comes from the core: lattice vertices and link corners from
:meth:`Stack.state` (the rigid folding path, or with ``on_path=False`` a given link
angle), the side on which a link leans from the rigid path's link corners.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import Delaunay

from ..geometry import Link, MiuraCell
from ..kinematics import sway_angle
from ..stack import Sheet, Stack, StackState
from ..validation import check_count, check_range
from .materials import (
    L_STAR_OVER_T,
    MYLAR,
    PAPERBOARD,
    Material,
    bend_stiffness,
    fold_stiffness,
    triangle_bar_stiffness,
)
from .model import HINGE_BEND, HINGE_FOLD, HINGE_LINK, HINGE_TIE, BarHingeModel

__all__ = ["StackMesh", "mesh_stack", "mesh_sheet", "SUPPORTS", "fixed_dofs", "SHEETS",
           "RIGID_SHEET_FACTOR", "LINK_PANEL_MESHES", "TIE_FACTOR"]

SHEETS = ("elastic", "rigid")
LINK_PANEL_MESHES = ("embedded", "rigid", "tied")
# "tied" link panels: each link node's two tie bars have TIE_FACTOR x E1 t1 [N/m] and its
# tie hinge TIE_FACTOR x E1 t1 h^2 [N m/rad] (h: the node's distance from the hinge axis),
# so the tie is about TIE_FACTOR times stiffer than the panel's membrane in every direction
TIE_FACTOR = 1e3
# "rigid" sheets: their bars and bending hinges this many times stiffer (K* converges:
# 1e5 -> 1e6 changes eta* by 0.001 deg and K* by 0.04 %; 1e4 -> 1e5 by 0.3 %)
RIGID_SHEET_FACTOR = 1e5

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]


@dataclass
class StackMesh:
    """A meshed stack: the model plus the bookkeeping to load, support and read it.

    Attributes
    ----------
    model : the :class:`BarHingeModel` (reference state: the stack at ``theta``).
    layer_vertex_ij : per layer, (nv, 2) lattice indices (i, j) of the panel corners.
    layer_vertex_nodes : per layer, (nv,) node ids of those corners.
    link_nodes : (n_links, 4) node ids of (o, p, q, r).
    link_panels : (n_links, 2, 4) node ids of the corners of the lower and upper panel.
    link_lean : (n_links, 3) unit in-panel direction of the link at beta = 0.
    link_sign : (n_links,) +-1: ``link_lean = link_sign * (hinge x normal)``.
    triangles : (n_tri, 3) node ids; ``tri_layer``: layer of each, -1 for links.
    crease : (n_hinges, 5) for sheet folding hinges (layer, i0, j0, i1, j1) of the
        crease between lattice vertices (i0, j0)-(i1, j1); -1 elsewhere.
    tie_bars : (n_bars,) True for the bars tying link nodes to their panels
        (``link_panel_mesh = "tied"``; their hinges are ``HINGE_TIE``).
    """

    model: BarHingeModel
    stack: Stack
    theta: float
    refine: int
    layer_vertex_ij: list[IntArray]
    layer_vertex_nodes: list[IntArray]
    link_nodes: IntArray
    link_panels: IntArray
    link_lean: Array
    link_sign: Array
    link_hinges: IntArray
    triangles: IntArray
    tri_layer: IntArray
    crease: IntArray
    tie_bars: NDArray[np.bool_] | None = None  # (n_bars,) the "tied" mesh's tie bars

    def __post_init__(self) -> None:
        if self.tie_bars is None:
            self.tie_bars = np.zeros(self.model.bars.shape[0], bool)
        quads = [sh.topology[1] for sh in self.stack.sheets]  # = StackState.sheet_panels
        self.layer_panel_nodes = [v[q] for v, q in zip(self.layer_vertex_nodes, quads,
                                                         strict=True)]

    def node(self, layer: int, i: int, j: int) -> int:
        """Node id of lattice vertex (i, j) of ``layer``."""
        ij = self.layer_vertex_ij[layer]
        hit = np.flatnonzero((ij[:, 0] == i) & (ij[:, 1] == j))
        if hit.size == 0:
            raise ValueError(f"layer {layer} has no vertex ({i}, {j})")
        return int(self.layer_vertex_nodes[layer][hit[0]])

    @property
    def counts(self) -> dict[str, int]:
        """Mesh sizes: nodes, DOF, triangles, bars, hinges (and of each hinge kind)."""
        m = self.model
        return dict(nodes=m.n_nodes, dof=m.n_dof, triangles=int(self.triangles.shape[0]),
                    bars=int(m.bars.shape[0]), hinges=int(m.hinges.shape[0]),
                    fold_hinges=int(np.sum(m.hinge_kind == HINGE_FOLD)),
                    bend_hinges=int(np.sum(m.hinge_kind == HINGE_BEND)),
                    link_hinges=int(np.sum(m.hinge_kind == HINGE_LINK)))

    # ------------------------------------------------------------ read-outs
    def fold_angle(self, x: Array, layer: int = 0) -> float:
        """Mean fold angle theta [rad] of a layer: the tilt of its panels from the x-y plane."""
        c = x[self.layer_panel_nodes[layer]]  # (n_p, 4, 3)
        nrm = np.cross(c[:, 2] - c[:, 0], c[:, 3] - c[:, 1])
        cz = np.abs(nrm[:, 2]) / np.linalg.norm(nrm, axis=1)
        return float(np.mean(np.arccos(np.clip(cz, -1.0, 1.0))))

    @property
    def node_link(self) -> IntArray:
        """(n_nodes,) the link each node belongs to (its row of ``link_nodes``), -1 for
        sheet (lattice) nodes."""
        owner = np.full(self.model.n_nodes, -1, dtype=np.int64)
        owner[self.link_nodes.ravel()] = np.repeat(np.arange(self.link_nodes.shape[0]), 4)
        return owner

    def in_one_link(self, elements: IntArray) -> NDArray[np.bool_]:
        """(n_elements,) True for the elements (rows of node ids: bars or hinges) whose
        nodes all belong to ONE link.  An element joining link nodes of two different
        links (a panel triangle edge between the two links embedded in one panel) is
        part of the sheet: "all nodes are link nodes" would misfile it."""
        owner = self.node_link[np.asarray(elements)]
        return (owner[:, :1] >= 0).ravel() & (owner == owner[:, :1]).all(axis=1)

    @property
    def link_bars(self) -> NDArray[np.bool_]:
        """(n_bars,) True for the bars of the links (all nodes in one link; the hinge edges
        o-p and q-r are shared with the panel triangles and sum both, Eq. BarArea)."""
        return self.in_one_link(self.model.bars)

    @property
    def sheet_bending(self) -> NDArray[np.bool_]:
        """(n_hinges,) True for the bending hinges inside sheet panels (not in links)."""
        return (self.model.hinge_kind == HINGE_BEND) & ~self.in_one_link(self.model.hinges)

    @property
    def n_lattice_nodes(self) -> int:
        """Number of sheet (lattice) nodes; link nodes are numbered after them."""
        return int(self.link_nodes.min()) if self.link_nodes.size else self.model.n_nodes

    def with_sheet_bending_factor(self, factor: float) -> StackMesh:
        """A copy whose sheets' bending hinges have ``factor`` x K_B (a sensitivity
        check of Eq. FBStiffness; 1 returns ``self``)."""
        check_range("sheet_bending_factor", factor, 0.0, lo_open=True)
        if factor == 1.0:
            return self
        k = self.model.k_hinge.copy()
        k[self.sheet_bending] *= factor
        return replace(self, model=self.model.with_hinge_stiffness(k))

    def link_angles(self, x: Array) -> Array:
        """Link rotation angle beta [rad] of every link from the coordinates ``x``.

        beta is the angle of the link o -> r from the lower panel's in-plane
        direction normal to the hinge (the side the link leans to at beta = 0)
        towards the panel's upward normal (Sec. 2.1, Eq. Local_Disp).
        """
        o, p, r = (x[self.link_nodes[:, k]] for k in (0, 1, 3))
        nrm, y1 = _frame(x[self.link_panels[:, 0]], o, p)
        y1 *= self.link_sign[:, None]
        e = r - o
        # Eq. Local_Disp: o -> r = (0, d cos beta, d sin beta) in the panel frame (x1, y1, z1)
        return np.arctan2(np.einsum("ni,ni->n", e, nrm), np.einsum("ni,ni->n", e, y1))


# Support sets on the bottom layer: (i, j, constrained DOFs) with i, j offsets from the
# layer's first vertex (i0, j0), "nx" the vertex row i0 + nx at its far x-edge; None: every
# bottom vertex fixed.  The six constraints of the paper's three-node sets remove the
# rigid-body motions.  For the basic assembly (nx = 2, ny = 3): "axis" lies on the s-s
# symmetry plane i = 1; "edge" and "corner" hold (0, 0) and two vertices of the outer rows.
SUPPORTS: dict[str, list[tuple[int | str, int, tuple[int, ...]]] | None] = {
    "axis": [(1, 0, (0, 1, 2)), (1, 2, (0, 2)), (1, 1, (0,))],
    "edge": [(0, 0, (0, 1, 2)), (0, 2, (0, 2)), ("nx", 0, (2,))],
    "corner": [(0, 0, (0, 1, 2)), ("nx", 0, (1, 2)), (0, 2, (2,))],
    "spread": [(0, 0, (0, 1, 2)), ("nx", 0, (1, 2)), (1, 2, (2,))],
    "clamped": None,
}


def fixed_dofs(mesh: StackMesh, supports: str) -> NDArray[np.bool_]:
    """(n_nodes, 3) True for the DOFs that the support set ``SUPPORTS[supports]`` fixes."""
    if supports not in SUPPORTS:
        raise ValueError(f"supports = {supports!r} must be one of {', '.join(SUPPORTS)}")
    bottom = mesh.stack.sheets[0]
    i0, j0 = bottom.i0, bottom.j0
    nx = int(bottom.mask.shape[0] + i0)
    fixed = np.zeros((mesh.model.n_nodes, 3), bool)
    if SUPPORTS[supports] is None:
        fixed[mesh.layer_vertex_nodes[0]] = True
        return fixed
    for di, dj, dofs in SUPPORTS[supports]:
        i = nx if di == "nx" else i0 + di
        fixed[mesh.node(0, i, j0 + dj), list(dofs)] = True
    return fixed


def _panel_lattice(corners: Array, r: int) -> Array:
    """Points (n_p, r+1, r+1, 3) of the r x r lattice of parallelogram panels.

    ``corners`` (n_p, 4, 3) in the order (i,j), (i+1,j), (i+1,j+1), (i,j+1).
    """
    s = np.arange(r + 1) / r
    e1 = corners[:, 1] - corners[:, 0]
    e2 = corners[:, 3] - corners[:, 0]
    return (corners[:, None, None, 0] + s[None, :, None, None] * e1[:, None, None]
            + s[None, None, :, None] * e2[:, None, None])


def _template_triangles(ids: IntArray, short_main: NDArray[np.bool_]) -> IntArray:
    """Split the sub-quads of lattice ids (n_p, r+1, r+1) into triangles.

    ``short_main[n]``: the diagonal (p, q)-(p+1, q+1) is the shorter one in panel n.
    """
    a = ids[:, :-1, :-1].reshape(ids.shape[0], -1)
    b = ids[:, 1:, :-1].reshape(ids.shape[0], -1)
    c = ids[:, 1:, 1:].reshape(ids.shape[0], -1)
    d = ids[:, :-1, 1:].reshape(ids.shape[0], -1)
    sm = short_main[:, None]
    t1 = np.where(sm[..., None], np.stack([a, b, c], -1), np.stack([a, b, d], -1))
    t2 = np.where(sm[..., None], np.stack([a, c, d], -1), np.stack([b, c, d], -1))
    return np.concatenate([t1.reshape(-1, 3), t2.reshape(-1, 3)])


def _delaunay_panel(pts2: Array, ids: IntArray, area: float, joggle: bool) -> IntArray:
    """Delaunay triangles (node ids) of one panel's points in its flat plane."""
    tri = Delaunay(pts2, qhull_options="QJ Pp" if joggle else "Qbb Qc Qz Q12")
    simp = tri.simplices
    p = pts2[simp]
    ar = 0.5 * np.abs((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
                      - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1]))
    simp = simp[ar > 1e-9 * area]
    if np.unique(simp).size != pts2.shape[0]:
        raise ValueError("mesh: a panel point was left out of the triangulation")
    return ids[simp]


def _frame(corners: Array, o: Array, p: Array) -> tuple[Array, Array]:
    """Upward unit normal of panels (n, 4, 3) and the unit vector hinge x normal."""
    nrm = np.cross(corners[:, 2] - corners[:, 0], corners[:, 3] - corners[:, 1])
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    nrm *= np.where(nrm[:, 2:3] < 0, -1.0, 1.0)
    x1 = (p - o) / np.linalg.norm(p - o, axis=1, keepdims=True)
    return nrm, np.cross(x1, nrm)


def _lean_directions(stack: Stack, corners: Array, o: Array, p: Array) -> Array:
    """In-panel unit direction, normal to each hinge, towards which the link lies at beta = 0.

    ``+-(hinge x normal)``: the sign is fixed on probe states of the rigid path
    (the core's link corners and beta), so that each link's measured angle is
    the paper's beta on mirrored panels too.
    """
    sign = np.zeros(o.shape[0])
    for probe in (30.0, 60.0, 10.0):
        th = np.deg2rad(probe)
        b = float(sway_angle(stack.cell, stack.link, th))
        if abs(np.cos(b)) < 0.05:
            continue
        s1 = stack.state(th, check_contact=False)
        lv = s1.link_vertices
        gaps = np.array([s.gap for s in stack.sites])
        idx = [(s.i, s.j) for s in stack.sites]
        c1 = np.array([s1.sheet_vertices[g][_corner_rows(stack.sheets[g], i, j)]
                       for g, (i, j) in zip(gaps, idx, strict=True)])
        n1, y1 = _frame(c1, lv[:, 0], lv[:, 1])
        e = lv[:, 3] - lv[:, 0]
        sign = np.sign(np.einsum("ni,ni->n", e, y1)) * np.sign(np.cos(b))
        break
    if np.any(sign == 0):
        raise ValueError("mesh: cannot orient the link frames (links parallel to panels?)")
    _, y0 = _frame(corners, o, p)
    return sign[:, None] * y0


def _corner_rows(sheet: Sheet, i: int, j: int) -> IntArray:
    """Rows of the panel (i, j) corners in the sheet's vertex list (topology order)."""
    pn = int(np.flatnonzero((sheet.panels[:, 0] == i) & (sheet.panels[:, 1] == j))[0])
    return sheet.topology[1][pn]


@dataclass
class _Lattice:
    """The refined lattice nodes of every layer (sheet nodes come first, layer by layer).

    ``keys[k]`` (n_k, 2): the unique indices (r i + p, r j + q) of layer k's lattice
    points; ``inv[k]`` (n_p, r+1, r+1): the row in ``keys[k]`` of each panel's points;
    ``offset[k]``: the id of layer k's first node; ``n_nodes``: all lattice nodes.
    """

    keys: list[IntArray]
    inv: list[IntArray]
    offset: list[int]
    n_nodes: int


def _lattice(stack: Stack, r: int) -> _Lattice:
    """Number the r x r sub-panel lattice points of every layer, shared by neighbours."""
    keys_l, inv_l, offset = [], [], []
    n0 = 0
    pq = np.arange(r + 1)
    for sh in stack.sheets:
        ij = sh.panels
        I = r * ij[:, 0, None, None] + pq[None, :, None]
        J = r * ij[:, 1, None, None] + pq[None, None, :]
        I, J = np.broadcast_arrays(I, J)
        keys, inv = np.unique(np.stack([I.ravel(), J.ravel()], 1), axis=0, return_inverse=True)
        keys_l.append(keys)
        inv_l.append(inv.reshape(I.shape))
        offset.append(n0)
        n0 += keys.shape[0]
    return _Lattice(keys_l, inv_l, offset, n0)


@dataclass
class _Triangulation:
    """The sheets' lattice nodes and triangles.

    ``X`` (n_lattice, 3): lattice node coordinates of the reference state [m];
    ``triangles`` (n_tri, 3) node ids, with ``layer`` and ``panel`` (row in the layer's
    panel list) of each; per layer: ``vertex_ij`` (nv, 2) lattice indices of the panel
    corners, ``vertex_nodes`` (nv,) their node ids, ``corner_nodes`` (n_p, 4) the node
    ids of each panel's corners and ``panel_index`` {(i, j): panel row}.
    """

    X: Array
    triangles: IntArray
    layer: IntArray
    panel: IntArray
    vertex_ij: list[IntArray]
    vertex_nodes: list[IntArray]
    corner_nodes: list[IntArray]
    panel_index: list[dict[tuple[int, int], int]]


def _embedded_links(stack: Stack, layer: int, panel_index: dict[tuple[int, int], int]
                    ) -> dict[int, list[tuple[int, int]]]:
    """The link nodes embedded in ``layer``'s panels: {panel row: [(link, node column)]};
    the lower nodes (o, p) of the links in gap ``layer``, the upper (q, r) of gap layer-1."""
    emb: dict[int, list[tuple[int, int]]] = {}
    for n_l, s in enumerate(stack.sites):
        for layer_of, cols in ((s.gap, (0, 1)), (s.gap + 1, (2, 3))):
            if layer_of == layer:
                pn = panel_index[(int(s.i), int(s.j))]
                emb.setdefault(pn, []).extend((n_l, c) for c in cols)
    return emb


def _linked_panel_triangles(ids: IntArray, pts_flat: Array, corners_flat: Array,
                            l_ids: IntArray, l_pts: Array, r: int) -> IntArray:
    """Delaunay triangles of one panel through its lattice points and link nodes.

    ``ids`` (r+1, r+1) lattice node ids, ``pts_flat`` (r+1, r+1, 3) and ``corners_flat``
    (4, 3) their flat-state positions [m]; ``l_ids`` (n,), ``l_pts`` (n, 2) the link nodes.
    """
    lat_ids = ids.ravel()
    lat_pts = pts_flat.reshape(-1, 3)[:, :2]
    if r > 1:  # drop interior lattice points crowding a link node
        h = min(np.linalg.norm(corners_flat[1] - corners_flat[0]),
                np.linalg.norm(corners_flat[3] - corners_flat[0])) / r
        pq = np.stack(np.meshgrid(np.arange(r + 1), np.arange(r + 1),
                                  indexing="ij"), -1).reshape(-1, 2)
        interior = np.all((pq > 0) & (pq < r), axis=1)
        dist = np.linalg.norm(lat_pts[:, None] - l_pts[None], axis=2).min(axis=1)
        keep = ~interior | (dist > 0.45 * h)
        lat_ids, lat_pts = lat_ids[keep], lat_pts[keep]
    area = float(np.linalg.norm(np.cross(corners_flat[1] - corners_flat[0],
                                         corners_flat[3] - corners_flat[0])))
    return _delaunay_panel(np.vstack([lat_pts, l_pts]), np.concatenate([lat_ids, l_ids]),
                           area, joggle=r > 1)


def _triangulate_sheets(stack: Stack, st: StackState, flat: StackState, lat: _Lattice,
                        link_nodes: IntArray, r: int, embed: bool = True) -> _Triangulation:
    """Place the lattice nodes at the state ``st`` and triangulate every panel: plain
    panels by the sub-quad template (short diagonals), panels carrying link nodes by a
    Delaunay triangulation of their flat state (``flat``) through them, or with
    ``embed=False`` by the template too (the links then tied, :func:`_ties`)."""
    lv_flat = flat.link_vertices
    X_parts: list[Array] = []
    tris: list[IntArray] = []
    tri_layer: list[IntArray] = []
    tri_panel: list[IntArray] = []
    vertex_ij: list[IntArray] = []
    vertex_nodes: list[IntArray] = []
    corner_nodes: list[IntArray] = []
    panel_index: list[dict[tuple[int, int], int]] = []
    for k, sh in enumerate(stack.sheets):
        keys, inv, n0 = lat.keys[k], lat.inv[k], lat.offset[k]
        ids = inv + n0
        quads = st.sheet_panels[k]
        corners = st.sheet_vertices[k][quads]
        corners_flat = flat.sheet_vertices[k][quads]
        pts = _panel_lattice(corners, r)
        pts_flat = _panel_lattice(corners_flat, r)
        X = np.zeros((keys.shape[0], 3))
        X[inv.ravel()] = pts.reshape(-1, 3)
        X_parts.append(X)
        vij, _ = sh.topology
        vertex_ij.append(vij)
        vnodes = n0 + np.searchsorted(keys[:, 0] * (1 << 32) + keys[:, 1],
                                      (r * vij[:, 0]) * (1 << 32) + r * vij[:, 1])
        vertex_nodes.append(vnodes)
        corner_nodes.append(vnodes[quads])
        pidx = {(int(a), int(b)): n for n, (a, b) in enumerate(sh.panels)}
        panel_index.append(pidx)
        emb = _embedded_links(stack, k, pidx) if embed else {}
        d1 = np.linalg.norm(corners_flat[:, 2] - corners_flat[:, 0], axis=1)
        d2 = np.linalg.norm(corners_flat[:, 3] - corners_flat[:, 1], axis=1)
        plain = np.array([n not in emb for n in range(sh.panels.shape[0])], dtype=bool)
        if plain.any():
            t = _template_triangles(ids[plain], (d1 <= d2)[plain])
            # _template_triangles stacks all t1 then all t2: panel ids in the same order
            pn = np.concatenate([np.repeat(np.flatnonzero(plain), r * r)] * 2)
            tris.append(t)
            tri_panel.append(pn)
            tri_layer.append(np.full(t.shape[0], k))
        for pn, members in emb.items():
            l_ids = np.array([link_nodes[a, c] for a, c in members])
            l_pts = np.array([lv_flat[a, c, :2] for a, c in members])
            t = _linked_panel_triangles(ids[pn], pts_flat[pn], corners_flat[pn], l_ids, l_pts, r)
            tris.append(t)
            tri_panel.append(np.full(t.shape[0], pn))
            tri_layer.append(np.full(t.shape[0], k))
    return _Triangulation(X=np.vstack(X_parts), triangles=np.concatenate(tris),
                          layer=np.concatenate(tri_layer), panel=np.concatenate(tri_panel),
                          vertex_ij=vertex_ij, vertex_nodes=vertex_nodes,
                          corner_nodes=corner_nodes, panel_index=panel_index)


def _ties(stack: Stack, X0: Array, link_nodes: IntArray, tri: _Triangulation,
          k_scale: float) -> tuple[IntArray, Array, IntArray, Array]:
    """Tie every link node to the plain (template) triangle of its panel that holds it:
    two bars to the ends of the triangle edge farthest from the node and a hinge about that
    edge whose wings are the triangle's third corner and the node (rest angle ~0: both
    wings on one side).  Three constraints on the node's three DOFs, statically
    determinate: the node follows the triangle without stiffening the panel (an N4B5 panel
    stays one).  Returns (tie bars (2 n, 2), their k [N/m], tie hinges (n, 4), their k
    [N m/rad]); ``k_scale`` [N/m] = TIE_FACTOR x E t of the sheet."""
    gap = np.array([s.gap for s in stack.sites], dtype=np.int64)
    pn = np.array([[tri.panel_index[int(g + side)][(int(s.i), int(s.j))] for side in (0, 1)]
                   for g, s in zip(gap, stack.sites, strict=True)], dtype=np.int64)
    # (o, p) on the lower panel (layer gap), (q, r) on the upper (gap + 1)
    node_layer = (gap[:, None] + np.array([0, 0, 1, 1])).ravel()
    node_panel = pn[:, [0, 0, 1, 1]].ravel()
    nodes = link_nodes.ravel()
    # every panel has the same number of template triangles: group them by panel
    n_max = int(tri.panel.max(initial=0)) + 1
    key = tri.layer * n_max + tri.panel
    order = np.argsort(key, kind="stable")
    per = int(np.bincount(key).max())
    start = np.searchsorted(key[order], node_layer * n_max + node_panel)
    cand = order[start[:, None] + np.arange(per)]  # (n, per) triangle rows
    P = X0[tri.triangles[cand]]  # (n, per, 3 corners, 3)
    x = X0[nodes][:, None]
    # barycentric coordinates of the node in each candidate (least squares in 3D)
    e1, e2, dx = P[:, :, 1] - P[:, :, 0], P[:, :, 2] - P[:, :, 0], x - P[:, :, 0]
    g11, g12, g22 = (np.einsum("npi,npi->np", u, v) for u, v in ((e1, e1), (e1, e2), (e2, e2)))
    r1, r2 = np.einsum("npi,npi->np", dx, e1), np.einsum("npi,npi->np", dx, e2)
    det = g11 * g22 - g12**2
    l1 = (g22 * r1 - g12 * r2) / det
    l2 = (g11 * r2 - g12 * r1) / det
    lam = np.stack([1.0 - l1 - l2, l1, l2], -1)  # (n, per, 3)
    best = np.argmax(lam.min(axis=2), axis=1)
    rows = np.arange(nodes.size)
    lam_b = lam[rows, best]
    if np.any(lam_b.min(axis=1) < -1e-9):
        raise ValueError("mesh: a link node lies outside its panel (link_panel_mesh 'tied')")
    corners = tri.triangles[cand[rows, best]]  # (n, 3)
    Pb = P[rows, best]
    # the node's distance from each edge (opposite corner i) is lam_i x the altitude h_i
    area2 = np.linalg.norm(np.cross(Pb[:, 1] - Pb[:, 0], Pb[:, 2] - Pb[:, 0]), axis=1)
    opp = np.stack([np.linalg.norm(Pb[:, (i + 2) % 3] - Pb[:, (i + 1) % 3], axis=1)
                    for i in range(3)], 1)
    dist = lam_b * (area2[:, None] / opp)
    i = np.argmax(dist, axis=1)
    ci = corners[rows, i]
    cj = corners[rows, (i + 1) % 3]
    ck = corners[rows, (i + 2) % 3]
    h = dist[rows, i]
    bars = np.concatenate([np.stack([nodes, cj], 1), np.stack([nodes, ck], 1)])
    hinges = np.stack([ci, cj, ck, nodes], 1)
    return (np.sort(bars, axis=1), np.full(bars.shape[0], k_scale), hinges,
            k_scale * h**2)


def _link_triangles(link_nodes: IntArray) -> IntArray:
    """The two triangles (o, p, q), (o, q, r) of every link (diagonal o-q)."""
    o, p, q, rr = link_nodes.T
    return np.concatenate([np.stack([o, p, q], 1), np.stack([o, q, rr], 1)])


def _drop_unused_nodes(X0: Array, tri: _Triangulation, link_nodes: IntArray
                       ) -> tuple[Array, _Triangulation, IntArray]:
    """Remove the nodes no triangle uses (lattice points dropped near link nodes, which
    would float free) and renumber the rest."""
    used = np.zeros(X0.shape[0], bool)
    used[tri.triangles.ravel()] = True
    used[link_nodes.ravel()] = True
    if used.all():
        return X0, tri, link_nodes
    remap = np.cumsum(used) - 1
    tri = replace(tri, triangles=remap[tri.triangles],
                  vertex_nodes=[remap[v] for v in tri.vertex_nodes],
                  corner_nodes=[remap[v] for v in tri.corner_nodes])
    return X0[used], tri, remap[link_nodes]


def _bars(X0: Array, triangles: IntArray, is_link: NDArray[np.bool_], sheet: Material,
          link: Material, bar_area: str = "paper", sheet_scale: Array | float = 1.0
          ) -> tuple[IntArray, Array]:
    """Bars on the unique triangle edges (n_bars, 2) and their axial stiffness [N/m],
    summed over the triangles sharing a bar, each with its own material; ``bar_area``
    the reading of the bar areas (:data:`~.materials.BAR_AREAS`); ``sheet_scale`` (n_tri,)
    multiplies the sheet triangles' E (1 for link triangles)."""
    E = np.where(is_link, link.E, sheet.E * np.broadcast_to(sheet_scale, is_link.shape))
    nu = np.where(is_link, link.nu, sheet.nu)
    t = np.where(is_link, link.t, sheet.t)
    # Eq. BarArea: K_S = E A / L_S of every triangle edge
    kt = triangle_bar_stiffness(X0[triangles], E, nu, t, bar_area)  # (n_tri, 3)
    edges = np.stack([triangles, np.roll(triangles, -1, axis=1)], -1).reshape(-1, 2)
    edges = np.sort(edges, axis=1)
    bars, bar_of = np.unique(edges, axis=0, return_inverse=True)
    return bars, np.bincount(bar_of.ravel(), kt.ravel(), bars.shape[0])


class _SheetEdges:
    """The edges of the sheet triangles and the triangles on each side.

    ``edges`` (n_e, 2) sorted node pairs, ``count`` (n_e,) triangles per edge,
    ``order`` the flat edge slots (3 per triangle) sorted by edge, ``start`` each
    edge's first position in ``order``, ``wing`` (n_tri, 3) the node opposite each slot.
    """

    def __init__(self, triangles: IntArray) -> None:
        se = np.stack([triangles, np.roll(triangles, -1, axis=1)], -1)  # (n, 3, 2)
        self.wing = np.roll(triangles, -2, axis=1)  # vertex opposite each edge
        self.slot_edges = np.sort(se.reshape(-1, 2), axis=1)
        self.edges, inv, self.count = np.unique(self.slot_edges, axis=0, return_inverse=True,
                                                return_counts=True)
        self.inv = inv.ravel()
        if np.any(self.count > 2):
            raise ValueError("mesh: a sheet edge is shared by more than two triangles")
        self.order = np.argsort(self.inv, kind="stable")
        self.start = np.cumsum(self.count) - self.count

    def interior(self) -> IntArray:
        """(n_i, 2) flat slot indices of the two sides of every interior edge."""
        inner = self.count[self.inv[self.order]] == 2
        return self.order[inner].reshape(-1, 2)

    def wings(self, a: IntArray, b: IntArray, n_nodes: int) -> IntArray:
        """(n, 2) wing nodes of the interior edges a-b; ValueError naming the first
        pair that is not an interior edge."""
        code = self.edges[:, 0] * n_nodes + self.edges[:, 1]
        e = np.sort(np.stack([a, b], 1), axis=1)
        u = np.searchsorted(code, e[:, 0] * n_nodes + e[:, 1])
        uc = np.minimum(u, code.size - 1)
        ok = (u < code.size) & (code[uc] == e[:, 0] * n_nodes + e[:, 1])
        ok &= self.count[uc] == 2
        if not ok.all():
            bad = int(np.flatnonzero(~ok)[0])
            raise ValueError(
                f"mesh: link {bad} hinge is not an interior edge of its panel "
                "(links too close to each other or to the panel edge)")
        return self.wing.ravel()[np.stack([self.order[self.start[u]],
                                           self.order[self.start[u] + 1]], 1)]


def _sheet_hinges(X0: Array, tri: _Triangulation, edges: _SheetEdges, stack: Stack,
                  sheet: Material, l_star_over_t: float
                  ) -> tuple[IntArray, Array, IntArray, IntArray, IntArray]:
    """Hinges on the interior edges of the sheet triangles: (hinges (n, 4), stiffness
    [N m/rad], kind, crease (n, 5), a sheet triangle on the hinge (n,)).  Edges between
    two panels are folding hinges (named by their crease's lattice end vertices), edges
    inside a panel bending hinges."""
    pairs = edges.interior()  # flat edge-slot indices, two per interior edge
    tri_of = pairs // 3
    ax = edges.slot_edges[pairs[:, 0]]
    w1 = edges.wing.ravel()[pairs[:, 0]]
    w2 = edges.wing.ravel()[pairs[:, 1]]
    hinges = np.stack([w1, ax[:, 0], ax[:, 1], w2], 1)
    same_panel = ((tri.panel[tri_of[:, 0]] == tri.panel[tri_of[:, 1]])
                  & (tri.layer[tri_of[:, 0]] == tri.layer[tri_of[:, 1]]))
    L_ax = np.linalg.norm(X0[ax[:, 1]] - X0[ax[:, 0]], axis=1)
    # Eq. FBStiffness: K_B on bending hinges, K_F on the creases
    k = np.where(same_panel, bend_stiffness(L_ax, sheet),
                 fold_stiffness(L_ax, sheet, l_star_over_t))
    kind = np.where(same_panel, HINGE_BEND, HINGE_FOLD)
    crease = np.full((hinges.shape[0], 5), -1, dtype=np.int64)
    fold_rows = np.flatnonzero(~same_panel)
    if fold_rows.size:  # creases between panels: named by their lattice end vertices
        offs = np.cumsum([0] + [s_.panels.shape[0] for s_ in stack.sheets])
        all_ij = np.concatenate([s_.panels for s_ in stack.sheets])
        ta, tb = tri_of[fold_rows, 0], tri_of[fold_rows, 1]
        layer = tri.layer[ta]
        pa = all_ij[offs[layer] + tri.panel[ta]]
        pb = all_ij[offs[layer] + tri.panel[tb]]
        a_crease = pa[:, 0] != pb[:, 0]
        imax = np.maximum(pa[:, 0], pb[:, 0])
        jmax = np.maximum(pa[:, 1], pb[:, 1])
        crease[fold_rows] = np.where(
            a_crease[:, None],
            np.stack([layer, imax, pa[:, 1], imax, pa[:, 1] + 1], 1),
            np.stack([layer, pa[:, 0], jmax, pa[:, 0] + 1, jmax], 1))
    return hinges, k, kind, crease, tri_of[:, 0]


@dataclass
class _LinkHinges:
    """The hinges of the links: ``hinges`` (3 n_links, 4) (bending on the diagonal o-q,
    then the lower folding hinges o-p, then the upper r-q), ``k`` [N m/rad], ``kind``;
    per link ``panels`` (n_links, 2, 4) the corner nodes of its lower and upper panel,
    ``lean`` (n_links, 3) and ``sign`` as in :class:`StackMesh`."""

    hinges: IntArray
    k: Array
    kind: IntArray
    panels: IntArray
    lean: Array
    sign: Array


def _link_hinges(stack: Stack, X0: Array, link_nodes: IntArray, tri: _Triangulation,
                 edges: _SheetEdges, link: Material, l_star_over_t: float,
                 tied: bool = False) -> _LinkHinges:
    """Each link's bending hinge and its two folding hinges to the panels; a folding
    hinge's panel wing is the panel node on the side away from the link's lean (of the
    hinge's two panel triangles; ``tied``: of the panel's four corners, the hinge then not
    being a panel edge)."""
    n_links = link_nodes.shape[0]
    if not n_links:
        return _LinkHinges(np.zeros((0, 4), np.int64), np.zeros(0), np.zeros(0, np.int64),
                           np.zeros((0, 2, 4), dtype=np.int64), np.zeros((0, 3)), np.ones(0))
    o, p, q, rr = link_nodes.T
    panels = np.zeros((n_links, 2, 4), dtype=np.int64)
    for side in (0, 1):
        for n_l, s in enumerate(stack.sites):
            layer = int(s.gap + side)
            pn = tri.panel_index[layer][(int(s.i), int(s.j))]
            panels[n_l, side] = tri.corner_nodes[layer][pn]
    lean = _lean_directions(stack, X0[panels[:, 0]], X0[o], X0[p])
    _, y_ref = _frame(X0[panels[:, 0]], X0[o], X0[p])
    sign = np.sign(np.einsum("ni,ni->n", lean, y_ref))

    def panel_wing(a_: IntArray, b_: IntArray, side_sign: float) -> IntArray:
        """The panel wing node of each hinge a-b on the side ``side_sign`` x lean."""
        cand = (panels[:, 1 if side_sign > 0 else 0] if tied
                else edges.wings(a_, b_, X0.shape[0]))
        mid = 0.5 * (X0[a_] + X0[b_])
        side = side_sign * np.einsum("nki,ni->nk", X0[cand] - mid[:, None], lean)
        return cand[np.arange(cand.shape[0]), np.argmax(side, axis=1)]

    wl = panel_wing(o, p, -1.0)
    wu = panel_wing(rr, q, 1.0)
    hinges = np.concatenate([
        np.stack([p, o, q, rr], 1),  # link bending on the diagonal o -> q
        np.stack([q, o, p, wl], 1),  # lower folding hinge o -> p
        np.stack([o, rr, q, wu], 1),  # upper folding hinge r -> q
    ])
    diag = np.linalg.norm(X0[q] - X0[o], axis=1)
    wlen = np.linalg.norm(X0[p] - X0[o], axis=1)
    # Eq. FBStiffness: K_B on the link diagonal, K_F on the two link hinges
    k = np.concatenate([bend_stiffness(diag, link), fold_stiffness(wlen, link, l_star_over_t),
                        fold_stiffness(wlen, link, l_star_over_t)])
    kind = np.concatenate([np.full(n_links, HINGE_BEND), np.full(2 * n_links, HINGE_LINK)])
    return _LinkHinges(hinges, k, kind, panels, lean, sign)


def mesh_stack(stack: Stack, theta: float, sheet: Material = PAPERBOARD,
               link: Material = MYLAR, refine: int = 1,
               l_star_over_t: float = L_STAR_OVER_T, check_contact: bool = True,
               beta: float | None = None, bar_area: str = "paper",
               sheets: str = "elastic", rigid_factor: float | None = None,
               link_panel_mesh: str = "embedded", tie_factor: float | None = None
               ) -> StackMesh:
    """Mesh ``stack`` with its reference (stress-free) state at fold angle ``theta`` [rad].

    Parameters
    ----------
    stack : the stack (layers, links, eta, d, w).
    theta : fold angle of the reference state [rad]; 0 = flat.
    sheet, link : materials of the sheets and of the links.
    refine : panel subdivision (an integer >= 1); 1 = one quad per panel.
    l_star_over_t : L*/t of the folding hinges (paper: 600).
    check_contact : refuse a theta past the self-locking angle (default).
    beta : link angle of the reference state [rad] (default: the rigid path).
    bar_area : reading of the bars' axial stiffness, ``"paper"`` (Eq. BarArea as printed)
        or ``"merlin"`` (matched to the continuum membrane; :data:`~.materials.BAR_AREAS`).
    sheets : ``"elastic"`` (Eqs. FBStiffness, BarArea) or ``"rigid"``: the sheets' bars
        and bending hinges (their share of the bars shared with a link triangle
        included) ``RIGID_SHEET_FACTOR`` times stiffer, the creases' K_F unchanged, so
        that only the creases and the links deform (a limit reading, docs/mechanics.md).
    rigid_factor : that factor for ``sheets = "rigid"`` (default ``RIGID_SHEET_FACTOR``;
        the nonlinear folding paths need a smaller one, ``folding.RIGID_SHEET_FACTOR_PATHS``).
    link_panel_mesh : ``"embedded"`` (the link nodes embedded in a Delaunay patch of the
        panel, every interior edge a bending hinge with Eq. FBStiffness), ``"rigid"``
        (the same patch, its bars and bending hinges ``rigid_factor`` times stiffer: the
        link-carrying panels no softer than plain ones, an upper bound of their stiffness)
        or ``"tied"`` (every panel meshed as a plain one, N4B5 at ``refine = 1``, and each
        link node tied to the panel triangle holding it by two bars and a hinge,
        ``TIE_FACTOR``; :func:`_ties`).
    tie_factor : that factor for ``link_panel_mesh = "tied"`` (default ``TIE_FACTOR``; the
        folding paths need a smaller one, ``folding.TIE_FACTOR_PATHS``).
    """
    r = int(check_count("refine", refine, 1))
    if sheets not in SHEETS:
        raise ValueError(f"sheets = {sheets!r} must be one of {', '.join(SHEETS)}")
    if link_panel_mesh not in LINK_PANEL_MESHES:
        raise ValueError(f"link_panel_mesh = {link_panel_mesh!r} must be one of "
                         f"{', '.join(LINK_PANEL_MESHES)}")
    rf = RIGID_SHEET_FACTOR if rigid_factor is None else float(rigid_factor)
    check_range("rigid_factor", rf, 1.0)
    tf = TIE_FACTOR if tie_factor is None else float(tie_factor)
    check_range("tie_factor", tf, 1.0)
    sheet_k = sheet.scaled(rf) if sheets == "rigid" else sheet
    st = stack.state(theta, beta, check_contact=check_contact, on_path=False)
    flat = stack.state(0.0, check_contact=False)
    n_links = len(stack.sites)
    lat = _lattice(stack, r)
    link_nodes = lat.n_nodes + np.arange(4 * n_links, dtype=np.int64).reshape(-1, 4)
    tied = link_panel_mesh == "tied"
    tri = _triangulate_sheets(stack, st, flat, lat, link_nodes, r, embed=not tied)
    X0 = np.vstack([tri.X, st.link_vertices.reshape(-1, 3)])
    X0, tri, link_nodes = _drop_unused_nodes(X0, tri, link_nodes)
    link_tris = _link_triangles(link_nodes)
    all_tris = np.concatenate([tri.triangles, link_tris])
    is_link_tri = np.concatenate([np.zeros(tri.triangles.shape[0], bool),
                                  np.ones(link_tris.shape[0], bool)])
    # the sheet triangles of the panels that carry link nodes
    pkey = tri.layer * (int(tri.panel.max(initial=0)) + 1) + tri.panel
    in_lp = np.isin(pkey, pkey[np.isin(tri.triangles, link_nodes).any(axis=1)])
    lp_scale = np.where(in_lp, rf, 1.0) if link_panel_mesh == "rigid" else 1.0
    scale = np.concatenate([np.broadcast_to(lp_scale, in_lp.shape),
                            np.ones(link_tris.shape[0])])
    bars, k_bar = _bars(X0, all_tris, is_link_tri, sheet_k, link, bar_area, scale)
    tie_bars = np.zeros(bars.shape[0], bool)
    tie_h, k_tie_h = np.zeros((0, 4), np.int64), np.zeros(0)
    if tied and n_links:
        tb, k_tb, tie_h, k_tie_h = _ties(stack, X0, link_nodes, tri,
                                         tf * sheet_k.E * sheet_k.t)
        bars, k_bar = np.concatenate([bars, tb]), np.concatenate([k_bar, k_tb])
        tie_bars = np.concatenate([tie_bars, np.ones(tb.shape[0], bool)])
    edges = _SheetEdges(tri.triangles)
    sheet_hinges, k_sheet, kind_sheet, crease, tri_of = _sheet_hinges(
        X0, tri, edges, stack, sheet, l_star_over_t)
    if sheets == "rigid":  # K_B ~ E: the panels' bending hinges stiffened, creases kept
        k_sheet = np.where(kind_sheet == HINGE_BEND, rf * k_sheet, k_sheet)
    if link_panel_mesh == "rigid":  # the link panels' own bending hinges
        k_sheet = np.where((kind_sheet == HINGE_BEND) & in_lp[tri_of], rf * k_sheet, k_sheet)
    lh = _link_hinges(stack, X0, link_nodes, tri, edges, link, l_star_over_t, tied)
    model = BarHingeModel(
        X0=X0, bars=bars, k_bar=k_bar,
        hinges=np.concatenate([sheet_hinges, lh.hinges, tie_h]),
        k_hinge=np.concatenate([k_sheet, lh.k, k_tie_h]),
        hinge_kind=np.concatenate([kind_sheet, lh.kind,
                                   np.full(tie_h.shape[0], HINGE_TIE, np.int64)]),
    )
    link_hinge_ids = sheet_hinges.shape[0] + np.arange(3 * n_links).reshape(3, -1).T
    crease = np.concatenate([crease, np.full((lh.hinges.shape[0] + tie_h.shape[0], 5), -1,
                                             np.int64)])
    tri_layer_all = np.concatenate([tri.layer, np.full(link_tris.shape[0], -1)])
    return StackMesh(model=model, stack=stack, theta=st.theta, refine=r,
                     layer_vertex_ij=tri.vertex_ij, layer_vertex_nodes=tri.vertex_nodes,
                     link_nodes=link_nodes, link_panels=lh.panels, link_lean=lh.lean,
                     link_sign=lh.sign, link_hinges=link_hinge_ids, triangles=all_tris,
                     tri_layer=tri_layer_all, crease=crease, tie_bars=tie_bars)


def mesh_sheet(cell: MiuraCell, nx: int, ny: int, theta: float = 0.0,
               sheet: Material = PAPERBOARD, refine: int = 1,
               l_star_over_t: float = L_STAR_OVER_T) -> StackMesh:
    """A single Miura sheet of ``nx`` x ``ny`` panels (``refine = 1``: the N4B5 model).

    A 10 x 10-cell sheet is ``nx = ny = 20`` (441 nodes, 1323 DOF).
    """
    stack = Stack(cell, Link(np.pi / 3, cell.a), [Sheet.rect(nx, ny)])
    return mesh_stack(stack, theta, sheet=sheet, refine=refine, l_star_over_t=l_star_over_t)
