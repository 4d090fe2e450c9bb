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

    The nodal Hessian follows from the chain rule through the constant map
    ``(a, b, c) = T (x_i, x_j, x_k, x_l)`` (e.g. ``H_jk = -(H_ab + H_bb + H_bc)``); the
    wing-wing block (i, l) is zero.  Every ``P(v)[w]x`` above has w orthogonal to v, so
    ``[w]x = (v s^T - s v^T)/|v|^2`` with ``s = v x w`` and ``P(v)[w]x =
    -(v s^T + s v^T)/|v|^4``: the Hessian is a sum of outer products of the edge
    vectors, which is what :func:`dihedral_blocks` evaluates (nine 3 x 3 node blocks,
    no 12 x 12 matrix products).  The tests check all of this against central finite
    differences.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["bar_lengths", "dihedral_angles", "dihedral_blocks", "hinge_spring_tangent", "HingeWork",
           "HingeGeometry", "wrap_to_pi", "HINGE_BLOCKS", "TANGENT_BLOCKS"]

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]


def wrap_to_pi(angle: Array) -> Array:
    """Map angles [rad] into (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(angle), 2.0 * np.pi)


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
    phi, grad, blocks = _dihedral(np.ascontiguousarray(np.asarray(x, float).T), hinges, order)
    if order == 0:
        return (phi,)
    grad = grad.T
    if order == 1:
        return phi, grad
    hess = np.zeros((phi.size, 4, 3, 4, 3))
    for (p, q), blk in zip(HINGE_BLOCKS, np.moveaxis(blocks, -1, 0).swapaxes(0, 1), strict=True):
        hess[:, p, :, q, :] = blk
        if p != q:
            hess[:, q, :, p, :] = np.swapaxes(blk, 1, 2)
    hess = hess.reshape(-1, 12, 12)
    hess = 0.5 * (hess + np.swapaxes(hess, 1, 2))  # exact symmetry (equal up to rounding)
    return phi, grad, hess


def dihedral_blocks(xT: Array, hinges: IntArray) -> tuple[Array, Array, Array]:
    """Angles, gradients and the nine non-zero Hessian node blocks of hinges.

    Component-major ("structure of arrays") layout, so that every operation runs
    over the hinges as the contiguous last axis.

    Parameters
    ----------
    xT : (3, n_nodes) nodal coordinates [m] (the transpose of ``x``).
    hinges : (n_hinges, 4) node indices.

    Returns
    -------
    phi : (n_hinges,) [rad]; grad : (12, n_hinges) [1/m];
    blocks : (9, 3, 3, n_hinges) [1/m^2], block ``(p, q)`` of :data:`HINGE_BLOCKS`
        is ``d^2 phi / dx_p dx_q^T`` for nodes p, q in 0..3 = (i, j, k, l).
    """
    return _dihedral(xT, hinges, 2)


# node blocks (p, q), p <= q, of the hinge Hessian that can be non-zero (the wing-wing
# block (i, l) vanishes: phi is a sum of a function of (a, b) and one of (b, c))
HINGE_BLOCKS = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (1, 3), (2, 2), (2, 3), (3, 3))
# the tangent of a hinge spring also has the wing-wing block (material part only)
TANGENT_BLOCKS = (*HINGE_BLOCKS, (0, 3))
_TP = np.array([p for p, _ in TANGENT_BLOCKS])
_TQ = np.array([q for _, q in TANGENT_BLOCKS])


def _cross(u: Array, v: Array, out: Array | None = None) -> Array:
    """Cross products of (3, ...) arrays (components on axis 0)."""
    if out is None:
        out = np.empty(np.broadcast_shapes(u.shape, v.shape))
    np.subtract(u[1] * v[2], u[2] * v[1], out=out[0])
    np.subtract(u[2] * v[0], u[0] * v[2], out=out[1])
    np.subtract(u[0] * v[1], u[1] * v[0], out=out[2])
    return out


def _o(u: Array, v: Array) -> Array:
    """Outer products (3, 3, n) of (3, n) arrays."""
    return u[:, None] * v[None]


def hinge_spring_tangent(xT: Array, hinges: IntArray, k: Array, phi0: Array,
                         geometric: bool = True, work: HingeWork | None = None,
                         hT: IntArray | None = None) -> tuple[Array, Array, Array, Array]:
    """Rotational springs ``k/2 wrap(phi - phi0)^2``: moment, force and tangent blocks.

    Component-major layout as :func:`dihedral_blocks`.  Returns ``phi`` (n,) [rad],
    ``grad`` (12, n) [1/m], the moments ``s = k wrap(phi - phi0)`` (n,) [N m] and the
    ten tangent node blocks (10, 3, 3, n) [N/m]: ``k g_p g_q^T + s H_pq`` for the
    nine :data:`HINGE_BLOCKS` and, last, the wing-wing block ``k g_i g_l^T``.

    With ``geometric`` the blocks are 17 outer products of per-hinge vectors combined
    by a constant matrix (``_TERM_MAP``, one BLAS matrix product; see
    :func:`_tangent_vectors`).  ``work`` (a :class:`HingeWork` for n hinges) holds the
    buffers, reused between calls: the returned blocks then live in ``work`` and are
    overwritten by the next call with the same ``work``.  ``hT``: ``hinges.T`` as a
    contiguous array, if the caller keeps one.
    """
    geo = HingeGeometry(xT, hinges, hT)
    phi, grad = geo.angle(), geo.gradient()
    s = k * wrap_to_pi(phi - phi0)
    if not geometric:  # material part only: the ten outer products of the node gradients
        g = (np.sqrt(k) * grad).reshape(4, 3, -1)
        return phi, grad, s, g[_TP][:, :, None] * g[_TQ][:, None, :]
    if work is None:
        work = HingeWork(phi.size)
    vec, O = work.vec, work.outer
    _tangent_vectors(geo, k, s, vec)
    t = 0
    for side, group, where in _GROUPS:  # the outer products, four broadcasts
        g = vec[group]
        if where == "left":
            np.multiply(vec[side][None, :, None], g[:, None, :], out=O[t:t + g.shape[0]])
        else:
            np.multiply(g[:, :, None], vec[side][None, None], out=O[t:t + g.shape[0]])
        t += g.shape[0]
    np.matmul(_TERM_MAP, O.reshape(_N_TERMS, -1), out=work.blocks.reshape(10, -1))
    return phi, grad, s, work.blocks


class HingeWork:
    """Reusable buffers of :func:`hinge_spring_tangent` for ``n`` hinges (2.3 kB per hinge).

    ``blocks``: an optional (10, 3, 3, n) C-contiguous array for the tangent blocks (e.g. a
    view of a larger buffer).  Reusing buffers avoids allocating large temporaries per
    call, which on Linux costs fresh pages (about 1 ms per call for 1,160 hinges).
    """

    def __init__(self, n: int, blocks: Array | None = None) -> None:
        self.n = n
        self.vec = np.empty((15, 3, n))
        self.outer = np.empty((_N_TERMS, 3, 3, n))
        if blocks is None:
            blocks = np.empty((10, 3, 3, n))
        if blocks.shape != (10, 3, 3, n) or not blocks.flags.c_contiguous:
            raise ValueError(f"blocks must be a C-contiguous (10, 3, 3, {n}) array")
        self.blocks = blocks


# The hinge spring tangent in the edge vectors (a, b, c): K_ee' = k g_e g_e'^T + s H_ee'
# (g_a, g_b, g_c and H from the module docstring; H_ac = 0).  Every term is an outer
# product with m or n on one side (g_a || m, g_c || n, g_b = -(A g_a + B g_c)):
#   K_aa = m Xaa^T + U m^T                 K_ab = m Xab^T - V m^T     K_ac = m Xac^T
#   K_bb = m Y1^T + n Y2^T + A V m^T - B Z n^T
#   K_cb = n Xcb^T + Z n^T                 K_cc = n Xcc^T - W n^T
# with U = s|b|/|m|^4 (m x b), V = s|b|/|m|^4 (m x a), W = s|b|/|n|^4 (n x b),
# Z = s|b|/|n|^4 (n x c), km = k|b|/|m|^2, kn = k|b|/|n|^2, sm = s/(|m|^2 |b|),
# sn = s/(|n|^2 |b|), dA = s (a - 2 A b)/|b|^2, dB = s (c - 2 B b)/|b|^2:
#   Xaa = U + km g_a, Xab = km g_b + sm b - V, Xac = km g_c, Xcc = kn g_c - W,
#   Xcb = kn g_b + sn b + Z, Y1 = -A km g_b - |b|/|m|^2 dA - A sm b + A V,
#   Y2 = -B kn g_b - |b|/|n|^2 dB - B sn b - B Z.
# The node blocks follow from (a, b, c) = (x_i - x_j, x_k - x_j, x_k - x_l):
#   ii = aa, ij = -(aa + ab), ik = ab + ac, jj = aa + ab + ba + bb,
#   jk = -(ab + ac + bb + bc), jl = ac + bc, kk = bb + bc + cb + cc, kl = -(bc + cc),
#   ll = cc, il = -ac      (ba = ab^T, bc = cb^T).
# vector slots of _tangent_vectors, ordered so that the vectors paired with m and n form
# contiguous (overlapping) ranges: m (x) [Xaa, Xac, Y1, Xab, V], n (x) [Y2, Xcc, Xcb, Z],
# [Xab, V, U, AV] (x) m, [Xcb, Z, BZ, W] (x) n
_M, _N, _XAA, _XAC, _Y1, _XAB, _V, _U, _AV, _Y2, _XCC, _XCB, _Z, _BZ, _W = range(15)
_GROUPS = ((_M, slice(_XAA, _V + 1), "left"), (_N, slice(_Y2, _Z + 1), "left"),
           (_M, slice(_XAB, _AV + 1), "right"), (_N, slice(_XCB, _W + 1), "right"))
_EDGE = ("aa", "ab", "ba", "ac", "bb", "bc", "cb", "cc")
_NODE_OF_EDGE = np.array([  # node block (TANGENT_BLOCKS order) <- edge blocks (_EDGE order)
    [1, 0, 0, 0, 0, 0, 0, 0],     # ii
    [-1, -1, 0, 0, 0, 0, 0, 0],   # ij
    [0, 1, 0, 1, 0, 0, 0, 0],     # ik
    [1, 1, 1, 0, 1, 0, 0, 0],     # jj
    [0, -1, 0, -1, -1, -1, 0, 0],  # jk
    [0, 0, 0, 1, 0, 1, 0, 0],     # jl
    [0, 0, 0, 0, 1, 1, 1, 1],     # kk
    [0, 0, 0, 0, 0, -1, 0, -1],   # kl
    [0, 0, 0, 0, 0, 0, 0, 1],     # ll
    [0, 0, 0, -1, 0, 0, 0, 0]], dtype=float)  # il
_TERMS = (  # (edge block, sign) of the outer products in the order of _GROUPS
    ("aa", 1), ("ac", 1), ("bb", 1), ("ab", 1), ("ba", -1),   # m Xaa^T, m Xac^T, m Y1^T, ...
    ("bb", 1), ("cc", 1), ("cb", 1), ("bc", 1),               # n Y2^T, n Xcc^T, n Xcb^T, n Z^T
    ("ba", 1), ("ab", -1), ("aa", 1), ("bb", 1),              # Xab m^T, V m^T, U m^T, AV m^T
    ("bc", 1), ("cb", 1), ("bb", -1), ("cc", -1))             # Xcb n^T, Z n^T, BZ n^T, W n^T
_N_TERMS = len(_TERMS)
_TERM_MAP = np.ascontiguousarray(np.stack(
    [_NODE_OF_EDGE[:, _EDGE.index(e)] * sign for e, sign in _TERMS], axis=1))


def _tangent_vectors(geo: HingeGeometry, k: Array, s: Array, out: Array) -> None:
    """The 15 per-hinge vectors (15, 3, n) of the tangent's outer products (slots above).

    Pairs of the same form (m- and n-side) are computed as stacked (3, 2, n) arrays.
    """
    v = out.transpose(1, 0, 2)  # (3, 15, n) view, component first
    b, AB, G = geo.b, np.stack([geo.A, geo.B]), geo.G
    r = geo.lb / geo.sq  # (|b|/|m|^2, |b|/|n|^2)
    kr = k * r  # (km, kn)
    ss = s / (geo.sq * geo.lb)  # (sm, sn)
    q = s * r / geo.sq  # s|b|/|m|^4, s|b|/|n|^4
    gb = -(geo.A * geo.ga + geo.B * geo.gc)
    v[:, _M:_N + 1] = geo.MN
    # U, V, W, Z = q (m x b, m x a, n x b, n x c)
    UVWZ = _cross(geo.MN[:, [0, 0, 1, 1]], geo.D[:, [1, 0, 1, 2]])
    UVWZ *= q[[0, 0, 1, 1]]
    v[:, [_U, _V, _W, _Z]] = UVWZ
    # Xaa = U + km g_a, Xcc = kn g_c - W
    v[:, [_XAA, _XCC]] = kr * G
    out[_XAA] += out[_U]
    out[_XCC] -= out[_W]
    # Xab = km g_b + sm b - V, Xcb = kn g_b + sn b + Z
    v[:, [_XAB, _XCB]] = kr * gb[:, None] + ss * b[:, None]
    out[_XAB] -= out[_V]
    out[_XCB] += out[_Z]
    np.multiply(geo.A, out[_V], out=out[_AV])
    np.multiply(geo.B, out[_Z], out=out[_BZ])
    np.multiply(kr[0], geo.gc, out=out[_XAC])
    # Y1 = A V - A km g_b - |b|/|m|^2 dA - A sm b,  Y2 = -B kn g_b - |b|/|n|^2 dB - B sn b - B Z
    dAB = (geo.D[:, 0::2] - (2.0 * AB) * b[:, None]) * (r * (s / geo.bb))
    Y = (-(AB * kr)) * gb[:, None]
    Y -= dAB
    Y -= (AB * ss) * b[:, None]
    v[:, [_Y1, _Y2]] = Y
    out[_Y1] += out[_AV]
    out[_Y2] -= out[_BZ]


class HingeGeometry:
    """The geometry of a batch of dihedral hinges at given coordinates, shared by the
    angle, its gradient and its Hessian (the module docstring's notation).

    Stacked component-major arrays (the component on axis 0, the hinges on the last):
    ``D`` (3, 3, n) = edges (a, b, c) [m], ``MN`` (3, 2, n) = normals (m, n) [m^2],
    ``sq`` (2, n) = (|m|^2, |n|^2) [m^4], ``bb`` = |b|^2 [m^2], ``lb`` = |b| [m];
    ``a``, ``b``, ``c``, ``m``, ``n``, ``mm``, ``nn`` are views.  :meth:`gradient` adds
    ``G`` = (g_a, g_c) (3, 2, n) [1/m] and ``A``, ``B`` = a.b/|b|^2, c.b/|b|^2 [-].
    ``xT``: (3, n_nodes) coordinates [m]; ``hT``: the hinges as a contiguous (4, n)
    array (optional, saves a transpose).
    """

    def __init__(self, xT: Array, hinges: IntArray, hT: IntArray | None = None) -> None:
        if hT is None:
            hT = np.ascontiguousarray(np.asarray(hinges).T)
        X = xT[:, hT]  # (3, 4, n): x_i, x_j, x_k, x_l
        self.D = D = np.empty((3, 3, hT.shape[1]))
        np.subtract(X[:, 0], X[:, 1], out=D[:, 0])
        np.subtract(X[:, 2], X[:, 1], out=D[:, 1])
        np.subtract(X[:, 2], X[:, 3], out=D[:, 2])
        self.a, self.b, self.c = D[:, 0], D[:, 1], D[:, 2]
        self.MN = MN = _cross(D[:, 0:2], D[:, 1:3])  # (a x b, b x c)
        self.m, self.n = MN[:, 0], MN[:, 1]
        self.sq = sq = np.einsum("ijk,ijk->jk", MN, MN)
        self.mm, self.nn = sq
        self.bb = bb = np.einsum("ij,ij->j", self.b, self.b)
        self.lb = np.sqrt(bb)
        if (sq <= 1e-30 * bb**2).any():
            raise ValueError("dihedral_angles: a wing node lies on its hinge axis "
                             "(degenerate triangle)")

    def angle(self) -> Array:
        """Dihedral angles phi (n,) [rad] in [0, 2 pi)."""
        # ((m x n) . b)/|b| = |b| (m . c), since m x n = (m . c) b
        sin = self.lb * np.einsum("ij,ij->j", self.m, self.c)
        return np.mod(np.arctan2(sin, np.einsum("ij,ij->j", self.m, self.n)), 2.0 * np.pi)

    def gradient(self) -> Array:
        """d phi / d(x_i, x_j, x_k, x_l) (12, n): g_a, (A - 1) g_a + B g_c,
        -A g_a + (1 - B) g_c, -g_c."""
        self.G = G = self.MN * (self.lb / self.sq)  # (g_a, g_c)
        self.ga, self.gc = ga, gc = G[:, 0], G[:, 1]
        AB = np.einsum("ijk,ik->jk", self.D[:, 0::2], self.b) / self.bb
        self.A, self.B = A, B = AB
        grad = np.empty((4, 3, ga.shape[1]))
        grad[0] = ga
        np.negative(gc, out=grad[3])
        np.multiply(A - 1.0, ga, out=grad[1])
        grad[1] += B * gc
        np.multiply(1.0 - B, gc, out=grad[2])
        grad[2] -= A * ga
        return grad.reshape(12, -1)

    def hessian(self, scale: Array | None = None, out: Array | None = None) -> Array:
        """Hessian node blocks (9, 3, 3, n), times ``scale`` and added to ``out`` if given."""
        return _hessian_blocks(self.a, self.b, self.c, self.m, self.n, self.mm, self.nn,
                               self.bb, self.lb, self.ga, self.gc, self.A, self.B, scale, out)


def _dihedral(xT: Array, hinges: IntArray, order: int):
    """phi, grad and Hessian blocks (None beyond ``order``) of a batch of hinges."""
    geo = HingeGeometry(xT, hinges)
    phi = geo.angle()
    if order == 0:
        return phi, None, None
    grad = geo.gradient()
    return phi, grad, (geo.hessian() if order == 2 else None)


def _hessian_blocks(a, b, c, m, n, mm, nn, bb, lb, ga, gc, A, B, scale=None,
                    out: Array | None = None) -> Array:
    """The nine node blocks (9, 3, 3, n_h) of the dihedral Hessian (order HINGE_BLOCKS).

    Closed forms (module docstring) with the cross-product matrices written as
    outer products: for v orthogonal to m, ``[v]x = (m w^T - w m^T)/|m|^2``,
    ``w = m x v``, so ``P(m)[v]x = -(m w^T + w m^T)/|m|^4``.  With ``scale`` (n_h,)
    the blocks are multiplied by it (on the vectors, before the outer products) and
    with ``out`` (9, 3, 3, n_h) they are added to it.
    """
    s = 1.0 if scale is None else scale
    u_b = _cross(m, b)
    u_a = _cross(m, a)
    w_b = _cross(n, b)
    w_c = _cross(n, c)
    mm2 = s * lb / mm**2
    nn2 = s * lb / nn**2
    Haa = _o(m, mm2 * u_b)
    Haa += np.swapaxes(Haa, 0, 1)
    Hab = _o(m, mm2 * u_a)
    Hab = _o(m, b * (s / (mm * lb))) - Hab - np.swapaxes(Hab, 0, 1)
    Hcc = _o(n, nn2 * w_b)
    Hcc = -(Hcc + np.swapaxes(Hcc, 0, 1))
    Hcb = _o(n, nn2 * w_c)
    Hcb = _o(n, b * (s / (nn * lb))) + Hcb + np.swapaxes(Hcb, 0, 1)
    dA = (a - 2.0 * A * b) * (s / bb)
    dB = (c - 2.0 * B * b) * (s / bb)
    Hbb = _o(ga, dA)
    Hbb += _o(gc, dB)
    Hbb += A * Hab
    Hbb += B * Hcb
    Hbb *= -1.0
    Hbc = np.swapaxes(Hcb, 0, 1)
    HabT = np.swapaxes(Hab, 0, 1)
    blocks = (Haa,                          # (i, i)
              -(Haa + Hab),                 # (i, j)
              Hab,                          # (i, k)
              Haa + Hab + HabT + Hbb,       # (j, j)
              -(Hab + Hbb + Hbc),           # (j, k)
              Hbc,                          # (j, l)
              Hbb + Hbc + Hcb + Hcc,        # (k, k)
              -(Hbc + Hcc),                 # (k, l)
              Hcc)                          # (l, l)
    if out is None:
        return np.stack(blocks)
    for q, blk in enumerate(blocks):
        out[q] += blk
    return out
