"""Vectorised bar and dihedral-hinge elements: value, gradient and Hessian.

Both elements are written for many elements at once (numpy, no Python loop over
elements).  Coordinates are an ``(n_nodes, 3)`` array [m].

Bar
    Length ``L = |x_j - x_i|`` of the bars ``(i, j)``.

Dihedral hinge
    Nodes ``(i, j, k, l)``: the hinge axis runs from ``j`` to ``k``, ``i`` and
    ``l`` are the wing nodes of the two triangles ``(i, j, k)`` and
    ``(j, k, l)``.  With ``a = x_i - x_j``, ``b = x_k - x_j``, ``c = x_k - x_l``,
    the normals ``m = a x b`` and ``n = b x c`` give the dihedral angle

        phi = atan2(((m x n) . b) / |b|, m . n)  mapped to [0, 2 pi),

    which is pi for a flat pair of triangles, runs continuously through pi and
    only wraps at 0 = 2 pi (the two triangles folded onto each other).  This is
    the convention of the bar-and-hinge literature (Liu & Paulino, "Nonlinear
    mechanics of non-rigid origami: an efficient computational approach",
    Proc. R. Soc. A 473 (2017) 20170348, Sec. 3).  The gradient w.r.t. the wing
    node is ``|b| m / |m|^2``.

    The Hessian is derived here in the three edge vectors (a, b, c), on which phi
    depends through a linear map of the 12 nodal coordinates: with
    ``g_a = |b| m/|m|^2``, ``g_c = |b| n/|n|^2``, ``A = a.b/|b|^2``, ``B = c.b/|b|^2``

        d phi/da = g_a,   d phi/dc = g_c,   d phi/db = -(A g_a + B g_c),

    and, with ``P(v) = (I - 2 v v^T/|v|^2)/|v|^2`` and ``[v]x`` the cross-product
    matrix,

        d g_a/da = -|b| P(m) [b]x,     d g_a/db = m b^T/(|m|^2 |b|) + |b| P(m) [a]x,
        d g_c/dc =  |b| P(n) [b]x,     d g_c/db = n b^T/(|n|^2 |b|) - |b| P(n) [c]x,
        d^2 phi/db^2 = -(g_a dA/db^T + A dg_a/db + g_c dB/db^T + B dg_c/db).

    The nodal Hessian is ``T^T H_abc T`` with the constant 9 x 12 map T.  The
    tests check all of this against central finite differences.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["bar_lengths", "dihedral_angles", "wrap_to_pi"]

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]

# (a, b, c) = T (x_i, x_j, x_k, x_l): a = x_i - x_j, b = x_k - x_j, c = x_k - x_l
_T4 = np.array([[1.0, -1.0, 0.0, 0.0],
                [0.0, -1.0, 1.0, 0.0],
                [0.0, 0.0, 1.0, -1.0]])
_T = np.kron(_T4, np.eye(3))  # (9, 12)


def wrap_to_pi(angle: Array) -> Array:
    """Map angles [rad] into (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(angle), 2.0 * np.pi)


def _cross_matrix(v: Array) -> Array:
    """[v]x for each row of ``v`` (shape (n, 3)) -> (n, 3, 3), with [v]x w = v x w."""
    z = np.zeros(v.shape[0])
    return np.stack([np.stack([z, -v[:, 2], v[:, 1]], -1),
                     np.stack([v[:, 2], z, -v[:, 0]], -1),
                     np.stack([-v[:, 1], v[:, 0], z], -1)], axis=1)


def _rank_projector(v: Array) -> Array:
    """P(v) = (I - 2 v v^T / |v|^2) / |v|^2, the derivative of v/|v|^2; (n, 3, 3)."""
    vv = np.einsum("ni,ni->n", v, v)
    outer = np.einsum("ni,nj->nij", v, v)
    return (np.eye(3)[None] - 2.0 * outer / vv[:, None, None]) / vv[:, None, None]


def bar_lengths(x: Array, bars: IntArray, order: int = 0
                ) -> tuple[Array] | tuple[Array, Array] | tuple[Array, Array, Array]:
    """Lengths of bars and their derivatives.

    Parameters
    ----------
    x : (n_nodes, 3) nodal coordinates [m].
    bars : (n_bars, 2) node indices.
    order : 0 (lengths), 1 (+ gradients) or 2 (+ Hessians).

    Returns
    -------
    L : (n_bars,) [m]; grad : (n_bars, 6) dL/d(x_i, x_j) [-];
    hess : (n_bars, 6, 6) [1/m].
    """
    d = x[bars[:, 1]] - x[bars[:, 0]]
    L = np.linalg.norm(d, axis=1)
    if order == 0:
        return (L,)
    if np.any(L <= 0.0):
        raise ValueError("bar_lengths: a bar has zero length (coincident nodes)")
    e = d / L[:, None]
    grad = np.concatenate([-e, e], axis=1)
    if order == 1:
        return L, grad
    h = (np.eye(3)[None] - np.einsum("ni,nj->nij", e, e)) / L[:, None, None]
    hess = np.concatenate([np.concatenate([h, -h], axis=2),
                           np.concatenate([-h, h], axis=2)], axis=1)
    return L, grad, hess


def dihedral_angles(x: Array, hinges: IntArray, order: int = 0
                    ) -> tuple[Array] | tuple[Array, Array] | tuple[Array, Array, Array]:
    """Dihedral angles of hinges ``(i, j, k, l)`` in [0, 2 pi) and derivatives.

    Parameters
    ----------
    x : (n_nodes, 3) nodal coordinates [m].
    hinges : (n_hinges, 4) node indices; axis j -> k, wings i and l.
    order : 0 (angles), 1 (+ gradients) or 2 (+ Hessians).

    Returns
    -------
    phi : (n_hinges,) [rad], pi when flat; grad : (n_hinges, 12) [1/m] w.r.t.
    (x_i, x_j, x_k, x_l); hess : (n_hinges, 12, 12) [1/m^2].

    Raises ValueError where a wing node lies on the hinge axis (the angle is
    undefined there).

    >>> x = np.array([[0.5, 1, 0], [0, 0, 0], [1, 0, 0], [0.5, -1, 0]], float)
    >>> float(dihedral_angles(x, np.array([[0, 1, 2, 3]]))[0][0] / np.pi)
    1.0
    """
    xi, xj, xk, xl = (x[hinges[:, q]] for q in range(4))
    a = xi - xj
    b = xk - xj
    c = xk - xl
    m = np.cross(a, b)
    n = np.cross(b, c)
    mm = np.einsum("ni,ni->n", m, m)
    nn = np.einsum("ni,ni->n", n, n)
    bb = np.einsum("ni,ni->n", b, b)
    lb = np.sqrt(bb)
    if np.any(mm <= 1e-30 * bb**2) or np.any(nn <= 1e-30 * bb**2):
        raise ValueError("dihedral_angles: a wing node lies on its hinge axis "
                         "(degenerate triangle)")
    sin_part = np.einsum("ni,ni->n", np.cross(m, n), b) / lb
    cos_part = np.einsum("ni,ni->n", m, n)
    phi = np.mod(np.arctan2(sin_part, cos_part), 2.0 * np.pi)
    if order == 0:
        return (phi,)
    ga = (lb / mm)[:, None] * m
    gc = (lb / nn)[:, None] * n
    A = np.einsum("ni,ni->n", a, b) / bb
    B = np.einsum("ni,ni->n", c, b) / bb
    gb = -(A[:, None] * ga + B[:, None] * gc)
    g_abc = np.concatenate([ga, gb, gc], axis=1)  # (nh, 9)
    grad = g_abc @ _T
    if order == 1:
        return phi, grad
    Pm = _rank_projector(m)
    Pn = _rank_projector(n)
    Xa, Xb, Xc = _cross_matrix(a), _cross_matrix(b), _cross_matrix(c)
    lbv = lb[:, None, None]
    Haa = -lbv * (Pm @ Xb)
    Hab = (np.einsum("ni,nj->nij", m, b) / (mm * lb)[:, None, None] + lbv * (Pm @ Xa))
    Hcc = lbv * (Pn @ Xb)
    Hcb = (np.einsum("ni,nj->nij", n, b) / (nn * lb)[:, None, None] - lbv * (Pn @ Xc))
    dA = a / bb[:, None] - 2.0 * (A / bb)[:, None] * b
    dB = c / bb[:, None] - 2.0 * (B / bb)[:, None] * b
    Hbb = -(np.einsum("ni,nj->nij", ga, dA) + A[:, None, None] * Hab
            + np.einsum("ni,nj->nij", gc, dB) + B[:, None, None] * Hcb)
    # d(g_b)/da = -(A dg_a/da + g_a dA/da^T), dA/da = b/|b|^2 ; likewise for c
    Hba = -(A[:, None, None] * Haa + np.einsum("ni,nj->nij", ga, b / bb[:, None]))
    Hbc = -(B[:, None, None] * Hcc + np.einsum("ni,nj->nij", gc, b / bb[:, None]))
    Z = np.zeros_like(Haa)
    H = np.concatenate([
        np.concatenate([Haa, Hab, Z], axis=2),
        np.concatenate([Hba, Hbb, Hbc], axis=2),
        np.concatenate([Z, Hcb, Hcc], axis=2),
    ], axis=1)
    H = 0.5 * (H + np.swapaxes(H, 1, 2))  # exact symmetry (equal up to rounding)
    hess = np.einsum("ap,nab,bq->npq", _T, H, _T, optimize=True)
    return phi, grad, hess
