"""Bar-and-hinge model: total potential energy, internal force, sparse tangent stiffness.

Eq. StrainEnergy of Tu & Filipov::

    Pi = sum_n K_F,n/2 (phi_n - phi_n^0)^2 + sum_m K_B,m/2 (phi_m - phi_m^0)^2
         + sum_q K_S,q/2 (L_q - L_q^0)^2 - f^T u

(the paper writes ``+ f^T u`` with f the load on the structure; we use the
usual sign so that the equilibrium is ``grad U = f``).  The hinge deviation is
taken modulo 2 pi, ``wrap(phi - phi0)`` in (-pi, pi], so the energy is smooth
wherever a hinge stays less than half a turn from its rest angle, including the
passage of phi through pi and through 0 = 2 pi.

Assembly is vectorised and pattern-based: the symmetric tangent is stored as its
upper triangle on a sparsity pattern computed once per set of free DOFs
(:class:`SparseAssembler`).  Element matrices are produced as 3 x 3 node blocks
(bars: one block ``h``, placed as ``[[h, -h], [-h, h]]``; hinges: the ten blocks
of :func:`~origami_core.mechanics.elements.hinge_spring_tangent`) in one flat buffer
kept on the model, and a precomputed CSR matrix (``SparseAssembler.scatter``) sends
every block entry to its position in the upper-triangle data array, so each Newton
iteration costs one element evaluation and one sparse matrix-vector product (another
gathers the nodal forces); no COO/CSR conversion.  :mod:`.linalg` maps that data to
the layout of the factorisation it uses (dense, banded or sparse LU).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from types import SimpleNamespace

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ..threads import blas_threads
from .elements import (
    TANGENT_BLOCKS,
    HingeGeometry,
    HingeWork,
    bar_lengths,
    dihedral_angles,
    hinge_spring_tangent,
    wrap_to_pi,
)

__all__ = ["BarHingeModel", "SparseAssembler", "HINGE_FOLD", "HINGE_BEND", "HINGE_LINK",
           "HINGE_TIE"]

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]

HINGE_FOLD = 0  # folding hinge on a sheet crease
HINGE_BEND = 1  # bending hinge inside a panel (sheet or link)
HINGE_LINK = 2  # folding hinge between a link and a sheet panel
HINGE_TIE = 3  # stiff hinge tying a link node to its panel out of plane (link_panel_mesh "tied")

class SparseAssembler:
    """Upper-triangle sparsity pattern of the free-DOF tangent and its scatter maps.

    Parameters
    ----------
    bars : (n_bars, 2) and hinges : (n_hinges, 4) node indices.
    free : (n_dof,) bool mask of free DOFs.

    Attributes
    ----------
    n_free, nnz : size of the free block and number of stored upper entries.
    rows, cols : (nnz,) free-DOF indices of the stored entries (rows <= cols),
        sorted by (row, col).
    bar_index, hinge_index : flat maps from the entries of the bar blocks
        (3, 3, 3, n_bars) and hinge blocks (10, 3, 3, n_hinges) to 0..nnz-1, or to
        the dummy slot ``nnz`` (fixed DOFs, lower entries of diagonal blocks).
    scatter : (nnz, 90 n_hinges + 9 n_bars) CSR matrix from the flat element buffer
        [hinge blocks, bar blocks h (3, 3, n_bars)] to the data (:meth:`data_flat`).
    """

    def __init__(self, bars: IntArray, hinges: IntArray, free: NDArray[np.bool_]) -> None:
        n_dof = free.size
        index = np.full(n_dof, -1, dtype=np.int64)
        index[free] = np.arange(int(free.sum()))
        self.free = free.copy()
        self.n_free = n = int(free.sum())
        r3 = np.arange(3)

        def block_dofs(nodes: IntArray, pairs: tuple[tuple[int, int], ...]):
            p = np.array([pq[0] for pq in pairs])
            q = np.array([pq[1] for pq in pairs])
            R = index[3 * nodes[:, p, None, None] + r3[None, None, :, None]]
            C = index[3 * nodes[:, q, None, None] + r3[None, None, None, :]]
            R, C = np.broadcast_arrays(R, C)
            lower = (p == q)[None, :, None, None] & (r3[:, None] > r3[None, :])[None, None]
            drop = (R < 0) | (C < 0) | lower
            # element-last layout (block, 3, 3, element), as the model produces the blocks
            lo, hi, drop = (np.moveaxis(v, 0, -1) for v in (np.minimum(R, C), np.maximum(R, C),
                                                             drop))
            return lo, hi, drop

        rb, cb, db = block_dofs(bars, ((0, 0), (1, 1), (0, 1)))
        rh, ch, dh = block_dofs(hinges, TANGENT_BLOCKS)
        kb = (rb * n + cb).ravel()
        kh = (rh * n + ch).ravel()
        keep_b, keep_h = ~db.ravel(), ~dh.ravel()
        uniq, inv = np.unique(np.concatenate([kb[keep_b], kh[keep_h]]), return_inverse=True)
        self.nnz = uniq.size
        self.rows = uniq // max(n, 1)
        self.cols = uniq % max(n, 1)
        self.bar_index = np.full(kb.size, self.nnz, dtype=np.int64)
        self.bar_index[keep_b] = inv[: int(keep_b.sum())]
        self.hinge_index = np.full(kh.size, self.nnz, dtype=np.int64)
        self.hinge_index[keep_h] = inv[int(keep_b.sum()):]
        self._csc = None
        # one CSR map from the flat element buffer [hinge blocks (10, 3, 3, n_h), bar
        # blocks h (3, 3, n_b)] to the data: a bar's h goes to its blocks (0,0), (1,1)
        # with +1 and (0,1) with -1
        nbe = 9 * bars.shape[0]
        nhe = kh.size
        col_b = np.tile(np.arange(nbe), 3) + nhe
        val_b = np.repeat([1.0, 1.0, -1.0], nbe)
        rows = np.concatenate([self.hinge_index, self.bar_index])
        cols = np.concatenate([np.arange(nhe), col_b])
        vals = np.concatenate([np.ones(nhe), val_b])
        keep = rows < self.nnz
        self.scatter = sp.csr_matrix((vals[keep], (rows[keep], cols[keep])),
                                     shape=(self.nnz, nhe + nbe))
        self.scatter.sum_duplicates()

    def data(self, bar_blocks: Array, hinge_blocks: Array) -> Array:
        """Upper-triangle values (nnz,) from bar (3, 3, 3, n_b) and hinge (10, 3, 3, n_h) blocks."""
        m = self.nnz + 1
        out = np.bincount(self.hinge_index, hinge_blocks.reshape(-1), m).astype(float, copy=False)
        out += np.bincount(self.bar_index, bar_blocks.reshape(-1), m)
        return out[: self.nnz]

    def data_flat(self, flat: Array) -> Array:
        """Upper-triangle values (nnz,) from the flat element buffer (see ``scatter``)."""
        return self.scatter @ flat

    def csc(self, data: Array) -> sp.csc_matrix:
        """The full symmetric matrix (n_free, n_free) as CSC from upper-triangle ``data``."""
        if self._csc is None:
            off = self.rows != self.cols
            r = np.concatenate([self.rows, self.cols[off]])
            c = np.concatenate([self.cols, self.rows[off]])
            src = np.concatenate([np.arange(self.nnz), np.flatnonzero(off)])
            order = np.lexsort((r, c))
            indptr = np.searchsorted(c[order], np.arange(self.n_free + 1))
            self._csc = (src[order], r[order].astype(np.int32), indptr.astype(np.int32))
        src, indices, indptr = self._csc
        return sp.csc_matrix((data[src], indices, indptr), shape=(self.n_free,) * 2)


@dataclass
class BarHingeModel:
    """A bar-and-hinge model: nodes, bars with axial stiffness, hinges with rotational stiffness.

    Attributes
    ----------
    X0 : (n_nodes, 3) reference (stress-free) coordinates [m].
    bars : (n_bars, 2) node indices; ``k_bar`` [N/m]; ``L0`` rest lengths [m].
    hinges : (n_hinges, 4) nodes (wing, axis start, axis end, wing); ``k_hinge``
        [N m/rad]; ``phi0`` rest angles [rad]; ``hinge_kind`` (HINGE_*).
    """

    X0: Array
    bars: IntArray
    k_bar: Array
    hinges: IntArray
    k_hinge: Array
    hinge_kind: IntArray
    L0: Array = field(default=None)  # type: ignore[assignment]
    phi0: Array = field(default=None)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        self.X0 = np.asarray(self.X0, dtype=float)
        self.bars = np.asarray(self.bars, dtype=np.int64).reshape(-1, 2)
        self.hinges = np.asarray(self.hinges, dtype=np.int64).reshape(-1, 4)
        self.k_bar = np.asarray(self.k_bar, dtype=float)
        self.k_hinge = np.asarray(self.k_hinge, dtype=float)
        self.hinge_kind = np.asarray(self.hinge_kind, dtype=np.int64)
        if np.any(~np.isfinite(self.k_bar)) or np.any(self.k_bar < 0):
            raise ValueError("k_bar must be finite and >= 0")
        if np.any(~np.isfinite(self.k_hinge)) or np.any(self.k_hinge < 0):
            raise ValueError("k_hinge must be finite and >= 0")
        if self.L0 is None:
            self.L0 = bar_lengths(self.X0, self.bars)[0]
        if self.phi0 is None:
            self.phi0 = dihedral_angles(self.X0, self.hinges)[0]
        self._bar_dofs = (3 * self.bars[:, :, None] + np.arange(3)).reshape(-1, 6)
        self._hinge_dofs = (3 * self.hinges[:, :, None] + np.arange(3)).reshape(-1, 12)
        self._assemblers: dict[bytes, SparseAssembler] = {}

    # ---------------------------------------------------------------- sizes
    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return self.X0.shape[0]

    @property
    def n_dof(self) -> int:
        """Number of degrees of freedom (3 per node)."""
        return 3 * self.X0.shape[0]

    def with_hinge_stiffness(self, k_hinge: Array) -> BarHingeModel:
        """A copy with other hinge stiffnesses (same geometry and rest state)."""
        return replace(self, k_hinge=np.asarray(k_hinge, dtype=float), L0=self.L0,
                       phi0=self.phi0)

    def assembler(self, free: NDArray[np.bool_]) -> SparseAssembler:
        """The sparsity pattern and scatter maps of the free-DOF set ``free`` (cached)."""
        key = np.packbits(free).tobytes()
        if key not in self._assemblers:
            self._assemblers[key] = SparseAssembler(self.bars, self.hinges, free)
        return self._assemblers[key]

    # ---------------------------------------------------------------- physics
    def energy(self, x: Array) -> float:
        """Strain energy [J] at coordinates ``x`` (n_nodes, 3)."""
        L = bar_lengths(x, self.bars)[0]
        phi = dihedral_angles(x, self.hinges)[0]
        dphi = wrap_to_pi(phi - self.phi0)
        # Eq. StrainEnergy: sum K_F,B/2 (phi - phi0)^2 + sum K_S/2 (L - L0)^2 (no load term)
        return float(0.5 * np.sum(self.k_bar * (L - self.L0) ** 2)
                     + 0.5 * np.sum(self.k_hinge * dphi**2))

    def internal_force(self, x: Array) -> Array:
        """grad U [N], flat (n_dof,)."""
        L, gL = bar_lengths(x, self.bars, 1)
        phi, gp = dihedral_angles(x, self.hinges, 1)
        # Eq. StrainEnergy, gradient: K_S (L - L0) dL/dx + K (phi - phi0) dphi/dx
        fb = (self.k_bar * (L - self.L0))[:, None] * gL
        fh = (self.k_hinge * wrap_to_pi(phi - self.phi0))[:, None] * gp
        return (np.bincount(self._bar_dofs.ravel(), fb.ravel(), self.n_dof)
                + np.bincount(self._hinge_dofs.ravel(), fh.ravel(), self.n_dof))

    def force_and_tangent(self, x: Array, free: NDArray[np.bool_], geometric: bool = True
                          ) -> tuple[Array, sp.csc_matrix]:
        """Internal force (n_dof,) and tangent stiffness on the free DOFs (CSC) [N/m].

        ``geometric=False`` drops the stress (geometric) terms: the material
        stiffness ``sum k g g^T``, which is the full tangent at a stress-free state.
        """
        f, data, asm = self.force_and_tangent_data(x, free, geometric)
        return f, asm.csc(data)

    def force_and_tangent_data(self, x: Array, free: NDArray[np.bool_], geometric: bool = True
                               ) -> tuple[Array, Array, SparseAssembler]:
        """Internal force (n_dof,) and the tangent's upper-triangle data on the free DOFs.

        The data is on the pattern of ``self.assembler(free)``: the fast path of the
        solvers (no sparse-matrix object is built).  All element arrays are
        component-major, with the elements along the contiguous last axis, in buffers
        kept on the model and reused by every call (the returned arrays are fresh), so
        one model must not be assembled from two threads at once.
        """
        asm = self.assembler(free)
        w = self._workspace()
        nh = self.hinges.shape[0]
        xT = np.ascontiguousarray(x.T)
        e, L, sb = self._bars(xT)
        # Eq. StrainEnergy, Hessian: hinges k g g^T + s H, bars k e e^T + (s / L)(I - e e^T)
        with blas_threads(1):  # the hinge tangent's matrix product: one thread
            phi, gp, sh, hinge_blocks = hinge_spring_tangent(
                xT, self.hinges, self.k_hinge, self.phi0, geometric, work=w.hinge, hT=w.hT)
        if not geometric:
            w.tangent[: 90 * nh] = hinge_blocks.ravel()
        f = self._assemble_force(w, sh, gp, sb, e)
        # bar block h = k e e^T + (s / L)(I - e e^T), placed as [[h, -h], [-h, h]] by the
        # assembler's scatter map
        h = w.tangent[90 * nh:].reshape(3, 3, -1)
        if geometric:
            sl = sb / L
            np.multiply(e[:, None] * e[None], self.k_bar - sl, out=h)
            h[[0, 1, 2], [0, 1, 2]] += sl
        else:
            np.multiply(e[:, None] * e[None], self.k_bar, out=h)
        return f, asm.data_flat(w.tangent), asm

    def force(self, x: Array) -> Array:
        """Internal force grad U [N], flat (n_dof,), on the fast path of
        :meth:`force_and_tangent_data` (no tangent; ``internal_force`` is the
        element-function route of the same quantity)."""
        xT = np.ascontiguousarray(x.T)
        e, _, sb = self._bars(xT)
        w = self._workspace()
        geo = HingeGeometry(xT, self.hinges, w.hT)
        phi = geo.angle()
        gp = geo.gradient()
        # Eq. StrainEnergy, gradient (as internal_force)
        sh = self.k_hinge * wrap_to_pi(phi - self.phi0)
        return self._assemble_force(w, sh, gp, sb, e)

    def _bars(self, xT: Array) -> tuple[Array, Array, Array]:
        """Unit vectors (3, n_b), lengths [m] and axial forces [N] of the bars."""
        d = xT[:, self.bars[:, 1]] - xT[:, self.bars[:, 0]]
        L = np.sqrt(np.einsum("ij,ij->j", d, d))
        if np.any(L <= 0.0):
            raise ValueError("bar_lengths: a bar has zero length (coincident nodes)")
        return d / L, L, self.k_bar * (L - self.L0)

    def _assemble_force(self, w: SimpleNamespace, sh: Array, gp: Array, sb: Array,
                        e: Array) -> Array:
        """Nodal forces from hinge moments x gradients and bar forces along e (one
        sparse gather)."""
        nh = self.hinges.shape[0]
        np.multiply(sh, gp, out=w.force[: 12 * nh].reshape(12, nh))
        np.multiply(sb, e, out=w.force[12 * nh:].reshape(3, -1))
        return self._force_map @ w.force

    def _workspace(self) -> SimpleNamespace:
        """Buffers reused by every assembly of this model (no large temporaries per call)."""
        w = getattr(self, "_work", None)
        if w is None:
            nh, nb = self.hinges.shape[0], self.bars.shape[0]
            tangent = np.empty(90 * nh + 9 * nb)
            hinge = HingeWork(nh, blocks=tangent[: 90 * nh].reshape(10, 3, 3, nh))
            w = self._work = SimpleNamespace(tangent=tangent, hinge=hinge,
                                             force=np.empty(12 * nh + 3 * nb),
                                             hT=np.ascontiguousarray(self.hinges.T))
        return w

    @property
    def _force_map(self) -> sp.csr_matrix:
        """(n_dof, 12 n_h + 3 n_b) map of [moment x gradient (12, n_h), bar force s e
        (3, n_b)] to nodal forces (-s e on a bar's first node, +s e on its second)."""
        G = getattr(self, "_fmap", None)
        if G is None:
            nh, nb = self.hinges.shape[0], self.bars.shape[0]
            rows = np.concatenate([self._hinge_dofs.T.ravel(),
                                   (3 * self.bars[:, 0] + np.arange(3)[:, None]).ravel(),
                                   (3 * self.bars[:, 1] + np.arange(3)[:, None]).ravel()])
            cols = np.concatenate([np.arange(12 * nh), 12 * nh + np.tile(np.arange(3 * nb), 2)])
            vals = np.concatenate([np.ones(12 * nh), -np.ones(3 * nb), np.ones(3 * nb)])
            G = self._fmap = sp.csr_matrix((vals, (rows, cols)),
                                           shape=(self.n_dof, 12 * nh + 3 * nb))
        return G

    def geometric_stiffness(self, x: Array, free: NDArray[np.bool_], s_bar: Array,
                            s_hinge: Array) -> sp.csc_matrix:
        """Stress (geometric) stiffness ``sum s_bar d2L + sum s_hinge d2phi`` at ``x`` [N/m].

        ``s_bar`` [N] and ``s_hinge`` [N m] are given element forces (e.g. of a
        linear pre-buckling solution), not those of ``x``: the K_sigma of a linear
        buckling analysis.
        """
        asm = self.assembler(free)
        xT = np.ascontiguousarray(x.T)
        d = xT[:, self.bars[:, 1]] - xT[:, self.bars[:, 0]]
        L = np.sqrt(np.sum(d * d, axis=0))
        e = d / L
        sl = np.asarray(s_bar, float) / L
        bar_blocks = np.empty((3, 3, 3, L.size))
        np.multiply(-sl, e[:, None] * e[None], out=bar_blocks[0])
        bar_blocks[0, [0, 1, 2], [0, 1, 2]] += sl
        bar_blocks[1] = bar_blocks[0]
        np.negative(bar_blocks[0], out=bar_blocks[2])
        _, _, _, hb = hinge_spring_tangent(xT, self.hinges, np.zeros(len(self.hinges)),
                                           self.phi0, geometric=False)
        geo = HingeGeometry(xT, self.hinges)
        geo.gradient()
        geo.hessian(scale=np.asarray(s_hinge, float), out=hb[:9])
        return asm.csc(asm.data(bar_blocks, hb))

    def element_rates(self, x: Array, u: Array) -> tuple[Array, Array]:
        """First-order changes (dL, dphi) of bar lengths [m] and hinge angles [rad] for
        nodal displacements ``u`` (n_nodes, 3) at ``x``."""
        _, gL = bar_lengths(x, self.bars, 1)
        _, gp = dihedral_angles(x, self.hinges, 1)
        u = np.asarray(u, float).reshape(-1)
        return (np.einsum("ni,ni->n", gL, u[self._bar_dofs]),
                np.einsum("ni,ni->n", gp, u[self._hinge_dofs]))

    def stiffness(self, free: NDArray[np.bool_]) -> sp.csc_matrix:
        """Linear stiffness at the stress-free reference state X0 (free DOFs) [N/m]."""
        return self.force_and_tangent(self.X0, free, geometric=False)[1]
