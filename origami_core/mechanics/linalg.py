"""Linear algebra of the bar-and-hinge tangents: the factorisations behind every solver.

:func:`factorize_data` factorises the symmetric tangent given as its upper-triangle data on
the pattern of a :class:`~origami_core.mechanics.model.SparseAssembler`, in the layout of
the back-end it picks: dense LAPACK Cholesky (n^3/3 flops), banded LAPACK Cholesky
(``pbtrf`` in lower band storage, n kd^2, on the natural or a reverse Cuthill-McKee
ordering computed once per pattern) or SuperLU (minimum degree on A^T + A, symmetric
mode; :func:`factorize` for any sparse matrix).  ``method="auto"`` picks by flop count and,
where SuperLU's cost cannot be told from the pattern, by timing both once per pattern (the
"probe").  A tangent that is not positive definite falls back to dense LU or SuperLU; every
route tests the pivot ratio and raises :class:`SingularStiffnessError` for a mechanism.
BLAS runs single-threaded inside (:func:`origami_core.threads.blas_threads`).
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray
from scipy.linalg import get_lapack_funcs
from scipy.sparse.csgraph import reverse_cuthill_mckee

from ..threads import blas_threads
from ..validation import ParameterError
from .model import SparseAssembler

__all__ = ["SingularStiffnessError", "Factorization", "factorize", "factorize_data",
           "BLAS_THREADS"]

Array = NDArray[np.float64]


class SingularStiffnessError(ParameterError):
    """The free-DOF stiffness is singular: a mechanism or rigid motion is left unconstrained."""


BLAS_THREADS = 1  # threads of scipy's OpenBLAS inside the dense/banded factorisations
BAND_MAX_FLOPS = 1.5e11  # banded Cholesky (n kd^2) considered up to this cost ("auto")
BAND_MAX_BYTES = 1e9  # ... and this band storage (kd + 1) n 8 bytes
PROBE_FLOPS = 2e8  # "auto" above this banded cost: time banded and SuperLU once, keep the faster
DENSE_MAX_FLOPS = 1.5e9  # dense LU fallback (n^3/3) of a failed banded Cholesky up to this


class Factorization:
    """A factorised tangent: ``solve(rhs)`` for (n,) or (n, k) right-hand sides.

    ``method``: "dense-cholesky", "dense-lu", "banded-cholesky" or "superlu";
    ``positive_definite``: True where a Cholesky factorisation succeeded (a stable
    equilibrium), False where the LU fallback was needed, None where not tested.
    """

    def __init__(self, method: str, solve: Callable[[Array], Array],
                 positive_definite: bool | None) -> None:
        self.method = method
        self._solve = solve
        self.positive_definite = positive_definite

    def solve(self, rhs: Array) -> Array:
        """Solution of K u = rhs for (n,) or (n, k) right-hand sides (units of rhs / K)."""
        return self._solve(np.asarray(rhs, dtype=float))


def _singular(what: str, ratio: float, rcond: float) -> SingularStiffnessError:
    return SingularStiffnessError(
        f"{what} matrix is singular (pivot ratio {ratio:.1e} < {rcond:g}): "
        "a mechanism or rigid-body motion is not constrained; add supports or lock creases")


def _check_pivots(d: Array, what: str, rcond: float) -> None:
    d = np.abs(d)
    if d.size and (not np.all(np.isfinite(d)) or d.min() < rcond * d.max()):
        ratio = d.min() / d.max() if np.all(np.isfinite(d)) and d.max() > 0 else 0.0
        raise _singular(what, float(ratio), rcond)


def factorize(K: sp.spmatrix, what: str = "stiffness", rcond: float = 1e-13) -> Factorization:
    """Sparse LU of ``K`` (SuperLU); raises SingularStiffnessError for a singular K.

    The test is on the pivots: ``min |U_ii| < rcond * max |U_ii|`` means a
    (numerically) zero-energy mode, i.e. an unconstrained mechanism.  The
    symmetric pattern is ordered by minimum degree on K + K^T with SuperLU's
    symmetric mode (diagonal pivots preferred), 2-5x faster than COLAMD on the
    bar-and-hinge tangents (benchmarks/results/mechanics.md).
    """
    K = sp.csc_matrix(K)
    if not np.all(np.isfinite(K.data)):
        raise ValueError(f"{what} matrix has non-finite entries")
    try:
        lu = spla.splu(K, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.1,
                       options=dict(SymmetricMode=True))
    except RuntimeError as exc:
        raise SingularStiffnessError(
            f"{what} matrix is exactly singular ({exc}): a mechanism or rigid-body "
            "motion is not constrained; add supports or lock creases") from exc
    _check_pivots(lu.U.diagonal(), what, rcond)
    return Factorization("superlu", lu.solve, None)


class _Layouts:
    """Per-pattern data of the factorisations (computed once per SparseAssembler)."""

    def __init__(self, asm: SparseAssembler) -> None:
        n = asm.n_free
        self.n = n
        r, c = asm.rows, asm.cols
        self.dense_up = r + c * n  # Fortran order, upper triangle
        self.dense_lo = c + r * n
        # bandwidth-reducing ordering, computed once: natural or reverse Cuthill-McKee
        best = None
        g = sp.csr_matrix((np.ones(r.size), (r, c)), shape=(n, n))
        for perm in (np.arange(n), reverse_cuthill_mckee(g + g.T, symmetric_mode=True)):
            ip = np.empty(n, dtype=np.int64)
            ip[perm] = np.arange(n)
            lo = np.minimum(ip[r], ip[c])
            hi = np.maximum(ip[r], ip[c])
            kd = int(np.max(hi - lo)) if r.size else 0
            if best is None or kd < best[0]:
                best = (kd, perm, ip, (hi - lo) + lo * (kd + 1))  # lower band storage
        self.kd, self.perm, self.iperm, self.band_pos = best
        self.natural = bool(np.array_equal(self.perm, np.arange(n)))
        self._buffers: dict[str, Array] = {}
        self.choice: str | None = None  # the method "auto" settled on by timing
        self.probe_s: dict[str, float] = {}  # those timings [s]

    def zeros(self, name: str, shape: tuple[int, int], reuse: bool | str) -> Array:
        """A zeroed Fortran-order array; with ``reuse`` the one kept under (name, reuse)."""
        if reuse is False:
            return np.zeros(shape, order="F")
        key = f"{name}:{reuse}"
        buf = self._buffers.get(key)
        if buf is None or buf.shape != shape:
            buf = self._buffers[key] = np.zeros(shape, order="F")
        else:
            buf.fill(0.0)
        return buf

    def auto(self) -> str:
        """The cheapest of banded Cholesky (n kd^2), dense (n^3/3) and SuperLU, or "probe".

        SuperLU's cost is not known from the pattern: where the banded Cholesky would
        cost more than PROBE_FLOPS (up to BAND_MAX_FLOPS and BAND_MAX_BYTES), both are
        timed on the first matrix and the faster is kept for the pattern
        (benchmarks/results/mechanics.md: a 10 x 10-cell sheet banded 1.5 vs SuperLU
        6.7 ms; 7 layers of it with links, 23,661 DOF, banded 2.7 vs SuperLU 5.5 s).
        """
        if self.choice is not None:
            return self.choice
        band, dense = self.n * self.kd**2, self.n**3 / 3.0
        if band <= min(dense, PROBE_FLOPS):
            return "banded"
        if dense <= min(band, PROBE_FLOPS):
            return "dense"
        if band <= BAND_MAX_FLOPS and 8.0 * (self.kd + 1) * self.n <= BAND_MAX_BYTES:
            return "probe"
        return "dense" if dense <= DENSE_MAX_FLOPS else "superlu"


def factorize_data(asm: SparseAssembler, data: Array, what: str = "tangent stiffness",
                   rcond: float = 1e-13, method: str = "auto",
                   reuse_buffer: bool | str = False) -> Factorization:
    """Factorise the symmetric matrix given by its upper-triangle ``data`` on ``asm``.

    ``method``: "dense" (LAPACK Cholesky, LU if not positive definite), "banded"
    (LAPACK banded Cholesky on a bandwidth-reducing ordering computed once; SuperLU
    if not positive definite), "superlu", or "auto" (the cheapest by flop count:
    banded n kd^2 or dense n^3/3 while <= PROBE_FLOPS; banded or SuperLU by timing
    both once per pattern while the banded cost is <= BAND_MAX_FLOPS; else dense or
    SuperLU; see ``_Layouts.auto``).  Singular matrices
    (pivot ratio below ``rcond``) raise :class:`SingularStiffnessError`.

    ``reuse_buffer``: factorise in a dense/banded array kept on ``asm`` (no fresh
    allocation per call, which costs page faults for arrays of a megabyte); the
    returned factorisation is then valid only until the next call on the same ``asm``
    with the same ``reuse_buffer`` (True, or a string naming another buffer).  The
    solvers use it; the default is a fresh array.
    """
    if not np.all(np.isfinite(data)):
        raise ValueError(f"{what} matrix has non-finite entries")
    lay = getattr(asm, "_layouts", None)
    if lay is None:
        lay = asm._layouts = _Layouts(asm)
    if method == "auto":
        method = lay.auto()
    with blas_threads(BLAS_THREADS):
        if method != "probe":
            return _factorize(lay, asm, data, what, rcond, method, reuse_buffer)
        t0 = time.perf_counter()
        fb = _factorize(lay, asm, data, what, rcond, "banded", reuse_buffer)
        t1 = time.perf_counter()
        if fb.method != "banded-cholesky":  # not positive definite: it was SuperLU anyway
            lay.choice = "superlu"
            return fb
        fs = _factorize(lay, asm, data, what, rcond, "superlu", reuse_buffer)
        t2 = time.perf_counter()
        tb, ts = t1 - t0, t2 - t1
        if ts < tb < 2.0 * ts:  # close: time banded again on its now allocated buffer
            fb = _factorize(lay, asm, data, what, rcond, "banded", reuse_buffer)
            tb = min(tb, time.perf_counter() - t2)
        lay.probe_s = {"banded": tb, "superlu": ts}
        lay.choice = min(lay.probe_s, key=lay.probe_s.get)
        return fb if lay.choice == "banded" else fs


def _factorize(lay: _Layouts, asm: SparseAssembler, data: Array, what: str, rcond: float,
               method: str, reuse: bool | str) -> Factorization:
    n = lay.n
    if method == "dense":
        D = lay.zeros("dense", (n, n), reuse)
        D.ravel(order="K")[lay.dense_up] = data
        c, info = _potrf(D, lower=0, overwrite_a=1, clean=0)
        if info == 0:
            _check_pivots(np.diagonal(c) ** 2, what, rcond)
            return Factorization("dense-cholesky", _threaded(lambda b: _potrs(c, b, lower=0)[0]),
                                 True)
        method = "dense-lu"
    if method == "dense-lu":
        D = lay.zeros("dense", (n, n), reuse)
        flat = D.ravel(order="K")
        flat[lay.dense_up] = data
        flat[lay.dense_lo] = data
        lu, piv, info = _getrf(D, overwrite_a=1)
        _check_pivots(np.diagonal(lu), what, rcond)
        return Factorization("dense-lu", _threaded(lambda b: _getrs(lu, piv, b)[0]), False)
    if method == "banded":
        kd = lay.kd
        ab = lay.zeros("banded", (kd + 1, n), reuse)
        ab.ravel(order="K")[lay.band_pos] = data
        c, info = _pbtrf(ab, lower=1, overwrite_ab=1)  # lower: 1.0 vs 1.5 ms (upper)
        if info == 0:
            _check_pivots(c[0] ** 2, what, rcond)
            perm, ip = lay.perm, lay.iperm
            if lay.natural:
                return Factorization("banded-cholesky",
                                     _threaded(lambda b: _pbtrs(c, b, lower=1)[0]), True)
            return Factorization("banded-cholesky",
                                 _threaded(lambda b: _pbtrs(c, b[perm], lower=1)[0][ip]), True)
        if n**3 / 3.0 <= DENSE_MAX_FLOPS:  # small: dense LU beats SuperLU's set-up
            return _factorize(lay, asm, data, what, rcond, "dense-lu", reuse)
        fac = factorize(asm.csc(data), what, rcond)
        fac.positive_definite = False
        return fac
    if method == "superlu":
        return factorize(asm.csc(data), what, rcond)
    raise ValueError(f"method = {method!r} must be 'auto', 'dense', 'banded' or 'superlu'")


def _threaded(fn: Callable[[Array], Array]) -> Callable[[Array], Array]:
    def run(b: Array) -> Array:
        """``fn(b)`` with single-threaded BLAS."""
        with blas_threads(BLAS_THREADS):
            return fn(b)
    return run


_potrf, _potrs, _getrf, _getrs, _pbtrf, _pbtrs = get_lapack_funcs(
    ("potrf", "potrs", "getrf", "getrs", "pbtrf", "pbtrs"), dtype=np.float64)
