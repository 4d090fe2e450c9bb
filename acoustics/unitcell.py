"""Unit-cell homogenisation of a perforated plate lattice (low-frequency limit).

The effective density across a lattice of rigid plates (spacing ``d``,
thickness ``t``) follows from a potential-flow cell problem: ``lap phi = 0`` in
the air of one period, ``phi = 0`` and ``1`` on the faces ``z = -d/2`` and
``z = +d/2``, sound-hard plate and lateral walls.  The flux ``Q`` through the
cell of cross-section ``A`` gives ``rho_perp / rho0 = A / (d Q)`` and the
plate's inertance (as a length) ``ell = A / Q - (d - t)``, to compare with the
end-correction formulas of :mod:`acoustics.design`.

By the antisymmetry about the plate's mid-plane only the upper half is meshed
(``phi = 1/2`` in the opening at ``z = 0``, ``phi = 1`` at ``z = d/2``), and
``Q = 2 int |grad phi|^2`` (the flux equals the Dirichlet energy for a unit
potential drop).  Two cells:

* ``"hole"``: a circular hole of diameter ``s`` on a square lattice of pitch
  ``p``, approximated by the axisymmetric cell of equal area (radius
  ``p / sqrt(pi)``; the "circular cell" of Fok's and Ingard's formulas);
  integrals carry the weight ``2 pi r``;
* ``"slit"``: a 2-D slit of width ``s`` at pitch ``p`` (exact 2-D geometry,
  half a period by symmetry).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from origami_core.validation import check_range

__all__ = ["CellResult", "plate_cell"]


@dataclass(frozen=True)
class CellResult:
    """Result of one cell problem (lengths in m)."""

    kind: str
    ell: float  # inertance M / rho0 of the plate [m]
    rho_perp: float  # effective density across the plates / rho0
    porosity: float
    n_dof: int
    wall_time: float


def _half_cell_mesh(width: float, height: float, opening: float, t_half: float, h: float,
                    h_edge: float):
    import gmsh
    from skfem import MeshTri1

    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        occ = gmsh.model.occ
        cell = occ.addRectangle(0.0, 0.0, 0.0, width, height)
        if t_half > 0:
            plate = occ.addRectangle(opening, 0.0, 0.0, width - opening, t_half)
            occ.cut([(2, cell)], [(2, plate)])
        else:  # zero thickness: split the bottom edge at the opening's edge
            pt = occ.addPoint(opening, 0.0, 0.0)
            occ.fragment([(2, cell)], [(0, pt)])
        occ.synchronize()
        edge = occ.addPoint(opening, t_half, 0.0)
        occ.synchronize()
        mf = gmsh.model.mesh.field
        dist = mf.add("Distance")
        mf.setNumbers(dist, "PointsList", [edge])
        th = mf.add("Threshold")
        mf.setNumber(th, "InField", dist)
        mf.setNumber(th, "SizeMin", h_edge)
        mf.setNumber(th, "SizeMax", h)
        mf.setNumber(th, "DistMin", h_edge)
        mf.setNumber(th, "DistMax", max(20 * h_edge, 2 * t_half + 4 * opening))
        mf.setAsBackgroundMesh(th)
        for key in ("MeshSizeFromPoints", "MeshSizeExtendFromBoundary", "MeshSizeFromCurvature"):
            gmsh.option.setNumber(f"Mesh.{key}", 0)
        gmsh.option.setNumber("Mesh.MeshSizeMax", h)
        gmsh.model.mesh.generate(2)
        tags, coords, _ = gmsh.model.mesh.getNodes()
        lookup = np.zeros(int(tags.max()) + 1, np.int64)
        lookup[tags.astype(np.int64)] = np.arange(tags.size)
        _, tri = gmsh.model.mesh.getElementsByType(2)
    finally:
        gmsh.finalize()
    p = coords.reshape(-1, 3)[:, :2].T
    t = lookup[tri.astype(np.int64)].reshape(-1, 3).T
    used = np.unique(t)
    ren = -np.ones(p.shape[1], np.int64)
    ren[used] = np.arange(used.size)
    return MeshTri1(np.ascontiguousarray(p[:, used]), np.ascontiguousarray(ren[t]))


def plate_cell(kind: str, d: float, t: float, s: float, pitch: float, *,
               resolution: float = 1.0) -> CellResult:
    """Solve the cell problem of plates at spacing ``d`` with thickness ``t``,
    openings of size ``s`` (hole diameter or slit width) at ``pitch`` [m].

    ``resolution`` scales the mesh density (1: about 0.1 % on ``ell``).
    """
    from skfem import Basis, BilinearForm, ElementTriP2, condense, solve
    from skfem.helpers import dot, grad

    if kind not in ("hole", "slit"):
        raise ValueError(f"kind = {kind!r} is not one of 'hole', 'slit'")
    check_range("d", d, 0.0, lo_open=True, unit="m")
    check_range("t", t, 0.0, d, hi_open=True, unit="m")
    check_range("s", s, 0.0, pitch, lo_open=True, hi_open=True, unit="m")
    check_range("resolution", resolution, 0.0, lo_open=True)
    t0 = time.perf_counter()
    if kind == "hole":
        width, opening = pitch / np.sqrt(np.pi), s / 2
        porosity = np.pi * s**2 / (4 * pitch**2)
        area = np.pi * width**2
    else:
        width, opening = pitch / 2, s / 2
        porosity = s / pitch
        area = width
    h = min(d / 2, width) / (8 * resolution)
    mesh = _half_cell_mesh(width, d / 2, opening, t / 2, h, opening / (25 * resolution))
    basis = Basis(mesh, ElementTriP2(), intorder=5)

    @BilinearForm
    def lap(u, v, w):
        weight = 2 * np.pi * w.x[0] if kind == "hole" else 1.0
        return dot(grad(u), grad(v)) * weight

    K = lap.assemble(basis)
    eps = 1e-9 * d
    top = basis.get_dofs(lambda x: x[1] > d / 2 - eps).all()
    hole = basis.get_dofs(lambda x: (x[1] < eps) & (x[0] < opening + eps)).all()
    x = np.zeros(basis.N)
    x[top] = 1.0
    x[hole] = 0.5
    D = np.unique(np.concatenate([top, hole]))
    phi = solve(*condense(K, x=x, D=D))
    Q = 2.0 * float(phi @ (K @ phi))
    ell = area / Q - (d - t)
    return CellResult(kind, float(ell), float(area / (d * Q)), float(porosity), int(basis.N),
                      time.perf_counter() - t0)
