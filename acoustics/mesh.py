"""Meshing a :class:`~acoustics.scenes.Scene`: gmsh triangles, PML frame, cracks for plates.

Stage two of the chain (scenes -> **mesh** -> forms -> solve -> metrics -> figures).
:func:`build_mesh` returns a :class:`SceneMesh`: a scikit-fem triangle mesh
(``MeshTri1``, or a curved mesh whose boundary nodes lie on the circles of
the scene: ``MeshTri2`` for isoparametric P2, :class:`MeshTri3` /
:class:`MeshTri4` for isoparametric P3 / P4), a region label per element, and
the facet sets the forms need:

* every thin plate is an embedded curve of the gmsh mesh whose nodes are then
  duplicated (a crack): the elements on one side get the copies, so the
  pressure may jump across the plate.  A plate tip inside the fluid keeps its
  single node (the jump vanishes there, as it must at a free edge); a plate end
  on a boundary is split too.  ``plate_pairs`` lists, per plate, the facet
  indices of its two faces, paired facet by facet;
* ``rigid_facets``: boundary facets on obstacles and plate faces (where the
  background's normal velocity must be cancelled);
* ``outer_facets``: the outer edge of the PML (or the absorbing boundary).

Meshes for P3 and P4 have their triangles' vertex indices sorted: scikit-fem
numbers the two (three) DOFs on an edge from its lower to its higher vertex
index, so an unsorted triangle would not match its neighbour along the edge
(a non-conforming space: the H1 error of an interpolant does not converge).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy import sparse
from scipy.sparse.csgraph import connected_components
from skfem import ElementTriP3, ElementTriP4, MeshTri1
from skfem.element.element_h1 import ElementH1
from skfem.mapping import MappingIsoparametric
from skfem.mesh.mesh_2d_2 import Mesh2D2
from skfem.refdom import RefLine

from .scenes import Circle, Polygon, Scene

__all__ = ["MeshSizes", "SceneMesh", "build_mesh", "REGION_AIR", "REGION_PML", "MeshTri3",
           "MeshTri4", "GEOMETRY_ORDERS"]

REGION_AIR = -1
REGION_PML = -2
IArray = NDArray[np.int64]
#: Polynomial degrees of the element map (1: straight triangles).
GEOMETRY_ORDERS = (1, 2, 3, 4)


class ElementLineLagrange(ElementH1):
    """Nodal Lagrange element of degree ``p`` on [0, 1]: the trace of a P``p`` triangle map
    on an edge (nodes 0, 1, then 1/p, ..., (p-1)/p: scikit-fem's facet-DOF order on an edge
    from its lower to its higher vertex)."""

    nodal_dofs = 1
    refdom = RefLine

    def __init__(self, p: int):
        self.p = p
        self.interior_dofs = p - 1
        self.maxdeg = p
        self.dofnames = ["u"] * (p + 1)
        self.nodes = np.r_[0.0, 1.0, np.arange(1, p) / p]
        self.doflocs = self.nodes[:, None]

    def lbasis(self, X, i):
        x = X[0]
        others = np.delete(self.nodes, i)
        den = np.prod(self.nodes[i] - others)
        factors = [x - o for o in others]
        phi = np.prod(factors, axis=0) / den
        dphi = sum(np.prod([f for j, f in enumerate(factors) if j != m], axis=0)
                   for m in range(len(factors))) / den
        return phi, np.array([dphi])


class _IsoparametricMapping(MappingIsoparametric):
    """scikit-fem's isoparametric map with the inverse started at the straight triangle's
    inverse (its Newton iteration starts at (0.5, 0.5): ~16 steps instead of 2-3 for
    the facet points of every FacetBasis and the probes)."""

    def G(self, X, find=None):
        x = super().G(X, find=find)
        self._last_facets = (x.copy(), X, find)  # FacetBasis inverts these points next
        return x

    def _facet_reference(self, x, tind):
        """Reference coordinates of the points :meth:`G` just mapped, if ``x`` are they and
        ``tind`` their facets' elements: the element map restricted to a local edge is the
        facet map (the same Lagrange nodes in the same order: triangles sorted), so the
        point at facet parameter ``s`` is ``ref_a + s (ref_b - ref_a)``, no Newton needed."""
        last = getattr(self, "_last_facets", None)
        if (last is None or last[2] is None or tind is None or last[0].shape != x.shape
                or not np.array_equal(last[0], x)):
            return None
        _, X, find = last
        mesh = self.mesh
        if not np.array_equal(mesh.f2t[0, find], tind) and not np.array_equal(
                mesh.f2t[1, find], tind):
            return None
        tv = mesh.t[:, tind]
        ia = np.argmax(tv == mesh.facets[0, find], axis=0)
        ib = np.argmax(tv == mesh.facets[1, find], axis=0)
        ref = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]).T  # (2, 3)
        a, b = ref[:, ia][:, :, None], ref[:, ib][:, :, None]
        return a + np.asarray(X)[0][None, None, :] * (b - a)

    def invF(self, x, tind=None, newton_max_iters=50, newton_tol=1e-12):
        Y = self._facet_reference(x, tind)
        if Y is not None:
            return Y
        last = getattr(self, "_last_inverse", None)  # probes may ask twice for the same
        if (last is not None and last[0].shape == x.shape and np.array_equal(last[0], x)
                and np.array_equal(last[1], tind)):
            return last[2].copy()
        X = self._invF(x, tind, newton_max_iters, newton_tol)
        self._last_inverse = (x.copy(), None if tind is None else np.array(tind), X.copy())
        return X

    def _invF(self, x, tind, newton_max_iters, newton_tol):
        t = self.mesh.t if tind is None else self.mesh.t[:, tind]
        p = self.mesh.doflocs
        a = p[:, t[0]][:, :, None]
        b, c = p[:, t[1]][:, :, None] - a, p[:, t[2]][:, :, None] - a
        d = x - a
        det = b[0] * c[1] - b[1] * c[0]
        X = np.stack([c[1] * d[0] - c[0] * d[1], b[0] * d[1] - b[1] * d[0]]) / det
        X = np.clip(X, 0.0, 1.0)
        for _ in range(newton_max_iters):
            dX = np.einsum("ijkl,jkl->ikl", self.invDF(X, tind), x - self.F(X, tind))
            X = np.clip(X + dX, 0.0, 1.0)
            if (np.linalg.norm(dX, 1, (0, 2)) < newton_tol).all():
                return X
        raise RuntimeError(f"inverse isoparametric map: Newton did not reach {newton_tol:g}")


class _FastInverse:
    """Mixin: the mesh's mapping is :class:`_IsoparametricMapping`."""

    def _mapping(self):
        if not hasattr(self, "_cached_mapping"):
            self._cached_mapping = _IsoparametricMapping(self, self.elem(), self.bndelem)
        return self._cached_mapping


@dataclass(repr=False)
class MeshTri3(_FastInverse, Mesh2D2, MeshTri1):
    """Cubic triangle mesh (isoparametric P3 geometry); ``doflocs`` in scikit-fem's
    ElementTriP3 DOF order (vertices, two nodes per facet, one per triangle)."""

    elem: type = ElementTriP3
    affine: bool = False
    sort_t: bool = False

    @property
    def bndelem(self):
        return ElementLineLagrange(3)


@dataclass(repr=False)
class MeshTri4(_FastInverse, Mesh2D2, MeshTri1):
    """Quartic triangle mesh (isoparametric P4 geometry), ElementTriP4 DOF order."""

    elem: type = ElementTriP4
    affine: bool = False
    sort_t: bool = False

    @property
    def bndelem(self):
        return ElementLineLagrange(4)


@dataclass(frozen=True)
class MeshSizes:
    """Target element sizes [m]: air, each medium, along plates, on obstacles."""

    h: float
    h_media: tuple[float, ...] = ()
    h_plate: float | None = None
    h_obstacle: float | None = None


@dataclass
class SceneMesh:
    """A meshed scene (see the module docstring)."""

    scene: Scene
    mesh: object  # skfem.MeshTri1 | skfem.MeshTri2 | MeshTri3 | MeshTri4
    region: IArray
    outer: tuple[float, float, float, float]
    pml_thickness: float
    plate_pairs: list[tuple[IArray, IArray]] = field(default_factory=list)
    rigid_facets: IArray = field(default_factory=lambda: np.zeros(0, np.int64))
    outer_facets: IArray = field(default_factory=lambda: np.zeros(0, np.int64))
    curved: bool = False
    geometry_order: int = 1
    wall_time: float = 0.0

    @property
    def n_elements(self) -> int:
        return int(self.mesh.t.shape[1])

    @property
    def linear(self):
        """The straight-sided P1 mesh on the same vertices (for point location)."""
        from skfem import MeshTri1

        if isinstance(self.mesh, MeshTri1):
            return self.mesh
        nv = int(self.mesh.t.max()) + 1
        return MeshTri1(self.mesh.doflocs[:, :nv], self.mesh.t, sort_t=False)


def _gmsh_triangles(scene: Scene, sizes: MeshSizes, pml: float, pml_lines: bool = False
                    ) -> tuple[NDArray[np.float64], IArray, list[IArray]]:
    """Mesh the scene with gmsh (OpenCASCADE kernel); returns points (2, n),
    triangles (3, m) and, per plate, its mesh edges (E, 2) as vertex indices.

    ``pml_lines``: also mesh the box's edges continued through the PML frame, so that
    no triangle straddles the corner layers' inner edges, where the stretch of the
    other axis starts (its second derivative jumps there: with the lines the
    coefficients are smooth on every triangle, which P3/P4 need for their order).
    """
    import gmsh

    x0, x1, y0, y1 = scene.box
    X0, X1, Y1 = x0 - pml, x1 + pml, y1 + pml
    Y0 = y0 if scene.ground else y0 - pml
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add(scene.name)
        occ = gmsh.model.occ
        outer = occ.addRectangle(X0, Y0, 0.0, X1 - X0, Y1 - Y0)
        inner = occ.addRectangle(x0, y0, 0.0, x1 - x0, y1 - y0)

        def polygon(v):
            pts = [occ.addPoint(float(a), float(b), 0.0) for a, b in v]
            lines = [occ.addLine(pts[i], pts[(i + 1) % len(pts)]) for i in range(len(pts))]
            return occ.addPlaneSurface([occ.addCurveLoop(lines)])

        tools = []
        for ob in scene.obstacles:
            if isinstance(ob, Circle):
                tools.append((2, occ.addDisk(ob.centre[0], ob.centre[1], 0.0, ob.radius,
                                             ob.radius)))
            elif isinstance(ob, Polygon):
                tools.append((2, polygon(ob.array)))
        dom = [(2, outer)]
        inner_d = [(2, inner)]
        if tools:  # the obstacles are holes in every surface that covers them
            dom, _ = occ.cut(dom, tools, removeTool=False)
            inner_d, _ = occ.cut(inner_d, tools)
        pieces = list(inner_d)
        pieces += [(2, polygon(m.polygon.array)) for m in scene.media]
        plate_lines = []
        for pl in scene.plates:
            v = pl.array
            pts = [occ.addPoint(float(a), float(b), 0.0) for a, b in v]
            plate_lines.append([occ.addLine(pts[i], pts[i + 1]) for i in range(len(pts) - 1)])
        pieces += [(1, c) for lines in plate_lines for c in lines]
        if pml_lines and pml > 0:
            segs = [((X0, y1), (x0, y1)), ((x1, y1), (X1, y1)),
                    ((x0, y1), (x0, Y1)), ((x1, y1), (x1, Y1))]
            if not scene.ground:
                segs += [((X0, y0), (x0, y0)), ((x1, y0), (X1, y0)),
                         ((x0, Y0), (x0, y0)), ((x1, Y0), (x1, y0))]
            pieces += [(1, occ.addLine(occ.addPoint(a[0], a[1], 0.0),
                                       occ.addPoint(b[0], b[1], 0.0))) for a, b in segs]
        _, out_map = occ.fragment(dom, pieces)
        occ.synchronize()
        # children of each input: out_map[len(dom) + i] belongs to pieces[i]
        n_dom = len(dom)
        n_in = len(inner_d)
        media_surf = [[tag for dim, tag in out_map[n_dom + n_in + i] if dim == 2]
                      for i in range(len(scene.media))]
        off = n_dom + n_in + len(scene.media)
        plate_curves, c = [], 0
        for lines in plate_lines:
            cur = []
            for _ in lines:
                cur += [tag for dim, tag in out_map[off + c] if dim == 1]
                c += 1
            plate_curves.append(cur)

        # mesh size fields: min over (air, media constants, plate / obstacle thresholds)
        for key in ("MeshSizeFromPoints", "MeshSizeExtendFromBoundary", "MeshSizeFromCurvature"):
            gmsh.option.setNumber(f"Mesh.{key}", 0)
        gmsh.option.setNumber("Mesh.MeshSizeMax", sizes.h)
        gmsh.option.setNumber("Mesh.Algorithm", 6)  # Frontal-Delaunay: well-shaped triangles
        fields = []
        mf = gmsh.model.mesh.field
        for surf, hm in zip(media_surf, sizes.h_media, strict=False):
            if hm < sizes.h and surf:
                f = mf.add("Constant")
                mf.setNumbers(f, "SurfacesList", surf)
                mf.setNumber(f, "VIn", hm)
                mf.setNumber(f, "VOut", 1e22)
                fields.append(f)

        def near(curves, hmin):
            d = mf.add("Distance")
            mf.setNumbers(d, "CurvesList", curves)
            mf.setNumber(d, "Sampling", 200)
            th = mf.add("Threshold")
            mf.setNumber(th, "InField", d)
            mf.setNumber(th, "SizeMin", hmin)
            mf.setNumber(th, "SizeMax", sizes.h)
            mf.setNumber(th, "DistMin", hmin)
            mf.setNumber(th, "DistMax", 2.0 * sizes.h)
            return th

        all_plates = [c for cur in plate_curves for c in cur]
        if all_plates and sizes.h_plate and sizes.h_plate < sizes.h:
            fields.append(near(all_plates, sizes.h_plate))
        if scene.obstacles and sizes.h_obstacle and sizes.h_obstacle < sizes.h:
            bnd = gmsh.model.getBoundary([(2, s) for s in gmsh.model.getEntities(2)
                                          for s in [s[1]]], combined=True, oriented=False)
            ob_curves = []
            for dim, tag in bnd:
                lo = gmsh.model.getBoundingBox(dim, abs(tag))
                inside = (lo[0] > X0 + 1e-9 and lo[3] < X1 - 1e-9 and lo[4] < Y1 - 1e-9
                          and (lo[1] > Y0 + 1e-9 or lo[4] > Y0 + 1e-9))
                if inside:
                    ob_curves.append(abs(tag))
            if ob_curves:
                fields.append(near(ob_curves, sizes.h_obstacle))
        if fields:
            fmin = mf.add("Min")
            mf.setNumbers(fmin, "FieldsList", fields)
            mf.setAsBackgroundMesh(fmin)
        gmsh.model.mesh.generate(2)

        tags, coords, _ = gmsh.model.mesh.getNodes()
        lookup = np.zeros(int(tags.max()) + 1, dtype=np.int64)
        lookup[tags.astype(np.int64)] = np.arange(tags.size)
        p = coords.reshape(-1, 3)[:, :2].T.copy()
        _, tri_nodes = gmsh.model.mesh.getElementsByType(2)
        t = lookup[tri_nodes.astype(np.int64)].reshape(-1, 3).T
        edges = []
        for cur in plate_curves:
            e = []
            for ctag in cur:
                _, _, ntags = gmsh.model.mesh.getElements(1, ctag)
                if ntags:
                    e.append(lookup[np.asarray(ntags[0], np.int64)].reshape(-1, 2))
            edges.append(np.vstack(e) if e else np.zeros((0, 2), np.int64))
    finally:
        gmsh.finalize()
    # drop nodes no triangle uses (geometry points of removed entities)
    used = np.unique(t)
    renum = -np.ones(p.shape[1], np.int64)
    renum[used] = np.arange(used.size)
    return p[:, used], renum[t], [renum[e] for e in edges]


def _boundary_vertices(t: IArray, n: int) -> NDArray[np.bool_]:
    e = np.sort(np.hstack([t[[0, 1]], t[[1, 2]], t[[2, 0]]]), axis=0)
    key = e[0] * n + e[1]
    uniq, cnt = np.unique(key, return_counts=True)
    b = uniq[cnt == 1]
    on = np.zeros(n, bool)
    on[b // n] = True
    on[b % n] = True
    return on


def split_cracks(p: NDArray[np.float64], t: IArray, plate_edges: list[IArray]
                 ) -> tuple[NDArray[np.float64], IArray, list[tuple[IArray, IArray]]]:
    """Duplicate the nodes of each plate so that the mesh is cut along it.

    Returns new points, triangles and, per plate, the paired edges (E, 2) of
    its two faces in the new numbering.  Raises ValueError if a plate has no
    interior node (mesh too coarse along it) or does not split its
    neighbourhood into exactly two sides.
    """
    p = p.copy()
    t = t.copy()
    pairs = []
    for k, E in enumerate(plate_edges):
        n = p.shape[1]
        onb = _boundary_vertices(t, n)
        nodes, deg = np.unique(E, return_counts=True)
        dup = nodes[(deg >= 2) | onb[nodes]]
        if dup.size == 0:
            raise ValueError(f"plate {k} has no interior mesh node: refine h_plate "
                             f"(it is {E.shape[0]} element edge(s) long)")
        isdup = np.zeros(n, bool)
        isdup[dup] = True
        elems = np.flatnonzero(isdup[t].any(axis=0))
        # adjacency of these elements through edges that are not plate edges
        te = t[:, elems]
        loc = np.hstack([te[[0, 1]], te[[1, 2]], te[[2, 0]]])
        key = np.sort(loc, axis=0)
        key = key[0] * n + key[1]
        Es = np.sort(E, axis=1)
        plate_key = np.unique(Es[:, 0] * n + Es[:, 1])
        owner = np.tile(np.arange(elems.size), 3)
        keep = ~np.isin(key, plate_key)
        key, owner = key[keep], owner[keep]
        order = np.argsort(key, kind="stable")
        key, owner = key[order], owner[order]
        same = np.flatnonzero(key[1:] == key[:-1])
        adj = sparse.coo_matrix((np.ones(same.size), (owner[same], owner[same + 1])),
                                shape=(elems.size, elems.size))
        ncomp, lab = connected_components(adj, directed=False)
        if ncomp != 2:
            raise ValueError(f"plate {k}: the mesh around it splits into {ncomp} parts, not 2 "
                             "(plates touching each other or an obstacle corner?)")
        new = -np.ones(n, np.int64)
        new[dup] = n + np.arange(dup.size)
        p = np.hstack([p, p[:, dup]])
        side = elems[lab == 1]
        ts = t[:, side]
        t[:, side] = np.where(isdup[ts], new[ts], ts)
        E1 = np.where(isdup[E], new[E], E)
        pairs.append((E.copy(), E1))
    return p, t, pairs


def _facet_index(mesh, edges: IArray) -> IArray:
    """Facet indices of mesh edges given as vertex pairs (E, 2)."""
    n = mesh.p.shape[1] if hasattr(mesh, "p") else mesh.doflocs.shape[1]
    f = np.sort(mesh.facets, axis=0)
    fk = f[0].astype(np.int64) * n + f[1]
    order = np.argsort(fk)
    e = np.sort(edges, axis=1)
    ek = e[:, 0].astype(np.int64) * n + e[:, 1]
    pos = np.searchsorted(fk[order], ek)
    idx = order[np.clip(pos, 0, order.size - 1)]
    if not np.array_equal(fk[idx], ek):
        raise RuntimeError("plate edge not found among the mesh facets")
    return idx


def _snap_to_circles(loc: NDArray[np.float64], nodes: IArray, circles: list[Circle]
                     ) -> NDArray[np.float64]:
    """Move the boundary ``nodes`` near a circle radially onto it (a copy of ``loc``)."""
    loc = loc.copy()
    for c in circles:
        d = loc[:, nodes] - np.asarray(c.centre)[:, None]
        r = np.linalg.norm(d, axis=0)
        on = np.abs(r - c.radius) < 0.05 * c.radius  # near the circle: a chord's inner node
        loc[:, nodes[on]] = np.asarray(c.centre)[:, None] + d[:, on] * (c.radius / r[on])
    return loc


def _curved_mesh(mesh, circles: list[Circle], geometry_order: int):
    """The isoparametric mesh of degree ``geometry_order`` (2..4) on ``mesh``'s triangles.

    Degree 2: the P2 mid-side nodes of boundary facets moved radially onto the circles.
    Degree 3, 4: every node of a triangle with an edge ``a b`` on a circle is moved by
    ``l_a l_b sum_j c_j ((l_b - l_a) / 2)^j`` (``l``: barycentric coordinates;
    ``t (1 - t) sum_j c_j (t - 1/2)^j``: the degree-p interpolant of the arc point at
    the angle ``theta_a + t (theta_b - theta_a)`` minus the chord point
    ``a + t (b - a)``): a polynomial of degree p, the edge's curve on the edge and zero
    on the two other edges.  Each term of degree m has an ``O(h^m)`` coefficient, so
    the map's derivatives of order m are ``O(h^m)``: the condition for the full order
    of isoparametric elements (Lenoir, SIAM J. Numer. Anal. 23, 1986).  (Extending
    the same edge curve by a higher-degree blend, or moving the edge nodes only, puts
    ``O(h^2)`` into the third and fourth derivatives and costs P4 an order: measured.)
    The degree-2 term equals the P2 mid-side displacement.
    """
    from skfem import Basis, MeshTri2

    if geometry_order == 2:
        m2 = MeshTri2.from_mesh(mesh)
        bf = m2.boundary_facets()
        loc = _snap_to_circles(m2.doflocs, m2.dofs.get_facet_dofs(bf).flatten(), circles)
        return MeshTri2(np.ascontiguousarray(loc), np.ascontiguousarray(m2.t), sort_t=False)
    cls, elem = (MeshTri3, ElementTriP3) if geometry_order == 3 else (MeshTri4, ElementTriP4)
    b = Basis(mesh, elem(), intorder=1)  # straight mesh: the nodes on straight triangles
    loc = np.asarray(b.doflocs).copy()
    ref = elem.doflocs  # (nb, 2) reference nodes
    lam = np.stack([1.0 - ref[:, 0] - ref[:, 1], ref[:, 0], ref[:, 1]], axis=1)  # (nb, 3)
    bf = mesh.boundary_facets()
    for c in circles:
        centre = np.asarray(c.centre, float)[:, None]
        ends = mesh.facets[:, bf]  # (2, nbf)
        r = np.linalg.norm(mesh.p[:, ends] - centre[:, :, None], axis=0)
        f = bf[np.all(np.abs(r - c.radius) < 1e-6 * c.radius, axis=0)]
        if f.size == 0:
            continue
        el = mesh.f2t[0, f]
        tv = mesh.t[:, el]  # (3, nf)
        ia = np.argmax(tv == mesh.facets[0, f], axis=0)
        ib = np.argmax(tv == mesh.facets[1, f], axis=0)
        la, lb = lam[:, ia].T, lam[:, ib].T  # (nf, nb)
        A, B = mesh.p[:, mesh.facets[0, f]], mesh.p[:, mesh.facets[1, f]]  # (2, nf)
        # arc minus chord at the edge nodes t_j = j / p (arc at uniform angle), divided
        # by t (1 - t): the nodal values of the polynomial q of degree p - 2
        tj = np.arange(1, geometry_order) / geometry_order
        ta = np.arctan2(A[1] - centre[1], A[0] - centre[0])
        dt = np.angle(np.exp(1j * (np.arctan2(B[1] - centre[1], B[0] - centre[0]) - ta)))
        th = ta[:, None] + tj[None] * dt[:, None]  # (nf, p - 1)
        chord = A[:, :, None] + tj * (B - A)[:, :, None]
        qj = (centre[:, :, None] + c.radius * np.stack([np.cos(th), np.sin(th)]) - chord
              ) / (tj * (1.0 - tj))
        # q as a polynomial in tau = t - 1/2, extended by tau -> (l_b - l_a) / 2: the
        # term tau^j becomes a polynomial of degree j + 2, and its coefficient is
        # O(h^(j+2)) (a Taylor coefficient about the edge's midpoint), so the map's
        # derivatives of order m are O(h^m); the displacement vanishes on the other edges
        V = np.vander(tj - 0.5, tj.size, increasing=True)  # (p - 1, p - 1)
        coef = np.einsum("ij,dfj->dfi", np.linalg.inv(V), qj)  # (2, nf, p - 1)
        tau = 0.5 * (lb - la)  # (nf, nb)
        powers = tau[None] ** np.arange(tj.size)[:, None, None]  # (p - 1, nf, nb)
        disp = (la * lb)[None] * np.einsum("dfj,jfn->dfn", coef, powers)
        dofs = b.element_dofs[:, el].T  # (nf, nb)
        for i in range(2):
            np.add.at(loc[i], dofs.ravel(), disp[i].ravel())
    return cls(np.ascontiguousarray(loc), np.ascontiguousarray(mesh.t), sort_t=False)


def build_mesh(scene: Scene, sizes: MeshSizes, pml_thickness: float, *, curved: bool = True,
               order: int = 2, geometry_order: int | None = None) -> SceneMesh:
    """Mesh ``scene`` with a PML (or ABC) frame of ``pml_thickness`` [m] around its box.

    ``curved``: where the scene has circles, an isoparametric mesh of degree
    ``geometry_order`` (default: ``order``; 1 for P1) whose boundary nodes lie
    on them (``MeshTri2``, :class:`MeshTri3`, :class:`MeshTri4`).  ``order``
    (the element degree) >= 3 sorts the triangles' vertex indices (module
    docstring).
    """
    t0 = time.perf_counter()
    g = (order if order >= 2 else 1) if geometry_order is None else int(geometry_order)
    if g not in GEOMETRY_ORDERS:
        raise ValueError(f"geometry_order = {geometry_order} is not one of {GEOMETRY_ORDERS}")
    p, t, plate_edges = _gmsh_triangles(scene, sizes, pml_thickness, pml_lines=order >= 3)
    p, t, pairs = split_cracks(p, t, plate_edges) if plate_edges else (p, t, [])
    if order >= 3:
        t = np.sort(t, axis=0)
    mesh = MeshTri1(np.ascontiguousarray(p), np.ascontiguousarray(t), sort_t=False)
    x0, x1, y0, y1 = scene.box
    pml = pml_thickness
    outer = (x0 - pml, x1 + pml, y0 if scene.ground else y0 - pml, y1 + pml)
    circles = [ob for ob in scene.obstacles if isinstance(ob, Circle)]
    is_curved = bool(curved and g >= 2 and circles)
    if is_curved:
        mesh = _curved_mesh(mesh, circles, g)
    centroid = mesh.p[:, mesh.t].mean(axis=1)
    inside = ((centroid[0] > x0) & (centroid[0] < x1) & (centroid[1] > y0) & (centroid[1] < y1))
    region = np.where(inside, REGION_AIR, REGION_PML).astype(np.int64)
    midx = scene.medium_index(centroid[0], centroid[1])
    region[inside & (midx >= 0)] = midx[inside & (midx >= 0)]

    plate_pairs = [(_facet_index(mesh, a), _facet_index(mesh, b)) for a, b in pairs]
    bfac = mesh.boundary_facets()
    mid = mesh.p[:, mesh.facets[:, bfac]].mean(axis=1)
    tol = 1e-9 * max(outer[1] - outer[0], outer[3] - outer[2])
    on_outer = ((np.abs(mid[0] - outer[0]) < tol) | (np.abs(mid[0] - outer[1]) < tol)
                | (np.abs(mid[1] - outer[3]) < tol))
    on_ground = np.abs(mid[1] - outer[2]) < tol
    if not scene.ground:
        on_outer |= on_ground
        on_ground[:] = False
    rigid = bfac[~on_outer & ~on_ground]
    return SceneMesh(scene=scene, mesh=mesh, region=region, outer=outer, pml_thickness=pml,
                     plate_pairs=plate_pairs, rigid_facets=rigid, outer_facets=bfac[on_outer],
                     curved=is_curved, geometry_order=g if is_curved else 1,
                     wall_time=time.perf_counter() - t0)
