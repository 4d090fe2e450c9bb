"""Frequency sweeps on one assembled system: matrices once, few factorisations, shared subspace.

:class:`~acoustics.solve.HelmholtzSystem` assembles ``A(k) = sum_p g_p(k) C_p``
from frequency-independent matrices (``C_0 = K + J``, ``C_2 = -M``, ``C_1 = -i B``
for the absorbing boundary with ``g_p = k^p``; the PML stretch does not depend on
the frequency; plates with a panel resonance add unit jump matrices with their
scalar coefficient ``g(k)``, :class:`~acoustics.plates.JumpCoefficient`).
:class:`MatrixFamily` puts the ``C_p`` on one sparsity pattern, permuted once
by the fill-reducing ordering SuperLU picks at the first factorisation, so a
new frequency costs one vector operation to form ``A(k)`` and a numeric
factorisation without a new ordering.  The backgrounds of every frequency and
incidence are sampled in one vectorised pass
(:meth:`~acoustics.solve.HelmholtzSystem.sample_backgrounds`).

Two solvers (``method``):

* ``"direct"``: factorise at every frequency, all right-hand sides (incidence
  angles) with one factorisation.
* ``"recycled"``: factorise at a few *anchor* frequencies
  (:func:`anchor_indices`); every other system is solved by a Galerkin
  projection onto one subspace shared by all frequencies and right-hand
  sides, seeded with the anchors' solutions and grown by the residuals
  preconditioned with the nearest anchor's LU (a block, multi-frequency form
  of anchor-preconditioned GMRES with Krylov-subspace recycling; cf. Parks, de
  Sturler et al., "Recycling Krylov subspaces for sequences of linear
  systems", SIAM J. Sci. Comput. 28, 1651 (2006)).  Each round: one small
  dense Galerkin solve per frequency for all its open right-hand sides, the
  true relative residual ``||b - A(k) u|| / ||b||`` of every open system (one
  product with the basis, one sparse product per frequency); a system stops
  when it is at most ``rtol``.  The residuals left open are grouped by their
  nearest anchor, scaled to relative size and compressed (singular directions
  below ``compress * rtol`` dropped: the dropped part of any system's relative
  residual is smaller than that), and each anchor's LU solves its block at once; ``iterations``
  counts the rounds a system was expanded in.  When convergence stalls the
  worst remaining frequency is factorised and joins the anchors; past
  ``max_rounds`` (or ``max_basis`` vectors) every remaining frequency is
  factorised, so every answer is certified.  The basis keeps ``V`` only (its
  Galerkin blocks ``V^H C_p V`` are updated per block; see :class:`_Basis`).

``"auto"`` takes ``"recycled"`` for at least eight frequencies and at most
three right-hand sides per frequency on one thread (one with ``workers`` > 1),
``"direct"`` otherwise.  The shared subspace needs about two vectors per
(frequency, angle) system that is not an anchor's (238 for 21 frequencies x 7
angles), and their dense work (about ten passes over an ``n x m`` basis each)
outgrows a factorisation per frequency beyond three or four angles; with two
threads the direct method factorises two frequencies at a time while the
projection stays serial (``benchmarks/results/acoustics.md``).
"""

from __future__ import annotations

import queue
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy import sparse
from scipy.linalg.blas import zgemm
from scipy.sparse.linalg import splu

from origami_core.threads import single_threaded_blas
from origami_core.validation import check_range

from .fields import Field
from .plates import JumpCoefficient, term_coefficient
from .solve import HelmholtzSystem, SolverOptions

__all__ = ["SweepResult", "MatrixFamily", "sweep", "anchor_indices", "METHODS"]

CArray = NDArray[np.complex128]
METHODS = ("auto", "direct", "recycled")


@dataclass
class SweepResult:
    """``observe @ u`` per (frequency, right-hand side) and the solver statistics.

    ``residual``: true relative residual ``||b - A(k) u|| / ||b||`` of every
    system; ``iterations``: preconditioner applications (0 where the system
    was solved with its own factorisation); ``anchors``: indices of the
    factorised wavenumbers.  Times [s]: ``rhs_time`` (sampling the
    backgrounds, building the loads), ``factor_time``, ``solve_time`` (LU
    triangular solves; both summed over the threads when ``workers`` > 1),
    ``projection_time`` (Galerkin systems, basis growth, residuals).
    """

    ks: NDArray[np.float64]
    values: CArray  # (n_k, n_rhs, n_obs)
    residual: NDArray[np.float64]  # (n_k, n_rhs)
    iterations: NDArray[np.int64]  # (n_k, n_rhs)
    anchors: NDArray[np.int64]
    method: str
    rtol: float
    basis_size: int
    wall_time: float
    rhs_time: float
    factor_time: float
    solve_time: float
    projection_time: float
    stats: dict = field(default_factory=dict)

    @property
    def n_factorisations(self) -> int:
        return int(self.anchors.size)


class _Factor:
    """LU of ``A(k)`` in the family's ordering; :meth:`solve` works in the original one."""

    def __init__(self, lu, perm: NDArray[np.int64] | None, iperm: NDArray[np.int64] | None):
        self.lu, self.perm, self.iperm = lu, perm, iperm

    @property
    def nbytes(self) -> int:
        """Memory of the L and U factors [bytes] (SuperLU's stored entries: complex values,
        int32 indices; ``lu.L`` / ``lu.U`` would copy them)."""
        return int(self.lu.nnz * 20)

    def solve(self, b: CArray) -> CArray:
        if self.perm is None:
            return self.lu.solve(b)
        return self.lu.solve(b[self.perm])[self.iperm]


class MatrixFamily:
    """``A(k) = sum_p g_p(k) C_p`` on one sparsity pattern, with one fill-reducing ordering.

    ``terms`` (:meth:`~acoustics.solve.HelmholtzSystem.matrix_terms`): integer keys
    ``p`` have ``g_p = k^p``, :class:`~acoustics.plates.JumpCoefficient` keys (plates
    with a panel resonance) ``g_p = p(k)``; every consumer of the terms (this
    class, the recycled method's Galerkin blocks) combines them with
    :func:`~acoustics.plates.term_coefficient`, so each ``A(k)`` is exact.

    The first :meth:`factorise` orders ``A(k)`` with ``opts.permc_spec``
    (symmetric mode, diagonal threshold pivoting: see
    :class:`~acoustics.solve.SolverOptions`); its column permutation is then
    applied once to the pattern, and later factorisations run SuperLU with the
    natural ordering on the permuted matrix (same fill, no ordering cost).
    """

    def __init__(self, terms: dict[int | JumpCoefficient, sparse.spmatrix],
                 opts: SolverOptions):
        mats = {p: sparse.csr_matrix(c) for p, c in terms.items()}
        for c in mats.values():
            c.sum_duplicates()
            c.sort_indices()
        pattern = sum(abs(c) for c in mats.values()).tocsr()  # union (no cancellation)
        pattern.sort_indices()
        self.n = pattern.shape[0]
        self.opts = opts
        self.indptr, self.indices = pattern.indptr, pattern.indices
        rows = np.repeat(np.arange(self.n), np.diff(pattern.indptr))
        keys = rows.astype(np.int64) * self.n + pattern.indices
        self.data = {}
        for p, c in mats.items():  # each term's values on the common pattern
            cr = np.repeat(np.arange(self.n), np.diff(c.indptr)).astype(np.int64)
            pos = np.searchsorted(keys, cr * self.n + c.indices)
            d = np.zeros(keys.size, complex)
            d[pos] = c.data
            self.data[p] = d
        self.terms = mats
        self.perm = self.iperm = None
        self._pdata = self._pindptr = self._pindices = None

    def _combine(self, data: dict[int | JumpCoefficient, CArray], k: float) -> CArray:
        return sum(term_coefficient(p, k) * d for p, d in data.items())

    def matrix(self, k: float) -> sparse.csr_matrix:
        """``A(k)`` (CSR, original ordering)."""
        return sparse.csr_matrix((self._combine(self.data, k), self.indices, self.indptr),
                                 shape=(self.n, self.n))

    def factorise(self, k: float) -> _Factor:
        o = self.opts
        kw = dict(diag_pivot_thresh=o.diag_pivot_thresh,
                  options=dict(SymmetricMode=o.symmetric_mode))
        with single_threaded_blas():
            if self.perm is None:
                lu = splu(self.matrix(k).tocsc(), permc_spec=o.permc_spec, **kw)
                self._set_ordering(np.argsort(lu.perm_c))
                return _Factor(lu, None, None)
            A = sparse.csc_matrix((self._combine(self._pdata, k), self._pindices,
                                   self._pindptr), shape=(self.n, self.n))
            return _Factor(splu(A, permc_spec="NATURAL", **kw), self.perm, self.iperm)

    def _set_ordering(self, perm: NDArray[np.int64]) -> None:
        """Permute the pattern once (``A[perm][:, perm]``) and map every term's data onto it."""
        tag = sparse.csr_matrix((np.arange(1.0, self.indices.size + 1), self.indices,
                                 self.indptr), shape=(self.n, self.n))
        tp = tag[perm][:, perm].tocsc()
        tp.sort_indices()
        src = tp.data.astype(np.int64) - 1
        self._pindptr, self._pindices = tp.indptr, tp.indices
        self._pdata = {p: d[src] for p, d in self.data.items()}
        self.perm = perm
        self.iperm = np.argsort(perm)


def anchor_indices(ks: NDArray[np.float64], n_anchors: int) -> NDArray[np.int64]:
    """Indices of the ``n_anchors`` wavenumbers of ``ks`` nearest ``k_lo + (k_hi - k_lo)
    (j + 1/4) / (n_anchors - 1/2)``, j = 0 .. n_anchors - 1.

    Evenly spaced, with the outer anchors half as far from the band edges as from
    each other: an edge system has subspace vectors from one side only, so it
    needs a closer anchor (21 frequencies, 4 anchors: indices 1, 7, 13, 19).
    """
    k = np.asarray(ks, float)
    lo, hi = k.min(), k.max()
    targets = lo + (hi - lo) * (np.arange(n_anchors) + 0.25) / (n_anchors - 0.5)
    idx = np.unique([int(np.argmin(np.abs(k - t))) for t in targets])
    return idx.astype(np.int64)


class _FactorStore:
    """Factors of ``A(k)`` at chosen wavenumbers, each kept by the thread that made it.

    A SuperLU factor made in one thread and freed in another is never released
    (scipy issue #15921; +45 MB per factor here), so with ``workers`` > 1 every
    factor lives and dies in its owner thread and the caller only sends it work
    (factorise, block triangular solves); with one worker everything runs in
    the caller's thread.
    """

    def __init__(self, family: MatrixFamily, ks: NDArray[np.float64], workers: int):
        self.family, self.ks, self.workers = family, ks, workers
        self.owner: dict[int, int] = {}
        self.nbytes: dict[int, int] = {}
        self.factor_time = self.solve_time = 0.0
        self._stores: list[dict] = [{} for _ in range(workers)]
        self._queues: list[queue.SimpleQueue] = []
        self._threads: list[threading.Thread] = []
        if workers > 1:
            for st in self._stores:
                q: queue.SimpleQueue = queue.SimpleQueue()
                th = threading.Thread(target=self._serve, args=(q, st), daemon=True)
                th.start()
                self._queues.append(q)
                self._threads.append(th)

    @staticmethod
    def _serve(q: queue.SimpleQueue, store: dict) -> None:
        while True:
            item = q.get()
            if item is None:
                store.clear()  # the factors are freed in the thread that made them
                return
            fn, fut = item
            try:
                fut.set_result(fn(store))
            except BaseException as exc:  # handed to the caller
                fut.set_exception(exc)

    def _submit(self, w: int, fn) -> Future:
        fut: Future = Future()
        if self.workers == 1:
            fut.set_result(fn(self._stores[0]))
        else:
            self._queues[w].put((fn, fut))
        return fut

    def __contains__(self, i: int) -> bool:
        return i in self.owner

    def factorise(self, idx: Sequence[int]) -> None:
        """Factorise at ``ks[i]`` for each i (the very first one alone: it fixes the ordering)."""
        def task(store, i):
            t = time.perf_counter()
            f = self.family.factorise(self.ks[i])
            store[i] = f
            return i, time.perf_counter() - t, f.nbytes

        todo = [int(i) for i in idx if int(i) not in self.owner]
        batches = [todo[:1], todo[1:]] if self.family.perm is None else [todo]
        for batch in batches:
            futs = []
            for i in batch:
                self.owner[i] = w = len(self.owner) % self.workers
                futs.append(self._submit(w, lambda st, i=i: task(st, i)))
            for f in futs:
                i, dt, nb = f.result()
                self.factor_time += dt
                self.nbytes[i] = nb

    def solve(self, groups: Sequence[tuple[int, CArray]]) -> list[CArray]:
        """``[(i, R), ...]`` -> ``[A(ks[i])^-1 R, ...]``, the owners in parallel."""
        def task(store, i, R):
            t = time.perf_counter()
            z = store[i].solve(R)
            return z, time.perf_counter() - t

        futs = [self._submit(self.owner[i], lambda st, i=i, R=R: task(st, i, R))
                for i, R in groups]
        out = []
        for f in futs:
            z, dt = f.result()
            self.solve_time += dt
            out.append(z)
        return out

    def close(self) -> None:
        for q in self._queues:
            q.put(None)
        for th in self._threads:
            th.join()
        self._stores[0].clear()


class _Basis:
    """Basis ``V`` (n, m), orthonormal, with the Galerkin blocks ``G_p = V^H C_p V``,
    ``V^H b`` of the systems still open and ``observe V``.

    Only ``V`` is kept at full length (not ``C_p V``: a third of the memory).  A new block
    ``Q`` costs ``V^H Z`` and ``V (V^H Z)`` (classical Gram-Schmidt, repeated where a column
    lost more than 99 % of its norm) and ``V^H C_p Q`` per term; the other half of ``G_p``
    follows without a product over ``V``: every ``C_p`` is complex symmetric,
    ``C_p = R_p + i I_p`` with ``R_p``, ``I_p`` real symmetric, so
    ``Q^H C_p V = (V^H C_p Q)^H + 2i (V^H I_p Q)^H``, and ``I_p`` lives on the PML (and
    absorbing-boundary) rows only (16 % of the cloak's unknowns).
    """

    def __init__(self, terms: dict[int | JumpCoefficient, sparse.csr_matrix], B: CArray, observe,
                 max_size: int):
        n = B.shape[0]
        self.terms = terms
        self.max_size = capacity = max_size  # np.zeros: pages are touched only when filled
        imag, rows, self.symmetric = {}, [], True
        for p, c in terms.items():
            ci = sparse.csr_matrix((c.data.imag.copy(), c.indices.copy(), c.indptr.copy()),
                                   shape=c.shape)
            ci.eliminate_zeros()
            imag[p] = ci
            rows.append(np.flatnonzero(np.diff(ci.indptr)))
            scale = abs(c).max()
            self.symmetric &= bool(abs(c - c.T).max() <= 1e-12 * scale) if c.nnz else True
        self.rows = np.unique(np.concatenate(rows)) if rows else np.zeros(0, np.int64)
        self.imag = {p: ci[self.rows] for p, ci in imag.items()}  # (n_rows, n)
        self.V = np.zeros((n, capacity), complex, order="F")
        self.Vi = np.zeros((self.rows.size, capacity), complex, order="F")
        self.G = {p: np.zeros((capacity, capacity), complex) for p in terms}
        self.VhB = np.zeros((capacity, B.shape[1]), complex)
        self.PV = np.zeros((observe.shape[0], capacity), complex)
        self.B, self.observe = B, observe
        self.m = 0

    @property
    def nbytes(self) -> int:
        """Memory of ``V`` (and its PML rows) as filled [bytes]."""
        return int(self.m * 16 * (self.V.shape[0] + self.rows.size + self.PV.shape[0]))

    def reduced(self, k: float) -> CArray:
        m = self.m
        return sum(term_coefficient(p, k) * g[:m, :m] for p, g in self.G.items())

    def add(self, Z: CArray, open_cols: NDArray[np.int64], drop: float = 1e-10,
            B_open: CArray | None = None) -> int:
        """Orthonormalise the columns of ``Z`` against the basis and append the independent
        part; ``open_cols``: the right-hand sides whose ``V^H b`` is still needed
        (``B_open``: those columns of ``B``, if at hand).  Returns how many columns were
        added."""
        m = self.m
        Vm = self.V[:, :m]
        Z = np.asfortranarray(Z / np.maximum(_colnorm(Z), 1e-300))
        if m:
            Z -= Vm @ _hdot(Vm, Z)
            low = _colnorm(Z) < 0.01  # > 2 digits cancelled: once more
            if low.any():
                Zl = np.asfortranarray(Z[:, low])
                Zl -= Vm @ _hdot(Vm, Zl)
                Z[:, low] = Zl
        lam, W = np.linalg.eigh(_hdot(Z, Z))
        keep = lam > drop**2
        if not keep.any():
            return 0
        Q = np.asfortranarray(Z @ (W[:, keep] / np.sqrt(lam[keep])))
        if lam[keep].min() < 1e-8 * lam.max():  # ill-conditioned block: a second pass
            Q = np.asfortranarray(Q @ np.linalg.inv(np.linalg.cholesky(_hdot(Q, Q))).conj().T)
        p = Q.shape[1]
        if m + p > self.max_size:
            raise _BasisFull
        Qc = np.ascontiguousarray(Q)  # sparse products want rows
        for pw, g in self.G.items():
            CQ = np.asfortranarray(self.terms[pw] @ Qc)
            if m:
                X = _hdot(Vm, CQ)  # V^H C_p Q
                g[:m, m:m + p] = X
                if self.symmetric:
                    XI = _hdot(self.Vi[:, :m], np.asfortranarray(self.imag[pw] @ Qc))
                    g[m:m + p, :m] = X.conj().T + 2j * XI.conj().T
                else:
                    CtQ = self.terms[pw].conj().T @ Qc  # C^H Q
                    g[m:m + p, :m] = _hdot(np.asfortranarray(CtQ), Vm)
            g[m:m + p, m:m + p] = _hdot(Q, CQ)
        if open_cols.size:
            self.VhB[m:m + p, open_cols] = _hdot(Q, self.B[:, open_cols] if B_open is None
                                                 else B_open)
        self.PV[:, m:m + p] = self.observe @ Qc
        self.V[:, m:m + p] = Q
        self.Vi[:, m:m + p] = Q[self.rows]
        self.m = m + p
        return p


class _BasisFull(Exception):
    pass


def _blocks(Zs: list[CArray], size: int) -> list[CArray]:
    """Concatenate consecutive arrays of ``Zs`` into blocks of at least ``size`` columns."""
    out, cur = [], []
    for z in Zs:
        cur.append(z)
        if sum(c.shape[1] for c in cur) >= size:
            out.append(np.hstack(cur))
            cur = []
    if cur:
        out.append(np.hstack(cur))
    return out


def _colnorm(a: CArray) -> NDArray[np.float64]:
    """Column 2-norms of a complex (n, p) array (no squared copy)."""
    if a.flags.f_contiguous:
        r = a.T.view(np.float64)
        return np.sqrt(np.einsum("ij,ij->i", r, r))
    return np.linalg.norm(a, axis=0)


def _hdot(a: CArray, b: CArray) -> CArray:
    """``a^H b`` by one BLAS call, without conjugated or transposed copies of ``a`` or ``b``."""
    if not a.flags.f_contiguous:
        a = np.asfortranarray(a)
    if b.flags.f_contiguous:
        return zgemm(1.0, a, b, trans_a=2)
    if b.flags.c_contiguous:
        return zgemm(1.0, a, b.T, trans_a=2, trans_b=1)
    return zgemm(1.0, a, np.asfortranarray(b), trans_a=2)


def _fields_of(backgrounds, ks) -> list[list[Field]] | list[Field]:
    return backgrounds if not callable(backgrounds) else [backgrounds(k) for k in ks]


def _loads(system: HelmholtzSystem, ks: NDArray[np.float64], backgrounds, pmap) -> CArray:
    """Load vectors (n_k, ndof, n_rhs) of every wavenumber, backgrounds sampled at once."""
    if callable(backgrounds):  # legacy: a list of fields per wavenumber
        return np.array([system.rhs(k, backgrounds(k)) for k in ks])
    gx, gy, pm = system.sample_backgrounds(ks, list(backgrounds), pmap)
    n = len(backgrounds)
    return np.array([system.rhs_from_samples(k, None if gx is None else gx[i],
                                             None if gy is None else gy[i],
                                             None if pm is None else pm[i], n)
                     for i, k in enumerate(ks)])


def sweep(system: HelmholtzSystem, ks: Sequence[float],
          backgrounds: Sequence[Field] | Callable[[float], list], observe, *,
          method: str = "auto", rtol: float = 1e-6, n_anchors: int | None = None,
          max_rounds: int = 40, stall_rounds: int = 10, max_basis: int = 600,
          workers: int = 1, compress: float = 0.1) -> SweepResult:
    """Solve at every wavenumber of ``ks`` [rad/m] for each background field.

    ``backgrounds``: the fields (one right-hand side each, the same at every
    wavenumber), or a callable ``k -> list of fields``.  ``observe`` is a
    sparse (n_obs, ndof) matrix applied to each solution (e.g.
    :func:`acoustics.sampling.probe_matrix` on the observation region): no
    other field is formed.  ``method``: ``"auto"``, ``"direct"`` or
    ``"recycled"`` (module docstring); ``rtol``: relative residual every
    recycled solve must reach; ``n_anchors``: initial factorised wavenumbers of
    the recycled method (default ``ceil(n_k / 5)``); after ``stall_rounds``
    rounds without every system converged, the worst remaining wavenumber is
    factorised too (promoted to an anchor); after ``max_rounds`` rounds, or
    when the basis would exceed ``max_basis`` vectors, every remaining
    wavenumber is.  ``workers`` > 1 runs the background sampling, the
    factorisations and the anchors' triangular solves in that many threads
    (numpy and SuperLU release the GIL; BLAS stays single-threaded).
    ``compress`` (0..1): the recycled method drops residual directions whose
    relative size is below ``compress * rtol`` before the LU solves (0: keep all).
    """
    t0 = time.perf_counter()
    ks = np.asarray(ks, float)
    if ks.ndim != 1 or ks.size == 0:
        raise ValueError(f"ks must be a non-empty 1-D sequence, got shape {ks.shape}")
    if np.any(ks <= 0):
        raise ValueError(f"wavenumbers must be > 0, got min {ks.min():g}")
    if method not in METHODS:
        raise ValueError(f"method = {method!r} is not one of {', '.join(METHODS)}")
    check_range("rtol", rtol, 0.0, 1e-2, lo_open=True)
    check_range("max_rounds", max_rounds, 1)
    check_range("stall_rounds", stall_rounds, 1)
    check_range("workers", workers, 1)
    check_range("compress", compress, 0.0, 1.0)
    n_rhs = len(backgrounds(ks[0])) if callable(backgrounds) else len(backgrounds)
    if n_rhs == 0:
        raise ValueError("backgrounds is empty: nothing to solve")
    if method == "auto":
        method = "recycled" if (n_rhs <= (3 if workers == 1 else 1) and ks.size >= 8) \
            else "direct"
    if n_anchors is None:
        n_anchors = max(1, int(np.ceil(ks.size / 5)))
    check_range("n_anchors", n_anchors, 1, ks.size)

    run = _direct if method == "direct" else _recycled
    with single_threaded_blas(), ThreadPoolExecutor(workers) as pool:
        pmap = (lambda f, xs: list(pool.map(f, xs))) if workers > 1 else \
            (lambda f, xs: [f(x) for x in xs])
        t = time.perf_counter()
        B = _loads(system, ks, backgrounds, pmap)  # (n_k, ndof, n_rhs)
        rhs_time = time.perf_counter() - t
        family = MatrixFamily(system.matrix_terms(), system.opts)
        out = run(family, ks, B, observe, pmap, rtol=rtol, n_anchors=n_anchors,
                  max_rounds=max_rounds, max_basis=max_basis, stall_rounds=stall_rounds,
                  workers=workers, compress=compress)
    values, res = out["values"], out["residual"]
    if not (np.all(np.isfinite(res)) and np.all(np.isfinite(values))):
        raise FloatingPointError("non-finite values in the frequency sweep")
    return SweepResult(ks, values, res, out["iterations"], np.asarray(out["anchors"], np.int64),
                       method, rtol, out.get("basis_size", 0), time.perf_counter() - t0,
                       rhs_time, out["factor_time"], out["solve_time"],
                       out.get("projection_time", 0.0), out.get("stats", {}))


def _rel_residual(A, u: CArray, b: CArray) -> NDArray[np.float64]:
    bn = np.linalg.norm(b, axis=0)
    return np.linalg.norm(b - A @ u, axis=0) / np.where(bn > 0, bn, 1.0)


def _direct(family: MatrixFamily, ks, B, observe, pmap, **_) -> dict:
    """One factorisation per wavenumber, every right-hand side with it."""
    nk, _, nr = B.shape

    def one(i):  # the factor is made and freed in the same thread (scipy issue #15921)
        t = time.perf_counter()
        lu = family.factorise(ks[i])
        t1 = time.perf_counter()
        u = lu.solve(B[i])
        t2 = time.perf_counter()
        return (np.asarray(observe @ u).T, _rel_residual(family.matrix(ks[i]), u, B[i]),
                t1 - t, t2 - t1, lu.nbytes)

    out = [one(0)] + pmap(one, range(1, nk))  # the first factorisation fixes the ordering
    return dict(values=np.array([o[0] for o in out]), residual=np.array([o[1] for o in out]),
                iterations=np.zeros((nk, nr), np.int64), anchors=np.arange(nk),
                factor_time=sum(o[2] for o in out), solve_time=sum(o[3] for o in out),
                stats=dict(lu_bytes_max=max(o[4] for o in out)))


def _recycled(family: MatrixFamily, ks, B, observe, pmap, *, rtol, n_anchors, max_rounds,
              max_basis, stall_rounds, workers, compress, block=32) -> dict:
    """Anchor factorisations + a Galerkin subspace shared by every (wavenumber, rhs) system.

    Each round: the Galerkin solution of every open system (one small dense solve per
    wavenumber), its true residual (one product with the basis for all systems, one sparse
    product per wavenumber); the residuals of the systems left open are grouped by their
    nearest anchor, scaled by ``1 / ||b||`` and compressed (directions of singular value
    below ``compress * rtol`` dropped: they cannot lift any system's relative residual
    above that); the anchor's LU solves the kept directions in one block, and they join
    the basis.
    """
    nk, n, nr = B.shape
    nsys = nk * nr
    kof = np.repeat(np.arange(nk), nr)  # system c = i * nr + r
    Bf = np.asfortranarray(B.transpose(1, 0, 2).reshape(n, nsys))
    bn = _colnorm(Bf)
    bn = np.where(bn > 0, bn, 1.0)
    vals = np.zeros((nsys, observe.shape[0]), complex)
    res = np.full(nsys, np.inf)
    its = np.zeros(nsys, np.int64)
    T = dict(proj=0.0, resid=0.0)
    anchors = [int(a) for a in anchor_indices(ks, n_anchors)]
    lus = _FactorStore(family, ks, workers)
    n_prec = 0
    try:
        lus.factorise(anchors)
        k2 = ks**2

        def nearest(i):
            return anchors[int(np.argmin(np.abs(k2[i] - k2[anchors])))]

        basis = _Basis(family.terms, Bf, observe, max_size=min(max_basis, n))
        done = np.zeros(nsys, bool)
        rounds = since = 0
        full = False
        direct_extra, promoted = [], []

        def solve_at(idx):
            """Systems of the wavenumbers ``idx`` with their own factorisations (certified)."""
            groups = [(i, np.flatnonzero((kof == i) & ~done)) for i in idx]
            us = lus.solve([(i, Bf[:, c]) for i, c in groups])
            t = time.perf_counter()
            for (i, c), u in zip(groups, us, strict=True):
                res[c] = _rel_residual(family.matrix(ks[i]), u, Bf[:, c])
                vals[c] = np.asarray(observe @ u).T
                its[c] = 0
                done[c] = True
            T["resid"] += time.perf_counter() - t
            return us

        # the anchors' own solutions seed the basis (there the Galerkin solution is exact)
        seed = solve_at(anchors)
        t = time.perf_counter()
        basis.add(np.hstack(seed), np.flatnonzero(~done))
        T["proj"] += time.perf_counter() - t
        while not done.all():
            t = time.perf_counter()
            act = np.flatnonzero(~done)  # sorted: the systems of one wavenumber are adjacent
            m = basis.m
            Y = np.empty((m, act.size), complex, order="F")
            freq = np.unique(kof[act])
            spans = [np.flatnonzero(kof[act] == i) for i in freq]
            for i, sel in zip(freq, spans, strict=True):
                G = basis.reduced(ks[i])
                try:
                    Y[:, sel] = np.linalg.solve(G, basis.VhB[:m, act[sel]])
                except np.linalg.LinAlgError:
                    Y[:, sel] = np.linalg.lstsq(G, basis.VhB[:m, act[sel]], rcond=None)[0]
            t1 = time.perf_counter()
            U = basis.V[:, :m] @ Y
            R = np.empty((n, act.size), complex, order="F")
            for i, sel in zip(freq, spans, strict=True):
                sl = slice(sel[0], sel[-1] + 1)
                R[:, sl] = Bf[:, act[sl]] - family.matrix(ks[i]) @ U[:, sl]
            rel = _colnorm(R) / bn[act]
            ok = rel <= rtol
            res[act] = rel
            vals[act[ok]] = (basis.PV[:, :m] @ Y[:, ok]).T
            done[act[ok]] = True
            T["resid"] += time.perf_counter() - t1
            T["proj"] += t1 - t
            if done.all():
                break
            bad = np.flatnonzero(~ok)
            rounds += 1
            since += 1
            if rounds > max_rounds or full:
                left = [int(i) for i in np.unique(kof[act[bad]])]  # out of budget
                direct_extra = [i for i in left if i not in lus]
                lus.factorise(direct_extra)
                solve_at(left)
                break
            if since > stall_rounds:
                # slow convergence: promote the worst remaining wavenumber to an anchor; its
                # solutions join the basis and its LU preconditions its neighbours from now on
                i = int(kof[act[bad]][np.argmax(rel[bad])])
                lus.factorise([i])
                promoted.append(i)
                anchors.append(i)
                u = solve_at([i])[0]
                t = time.perf_counter()
                try:
                    basis.add(u, np.flatnonzero(~done))
                except _BasisFull:
                    full = True
                T["proj"] += time.perf_counter() - t
                since = 0
                continue
            t = time.perf_counter()
            near = np.array([nearest(i) for i in kof[act[bad]]])
            groups = []
            for a in np.unique(near):
                g = bad[near == a]
                S = np.asfortranarray(R[:, g] / bn[act[g]])  # relative residuals
                lam, W = np.linalg.eigh(_hdot(S, S))
                sv = np.sqrt(np.maximum(lam, 0.0))
                keep = sv > compress * rtol
                if keep.any():
                    groups.append((a, np.asfortranarray(S @ (W[:, keep] / sv[keep]))))
            its[act[bad]] += 1
            T["proj"] += time.perf_counter() - t
            Zs = lus.solve(groups) if groups else []
            n_prec += sum(z.shape[1] for z in Zs)
            t = time.perf_counter()
            added = 0
            still = np.flatnonzero(~done)
            B_open = np.asfortranarray(Bf[:, still])
            for z in _blocks(Zs, block):  # blocks of ~block columns: few passes over V, little
                try:                      # n p^2 work
                    added += basis.add(z, still, B_open=B_open)
                except _BasisFull:
                    full = True
                    break
            T["proj"] += time.perf_counter() - t
            if not added:  # nothing new in the preconditioned residuals: promote next round
                since = stall_rounds + 1
        return dict(values=vals.reshape(nk, nr, -1), residual=res.reshape(nk, nr),
                    iterations=its.reshape(nk, nr), anchors=np.array(sorted(lus.nbytes)),
                    factor_time=lus.factor_time, solve_time=lus.solve_time,
                    projection_time=T["proj"] + T["resid"], basis_size=basis.m,
                    stats=dict(rounds=rounds, fallback_factorisations=direct_extra,
                               promoted_anchors=promoted, anchor_wavenumbers=ks[anchors].tolist(),
                               preconditioner_solves=n_prec, residual_time=T["resid"],
                               lu_bytes_max=max(lus.nbytes.values()),
                               lu_bytes_held=sum(lus.nbytes.values()), basis_bytes=basis.nbytes))
    finally:
        lus.close()
