"""Point location and evaluation of FEM fields at arbitrary points (stage five helper).

scikit-fem's ``probes`` needs an element finder, which ``MeshTri2`` lacks and
which falls back to testing every element; :func:`locate` finds the straight
triangle containing each point from the k nearest centroids (vectorised), and
:func:`probe_matrix` maps a DOF vector to values at the points, inverting the
isoparametric map where the mesh is curved.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy import sparse
from scipy.spatial import cKDTree

__all__ = ["locate", "probe_matrix"]


def locate(p: NDArray[np.float64], t: NDArray[np.int64], x: NDArray[np.float64],
           y: NDArray[np.float64], k: int = 8) -> NDArray[np.int64]:
    """Index of a triangle containing each point (-1 where none does)."""
    A = p[:, t[0]]
    T = np.stack([p[:, t[1]] - A, p[:, t[2]] - A], axis=-1)  # (2, nt, 2)
    T = np.moveaxis(T, 1, 0)  # (nt, 2, 2)
    inv = np.linalg.inv(T)
    tree = cKDTree(p[:, t].mean(axis=1).T)
    pts = np.stack([x, y], axis=1)
    out = -np.ones(len(pts), np.int64)
    todo = np.arange(len(pts))
    for kk in (k, 64):
        if todo.size == 0:
            break
        kk = min(kk, t.shape[1])
        _, cand = tree.query(pts[todo], kk)
        cand = cand.reshape(todo.size, kk)
        d = pts[todo][:, None, :] - A.T[cand]
        lam = np.einsum("nkij,nkj->nki", inv[cand], d)
        ok = (lam[..., 0] >= -1e-10) & (lam[..., 1] >= -1e-10) & (lam.sum(-1) <= 1 + 1e-10)
        hit = ok.any(axis=1)
        out[todo[hit]] = cand[hit, ok[hit].argmax(axis=1)]
        todo = todo[~hit]
    return out


def probe_matrix(system, x: NDArray[np.float64], y: NDArray[np.float64]
                 ) -> tuple[sparse.csr_matrix, NDArray[np.bool_]]:
    """Sparse (n_valid, ndof) evaluation matrix and the mask of points inside the domain.

    Points inside obstacles (by the exact geometry, not the mesh) are invalid.
    """
    sm = system.sm
    lin = sm.linear
    valid = ~sm.scene.in_obstacle(x, y)
    cells = -np.ones(x.size, np.int64)
    cells[valid] = locate(lin.p, lin.t, x[valid], y[valid])
    valid &= cells >= 0
    c = cells[valid]
    pts = np.stack([x[valid], y[valid]])
    basis = system.basis
    X = basis.mapping.invF(pts[:, :, None], tind=c)
    elem = basis.elem
    phis = np.array([elem.gbasis(basis.mapping, X, j, tind=c)[0] for j in range(basis.Nbfun)])
    phis = phis.reshape(basis.Nbfun, -1)
    rows = np.tile(np.arange(c.size), basis.Nbfun)
    cols = basis.element_dofs[:, c].ravel()
    P = sparse.coo_matrix((phis.ravel(), (rows, cols)), shape=(c.size, basis.N)).tocsr()
    return P, valid
