"""Linear algebra of the bar-and-hinge tangents: the factorisations behind every solver.

:func:`factorize_data` factorises the symmetric tangent given as its upper-triangle data on
the pattern of a :class:`~origami_core.mechanics.model.SparseAssembler`, in the layout of
the back-end it picks: dense LAPACK Cholesky (n^3/3 flops), banded LAPACK Cholesky
(``pbtrf`` in lower band storage, n kd^2, on the natural or a reverse Cuthill-McKee
ordering computed once per pattern), SuperLU (minimum degree on A^T + A, symmetric
mode; :func:`factorize` for any sparse matrix), and two optional sparse direct routes for
large layered stacks: SuperLU on a METIS nested-dissection ordering computed once per
pattern (``"superlu-nd"``, needs ``pymetis``) and MKL PARDISO (``"pardiso"``, needs
``pypardiso``; symmetric indefinite, its symbolic analysis (ordering + symbolic
factorisation) done once per pattern and shared by the buffer slots, each tangent only a
numeric refactorisation).  ``method="auto"`` picks by flop count and, where the sparse cost cannot
be told from the pattern, by timing banded and the best available sparse route once per
pattern (the "probe").  A tangent that is not positive definite falls back to dense LU or
SuperLU; every route tests the pivot ratio and raises :class:`SingularStiffnessError` for a
mechanism.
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
from ..validation import ParameterError, check_count
from .model import SparseAssembler

__all__ = ["SingularStiffnessError", "Factorization", "factorize", "factorize_data",
           "BLAS_THREADS", "METHODS", "sparse_route", "have_pardiso", "have_metis"]

METHODS = ("auto", "dense", "banded", "superlu", "superlu-nd", "pardiso")

Array = NDArray[np.float64]


class SingularStiffnessError(ParameterError):
    """The free-DOF stiffness is singular: a mechanism or rigid motion is left unconstrained."""


BLAS_THREADS = 1  # threads of scipy's OpenBLAS inside the dense/banded factorisations
BAND_MAX_FLOPS = 1.5e11  # banded Cholesky (n kd^2) considered up to this cost ("auto")
BAND_MAX_BYTES = 1e9  # ... and this band storage (kd + 1) n 8 bytes
PROBE_FLOPS = 2e8  # "auto" above this banded cost: time banded and SuperLU once, keep the faster
DENSE_MAX_FLOPS = 1.5e9  # dense LU fallback (n^3/3) of a failed banded Cholesky up to this
# the probe does not time banded where n kd^2 exceeds this many times PARDISO's own count of
# its factorisation flops (7 layers: banded 3.4 s against PARDISO 0.28 s, 12x)
PROBE_SKIP_RATIO = 8.0
PARDISO_SPD, PARDISO_INDEFINITE = 2, -2  # PARDISO matrix types tried in this order


class Factorization:
    """A factorised tangent: ``solve(rhs)`` for (n,) or (n, k) right-hand sides.

    ``method``: "dense-cholesky", "dense-lu", "banded-cholesky", "superlu", "superlu-nd"
    or "pardiso"; ``positive_definite``: True where a Cholesky factorisation succeeded (a
    stable equilibrium), False where the LU fallback was needed, None where not tested.
    ``matvec``: ``K @ x`` in extended precision (``np.longdouble``) for the iterative
    refinement of :meth:`solve`, attached by :func:`factorize_data` and :func:`factorize`.
    """

    def __init__(self, method: str, solve: Callable[[Array], Array],
                 positive_definite: bool | None,
                 matvec: Callable[[NDArray[np.longdouble]], NDArray[np.longdouble]] | None
                 = None) -> None:
        self.method = method
        self._solve = solve
        self.positive_definite = positive_definite
        self.matvec = matvec

    def solve(self, rhs: Array, refine: int = 0) -> Array:
        """Solution of K u = rhs for (n,) or (n, k) right-hand sides (units of rhs / K).

        ``refine``: steps of iterative refinement, x += K^-1 (rhs - K x) on this
        factorisation, the residual computed in extended precision (``np.longdouble``, a
        64-bit mantissa on x86) and rounded to double.  Each step reduces the forward error
        by about cond(K) eps_double, to about eps_double + cond(K) eps_extended, so every
        back-end converges to the same solution of the same (double) matrix: on the 7-layer
        tangent the routes differ by 3e-9 unrefined (of order cond(K) eps: a residual in double
        cannot tell them apart, its rounding floor being 5e-11 |b|) and by <= 4e-13 after one
        step (benchmarks/results/mechanics_solvers.md).  A step costs one extended-precision
        matrix-vector product and one solve.  Where ``np.longdouble`` is plain double
        (Windows, ARM macOS) this is fixed-precision refinement, which cannot go below the
        cond(K) eps of every back-end.
        """
        b = np.asarray(rhs, dtype=float)
        x = self._solve(b)
        if refine:  # (validated only here: solve is on the solvers' hot path)
            steps = int(check_count("refine", refine, 0))
            if self.matvec is None:
                raise ValueError(f"refine = {refine}: this factorisation keeps no matrix")
            xl, bl = x.astype(np.longdouble), b.astype(np.longdouble)
            for _ in range(steps):
                xl += self._solve((bl - self.matvec(xl)).astype(float))
            x = xl.astype(float)
        return x


def _singular(what: str, ratio: float, rcond: float) -> SingularStiffnessError:
    return SingularStiffnessError(
        f"{what} matrix is singular (pivot ratio {ratio:.1e} < {rcond:g}): "
        "a mechanism or rigid-body motion is not constrained; add supports or lock creases")


def _check_pivots(d: Array, what: str, rcond: float) -> None:
    d = np.abs(d)
    if d.size and (not np.all(np.isfinite(d)) or d.min() < rcond * d.max()):
        ratio = d.min() / d.max() if np.all(np.isfinite(d)) and d.max() > 0 else 0.0
        raise _singular(what, float(ratio), rcond)


def factorize(K: sp.spmatrix, what: str = "stiffness", rcond: float = 1e-13,
              permc_spec: str = "MMD_AT_PLUS_A") -> Factorization:
    """Sparse LU of ``K`` (SuperLU); raises SingularStiffnessError for a singular K.

    The test is on the pivots: ``min |U_ii| < rcond * max |U_ii|`` means a
    (numerically) zero-energy mode, i.e. an unconstrained mechanism.  The
    symmetric pattern is ordered by minimum degree on K + K^T with SuperLU's
    symmetric mode (diagonal pivots preferred), 2-5x faster than COLAMD on the
    bar-and-hinge tangents (benchmarks/results/mechanics.md); ``permc_spec="NATURAL"``
    keeps an ordering applied beforehand (the nested dissection of "superlu-nd").
    """
    K = sp.csc_matrix(K)
    if not np.all(np.isfinite(K.data)):
        raise ValueError(f"{what} matrix has non-finite entries")
    try:
        lu = spla.splu(K, permc_spec=permc_spec, diag_pivot_thresh=0.1,
                       options=dict(SymmetricMode=True))
    except RuntimeError as exc:
        raise SingularStiffnessError(
            f"{what} matrix is exactly singular ({exc}): a mechanism or rigid-body "
            "motion is not constrained; add supports or lock creases") from exc
    _check_pivots(lu.U.diagonal(), what, rcond)
    return Factorization("superlu", lu.solve, None, _extended_matvec(lambda: K))


def _extended_matvec(matrix: Callable[[], sp.spmatrix]
                     ) -> Callable[[NDArray[np.longdouble]], NDArray[np.longdouble]]:
    """``x -> K @ x`` in ``np.longdouble``, ``matrix()`` giving K (converted on first use,
    so a factorisation that is never refined pays nothing)."""
    held: list[sp.spmatrix] = []

    def matvec(x: NDArray[np.longdouble]) -> NDArray[np.longdouble]:
        if not held:
            held.append(sp.csr_matrix(matrix(), dtype=np.longdouble))
        return held[0] @ x
    return matvec


# ---------------------------------------------------------------- optional sparse routes
_OPTIONAL: dict[str, bool] = {}


def have_metis() -> bool:
    """True where ``pymetis`` (METIS nested dissection) imports."""
    if "metis" not in _OPTIONAL:
        try:
            import pymetis  # noqa: F401
            _OPTIONAL["metis"] = True
        except ImportError:
            _OPTIONAL["metis"] = False
    return _OPTIONAL["metis"]


def have_pardiso() -> bool:
    """True where ``pypardiso`` imports and finds MKL's ``mkl_rt``."""
    if "pardiso" not in _OPTIONAL:
        try:
            import pypardiso
            pypardiso.PyPardisoSolver()
            _OPTIONAL["pardiso"] = True
        except (ImportError, OSError):
            _OPTIONAL["pardiso"] = False
    return _OPTIONAL["pardiso"]


def sparse_route() -> str:
    """The best installed sparse direct method: "pardiso", "superlu-nd" or "superlu"
    (measured on the 7-layer tangent: benchmarks/results/mechanics_solvers.md)."""
    return "pardiso" if have_pardiso() else "superlu-nd" if have_metis() else "superlu"


def nested_dissection(rows: NDArray[np.int64], cols: NDArray[np.int64], n: int
                      ) -> NDArray[np.int64]:
    """METIS nested-dissection ordering (n,) of the symmetric pattern given by its upper
    triangle ``rows`` <= ``cols`` (``perm[k]``: the original index in position k)."""
    import pymetis

    off = rows != cols
    g = sp.csr_matrix((np.ones(2 * int(off.sum()), dtype=np.int8),
                       (np.concatenate([rows[off], cols[off]]),
                        np.concatenate([cols[off], rows[off]]))), shape=(n, n))
    g.sum_duplicates()
    adj = pymetis.CSRAdjacency(g.indptr.astype(np.int64), g.indices.astype(np.int64)) \
        if hasattr(pymetis, "CSRAdjacency") else None
    perm, _ = (pymetis.nested_dissection(adj) if adj is not None else
               pymetis.nested_dissection(xadj=g.indptr, adjncy=g.indices))
    return np.asarray(perm, dtype=np.int64)


class _Pardiso:
    """One MKL PARDISO handle on a fixed upper-triangle pattern (``mtype`` 2: real symmetric
    positive definite, Cholesky; -2: real symmetric indefinite, Bunch-Kaufman pivoting;
    METIS ordering) holding up to ``MAXFCT`` numeric
    factorisations (PARDISO's ``mnum``) that share ONE symbolic analysis: :meth:`factor`
    runs the analysis (phase 11) on the first matrix only and a numeric factorisation
    (phase 22) into factor ``mnum`` on every matrix; :meth:`solve` is phase 33.
    Single-threaded (``BLAS_THREADS``)."""

    MAXFCT = 4  # numeric factorisations kept at once (the solvers use 2 buffer slots)

    def __init__(self, rows: NDArray[np.int64], cols: NDArray[np.int64], n: int,
                 mtype: int = -2) -> None:
        import weakref

        import pypardiso

        self.mtype = mtype
        ps = self.ps = pypardiso.PyPardisoSolver(mtype=mtype)
        ps.libmkl.MKL_Set_Num_Threads(BLAS_THREADS)
        for i, v in ((1, 1), (2, 2), (10, 8), (11, 0), (13, 0), (21, 1), (24, 0), (12, 0),
                     (56, 1), (19, -1)):  # own iparm; METIS; perturbation 1e-8; no scaling;
            ps.set_iparm(i, v)           # pivots kept; count the factorisation's flops
        self.flops = np.inf  # of the numeric factorisation, from the analysis
        self.n = n
        indptr = np.searchsorted(rows, np.arange(n + 1))  # rows sorted: the data is CSR
        self.diag_ok = bool(np.all(rows[indptr[:-1]] == cols[indptr[:-1]])) if n else True
        self.ia = (indptr + 1).astype(np.int32)  # 1-based
        self.ja = (cols + 1).astype(np.int32)
        self.analysed = False
        # PARDISO keeps a pointer to each factor's values (iterative refinement in phase 33)
        self._data = np.zeros((self.MAXFCT, rows.size))
        self.finalizer = weakref.finalize(self, _Pardiso._release, ps, self.ia, self.ja, n,
                                          self.MAXFCT, mtype)

    def _call(self, phase: int, b: Array, mnum: int = 1) -> Array:
        import ctypes

        ps = self.ps
        b = np.asfortranarray(b.reshape(self.n, -1), dtype=float)
        x = np.zeros_like(b)
        err = ctypes.c_int32(0)
        i32 = ctypes.POINTER(ctypes.c_int32)
        f64 = ctypes.POINTER(ctypes.c_double)
        ps._mkl_pardiso(ps.pt.ctypes.data_as(ctypes.POINTER(ps._pt_type[0])),
                        ctypes.byref(ctypes.c_int32(self.MAXFCT)),
                        ctypes.byref(ctypes.c_int32(mnum)),
                        ctypes.byref(ctypes.c_int32(self.mtype)),
                        ctypes.byref(ctypes.c_int32(phase)),
                        ctypes.byref(ctypes.c_int32(self.n)),
                        self._data[mnum - 1].ctypes.data_as(f64),
                        self.ia.ctypes.data_as(i32), self.ja.ctypes.data_as(i32),
                        ps.perm.ctypes.data_as(i32), ctypes.byref(ctypes.c_int32(b.shape[1])),
                        ps.iparm.ctypes.data_as(i32), ctypes.byref(ctypes.c_int32(0)),
                        b.ctypes.data_as(f64), x.ctypes.data_as(f64), ctypes.byref(err))
        self.error = err.value
        if err.value != 0:
            raise RuntimeError(f"PARDISO phase {phase} error {err.value}")
        return x

    @staticmethod
    def _release(ps, ia, ja, n, maxfct, mtype) -> None:  # phase -1: free PARDISO's memory
        import ctypes

        i32 = ctypes.POINTER(ctypes.c_int32)
        err = ctypes.c_int32(0)
        dummy = np.zeros(1)
        vp = dummy.ctypes.data_as(ctypes.c_void_p)
        ps._mkl_pardiso(ps.pt.ctypes.data_as(ctypes.POINTER(ps._pt_type[0])),
                        ctypes.byref(ctypes.c_int32(maxfct)), ctypes.byref(ctypes.c_int32(1)),
                        ctypes.byref(ctypes.c_int32(mtype)), ctypes.byref(ctypes.c_int32(-1)),
                        ctypes.byref(ctypes.c_int32(n)), vp,
                        ia.ctypes.data_as(i32), ja.ctypes.data_as(i32),
                        ps.perm.ctypes.data_as(i32), ctypes.byref(ctypes.c_int32(1)),
                        ps.iparm.ctypes.data_as(i32), ctypes.byref(ctypes.c_int32(0)),
                        vp, vp, ctypes.byref(err))

    def factor(self, data: Array, mnum: int = 1) -> tuple[bool, int]:
        """Numeric factorisation of ``data`` into factor ``mnum`` (the analysis first,
        once for all factors): (positive definite, number of perturbed pivots)."""
        self._data[mnum - 1] = data
        z = np.zeros(self.n)
        if not self.analysed:
            self._call(11, z, 1)
            self.analysed = True
            mf = int(self.ps.iparm[18])  # iparm(19): MFLOPS of the factorisation
            self.flops = 1e6 * mf if mf > 0 else np.inf
        self._call(22, z, mnum)
        iparm = self.ps.iparm
        return int(iparm[22]) == 0, int(iparm[13])  # iparm(23) negative pivots, (14) perturbed

    def pivots(self, mnum: int = 1) -> Array:
        """(n,) the diagonal of factor ``mnum`` (``pardiso_getdiag``, iparm(56) = 1)."""
        import ctypes

        df, da, err = np.zeros(self.n), np.zeros(self.n), ctypes.c_int32(0)
        self.ps.libmkl.pardiso_getdiag(
            self.ps.pt.ctypes.data_as(ctypes.c_void_p), df.ctypes.data_as(ctypes.c_void_p),
            da.ctypes.data_as(ctypes.c_void_p), ctypes.byref(ctypes.c_int32(mnum)),
            ctypes.byref(err))
        if err.value != 0:
            raise RuntimeError(f"pardiso_getdiag error {err.value}")
        return df

    def solver(self, mnum: int) -> Callable[[Array], Array]:
        """``solve(b)``: K x = b for (n,) or (n, k) ``b`` on factor ``mnum``."""
        def solve(b: Array) -> Array:
            with blas_threads(BLAS_THREADS):
                x = self._call(33, np.asarray(b, dtype=float), mnum)
            return x.reshape(b.shape)
        return solve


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
        self.rows, self.cols = r, c
        self._nd: NDArray[np.int64] | None = None  # METIS ordering (superlu-nd), once
        # PARDISO: per mtype (2 Cholesky, -2 indefinite) one handle, i.e. one analysis,
        # with a numeric factor per buffer slot; the slots whose last tangent was indefinite
        self._pardiso: dict[int, _Pardiso] = {}
        self._mnum: dict[str, int] = {}
        self.indefinite: set[str] = set()

    def nd_perm(self) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """The nested-dissection ordering and its inverse, computed on first use."""
        if self._nd is None:
            self._nd = nested_dissection(self.rows, self.cols, self.n)
            self._nd_inv = np.empty(self.n, dtype=np.int64)
            self._nd_inv[self._nd] = np.arange(self.n)
        return self._nd, self._nd_inv

    def pardiso(self, reuse: bool | str, mtype: int = PARDISO_SPD) -> tuple[_Pardiso, int]:
        """The PARDISO handle of matrix type ``mtype`` and factor number of buffer slot
        ``reuse``: every slot of the pattern shares the handle's symbolic analysis (up to
        ``_Pardiso.MAXFCT`` slots; False, or a slot beyond them, gets a fresh handle)."""
        if reuse is not False:
            if mtype not in self._pardiso:
                self._pardiso[mtype] = _Pardiso(self.rows, self.cols, self.n, mtype)
            key = str(reuse)
            if key not in self._mnum and len(self._mnum) < _Pardiso.MAXFCT:
                self._mnum[key] = len(self._mnum) + 1
            if key in self._mnum:
                return self._pardiso[mtype], self._mnum[key]
        return _Pardiso(self.rows, self.cols, self.n, mtype), 1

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
        cost more than PROBE_FLOPS (up to BAND_MAX_FLOPS and BAND_MAX_BYTES), banded and
        the best installed sparse route (:func:`sparse_route`) are timed on the first
        matrix and the faster is kept for the pattern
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
        return "dense" if dense <= DENSE_MAX_FLOPS else sparse_route()


def factorize_data(asm: SparseAssembler, data: Array, what: str = "tangent stiffness",
                   rcond: float = 1e-13, method: str = "auto",
                   reuse_buffer: bool | str = False) -> Factorization:
    """Factorise the symmetric matrix given by its upper-triangle ``data`` on ``asm``.

    ``method``: "dense" (LAPACK Cholesky, LU if not positive definite), "banded"
    (LAPACK banded Cholesky on a bandwidth-reducing ordering computed once; SuperLU
    if not positive definite), "superlu", "superlu-nd" (SuperLU on a METIS nested
    dissection computed once; needs pymetis), "pardiso" (MKL PARDISO, symmetric
    indefinite, the analysis once per pattern; needs pypardiso; a tangent with
    perturbed pivots goes to SuperLU, which tests the pivot ratio), or "auto" (the
    cheapest by flop count:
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
    fac = _factorize_auto(lay, asm, data, what, rcond, method, reuse_buffer)
    fac.matvec = _extended_matvec(lambda: asm.csc(data))  # for solve(refine=k)
    return fac


def _factorize_auto(lay: _Layouts, asm: SparseAssembler, data: Array, what: str,
                    rcond: float, method: str, reuse_buffer: bool | str) -> Factorization:
    """:func:`_factorize` with the method, or the probe of ``method="auto"``."""
    with blas_threads(BLAS_THREADS):
        if method != "probe":
            return _factorize(lay, asm, data, what, rcond, method, reuse_buffer)
        route = sparse_route()
        if route == "pardiso":  # PARDISO counts its factorisation flops in the analysis
            pd, _ = lay.pardiso(reuse_buffer)
            fp = _factorize(lay, asm, data, what, rcond, route, reuse_buffer)
            if fp.method == "pardiso" and lay.n * lay.kd**2 > PROBE_SKIP_RATIO * pd.flops:
                lay.choice, lay.probe_s = "pardiso", {}
                return fp  # banded would cost PROBE_SKIP_RATIO x more flops: not timed
        t0 = time.perf_counter()
        fb = _factorize(lay, asm, data, what, rcond, "banded", reuse_buffer)
        t1 = time.perf_counter()
        if fb.method != "banded-cholesky":  # not positive definite: it was SuperLU anyway
            lay.choice = "superlu"
            return fb
        # (PARDISO: its once-per-pattern analysis was done by fp above, not timed here)
        fs = _factorize(lay, asm, data, what, rcond, route, reuse_buffer)
        t2 = time.perf_counter()
        tb, ts = t1 - t0, t2 - t1
        if ts < tb < 2.0 * ts:  # close: time banded again on its now allocated buffer
            fb = _factorize(lay, asm, data, what, rcond, "banded", reuse_buffer)
            tb = min(tb, time.perf_counter() - t2)
        lay.probe_s = {"banded": tb, route: ts}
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
    if method == "superlu-nd":
        perm, ip = lay.nd_perm()
        K = asm.csc(data)[perm][:, perm].tocsc()
        fac = factorize(K, what, rcond, permc_spec="NATURAL")  # the ND order as given
        fac.method = "superlu-nd"
        inner = fac._solve
        fac._solve = lambda b: inner(b[perm])[ip]
        return fac
    if method == "pardiso":
        # Cholesky first (mtype 2, 0.29 against 0.42 s indefinite on the 3-layer tangent):
        # a tangent that is not positive definite stops it with error -4 and is factorised
        # indefinite (mtype -2), as is the next tangent of the same slot, until one is
        # positive definite again
        key = str(reuse)
        for mtype in (PARDISO_SPD, PARDISO_INDEFINITE):
            if mtype == PARDISO_SPD and key in lay.indefinite:
                continue
            pd, mnum = lay.pardiso(reuse, mtype)
            if not pd.diag_ok:  # PARDISO needs every diagonal entry stored
                return factorize(asm.csc(data), what, rcond)
            with blas_threads(BLAS_THREADS):
                try:
                    pos_def, perturbed = pd.factor(data, mnum)
                    _check_pivots(pd.pivots(mnum), what, rcond)  # a mechanism: tiny pivots
                except RuntimeError:
                    if mtype == PARDISO_SPD and pd.error == -4:  # not positive definite
                        lay.indefinite.add(key)
                        continue
                    perturbed, pos_def = 1, False
            if mtype == PARDISO_INDEFINITE and pos_def:
                lay.indefinite.discard(key)
            break
        if perturbed:  # tiny pivots perturbed: near-singular; SuperLU tests the pivot ratio
            fac = factorize(asm.csc(data), what, rcond)
            fac.positive_definite = False
            return fac
        return Factorization("pardiso", pd.solver(mnum), pos_def)
    raise ValueError(f"method = {method!r} must be one of {', '.join(METHODS)}")


def _threaded(fn: Callable[[Array], Array]) -> Callable[[Array], Array]:
    def run(b: Array) -> Array:
        """``fn(b)`` with single-threaded BLAS."""
        with blas_threads(BLAS_THREADS):
            return fn(b)
    return run


_potrf, _potrs, _getrf, _getrs, _pbtrf, _pbtrs = get_lapack_funcs(
    ("potrf", "potrs", "getrf", "getrs", "pbtrf", "pbtrs"), dtype=np.float64)
