"""Bar-and-hinge model: total potential energy, internal force, sparse tangent stiffness.

Eq. StrainEnergy of Tu & Filipov::

    Pi = sum_n K_F,n/2 (phi_n - phi_n^0)^2 + sum_m K_B,m/2 (phi_m - phi_m^0)^2
         + sum_q K_S,q/2 (L_q - L_q^0)^2 - f^T u

(the paper writes ``+ f^T u`` with f the load on the structure; we use the
usual sign so that the equilibrium is ``grad U = f``).  The hinge deviation is
taken modulo 2 pi, ``wrap(phi - phi0)`` in (-pi, pi], so the energy is smooth
wherever a hinge stays less than half a turn from its rest angle, including the
passage of phi through pi and through 0 = 2 pi.

Assembly is vectorised: element Hessians (n_el, m, m) are scattered into a CSR
matrix through an index map computed once per set of free DOFs
(:class:`SparseAssembler`), so each Newton iteration costs one element
evaluation, one ``np.bincount`` and one factorisation.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from .elements import bar_lengths, dihedral_angles, wrap_to_pi

__all__ = ["BarHingeModel", "SparseAssembler", "HINGE_FOLD", "HINGE_BEND", "HINGE_LINK"]

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]

HINGE_FOLD = 0  # folding hinge on a sheet crease
HINGE_BEND = 1  # bending hinge inside a panel (sheet or link)
HINGE_LINK = 2  # folding hinge between a link and a sheet panel


class SparseAssembler:
    """Scatter element matrices into the free-DOF block of a global CSR matrix.

    Parameters
    ----------
    elem_dofs : list of (n_el, m) global DOF indices of each element group.
    free : (n_dof,) bool mask of free DOFs.
    """

    def __init__(self, elem_dofs: list[IntArray], free: NDArray[np.bool_]) -> None:
        n_dof = free.size
        index = np.full(n_dof, -1, dtype=np.int64)
        index[free] = np.arange(int(free.sum()))
        self.n_free = int(free.sum())
        rows, cols = [], []
        for dofs in elem_dofs:
            fi = index[dofs]
            m = dofs.shape[1]
            rows.append(np.repeat(fi, m, axis=1).ravel())
            cols.append(np.tile(fi, (1, m)).ravel())
        r = np.concatenate(rows)
        c = np.concatenate(cols)
        self.keep = (r >= 0) & (c >= 0)
        key = r[self.keep] * self.n_free + c[self.keep]
        uniq, self.inverse = np.unique(key, return_inverse=True)
        self.nnz = uniq.size
        urow = uniq // self.n_free
        self.indices = (uniq % self.n_free).astype(np.int32)
        self.indptr = np.searchsorted(urow, np.arange(self.n_free + 1)).astype(np.int32)

    def matrix(self, blocks: list[Array]) -> sp.csr_matrix:
        """CSR matrix (n_free, n_free) from element matrices in the order of ``elem_dofs``."""
        vals = np.concatenate([b.reshape(-1) for b in blocks])[self.keep]
        data = np.bincount(self.inverse, weights=vals, minlength=self.nnz)
        return sp.csr_matrix((data, self.indices, self.indptr), shape=(self.n_free,) * 2)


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
        return self.X0.shape[0]

    @property
    def n_dof(self) -> int:
        return 3 * self.X0.shape[0]

    def with_hinge_stiffness(self, k_hinge: Array) -> BarHingeModel:
        """A copy with other hinge stiffnesses (same geometry and rest state)."""
        return replace(self, k_hinge=np.asarray(k_hinge, dtype=float), L0=self.L0,
                       phi0=self.phi0)

    def assembler(self, free: NDArray[np.bool_]) -> SparseAssembler:
        key = np.packbits(free).tobytes()
        if key not in self._assemblers:
            self._assemblers[key] = SparseAssembler([self._bar_dofs, self._hinge_dofs], free)
        return self._assemblers[key]

    # ---------------------------------------------------------------- physics
    def energy(self, x: Array) -> float:
        """Strain energy [J] at coordinates ``x`` (n_nodes, 3)."""
        L = bar_lengths(x, self.bars)[0]
        phi = dihedral_angles(x, self.hinges)[0]
        dphi = wrap_to_pi(phi - self.phi0)
        return float(0.5 * np.sum(self.k_bar * (L - self.L0) ** 2)
                     + 0.5 * np.sum(self.k_hinge * dphi**2))

    def internal_force(self, x: Array) -> Array:
        """grad U [N], flat (n_dof,)."""
        L, gL = bar_lengths(x, self.bars, 1)
        phi, gp = dihedral_angles(x, self.hinges, 1)
        fb = (self.k_bar * (L - self.L0))[:, None] * gL
        fh = (self.k_hinge * wrap_to_pi(phi - self.phi0))[:, None] * gp
        return (np.bincount(self._bar_dofs.ravel(), fb.ravel(), self.n_dof)
                + np.bincount(self._hinge_dofs.ravel(), fh.ravel(), self.n_dof))

    def force_and_tangent(self, x: Array, free: NDArray[np.bool_], geometric: bool = True
                          ) -> tuple[Array, sp.csr_matrix]:
        """Internal force (n_dof,) and tangent stiffness on the free DOFs (CSR) [N/m].

        ``geometric=False`` drops the stress (geometric) terms: the material
        stiffness ``sum k g g^T``, which is the full tangent at a stress-free state.
        """
        L, gL, hL = bar_lengths(x, self.bars, 2)
        phi, gp, hp = dihedral_angles(x, self.hinges, 2)
        sb = self.k_bar * (L - self.L0)
        sh = self.k_hinge * wrap_to_pi(phi - self.phi0)
        f = (np.bincount(self._bar_dofs.ravel(), (sb[:, None] * gL).ravel(), self.n_dof)
             + np.bincount(self._hinge_dofs.ravel(), (sh[:, None] * gp).ravel(), self.n_dof))
        Kb = self.k_bar[:, None, None] * np.einsum("ni,nj->nij", gL, gL)
        Kh = self.k_hinge[:, None, None] * np.einsum("ni,nj->nij", gp, gp)
        if geometric:
            Kb = Kb + sb[:, None, None] * hL
            Kh = Kh + sh[:, None, None] * hp
        return f, self.assembler(free).matrix([Kb, Kh])

    def stiffness(self, free: NDArray[np.bool_]) -> sp.csr_matrix:
        """Linear stiffness at the stress-free reference state X0 (free DOFs) [N/m]."""
        return self.force_and_tangent(self.X0, free, geometric=False)[1]
