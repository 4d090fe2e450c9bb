"""Solvers: linear statics, Newton equilibrium and MGDCM path following.

MGDCM (modified generalized displacement control; Yang & Shieh, AIAA J. 28
(1990) 2110; Leon, Paulino, Pereira, Menezes & Lages, "A unified library of
nonlinear solution schemes", Appl. Mech. Rev. 64 (2011) 040803; Leon et al.,
Mech. Res. Commun. 56 (2014) 123, as used by Tu & Filipov).  At increment k,
iteration j, with tangent K, reference load P and residual R = lam P - f_int:

    K u_P = P,  K u_R = R,   du = dlam u_P + u_R
    j = 1:  dlam = +- lam0 sqrt(|GSP|),  GSP = (u_P^1 . u_P^1) / (u_P^{k-1} . u_P^k)
            (lam0 the initial load factor, 0.2 in the paper; the sign flips
            when GSP < 0, i.e. past a limit point)
    j > 1:  dlam = -(u_P^{k,1} . u_R) / (u_P^{k,1} . u_P)

The constraint of the corrector keeps the iterations orthogonal to the first
predictor of the increment (the "modified" form).  One factorisation
per iteration serves both right-hand sides.  An increment that fails to
converge is retried with half the step (``max_cuts`` times), then the solver
raises :class:`ConvergenceError` naming the increment, or stops and reports it.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray
from scipy.linalg import get_lapack_funcs
from scipy.sparse.csgraph import reverse_cuthill_mckee

from ..validation import ConvergenceError, ParameterError
from .model import BarHingeModel, SparseAssembler, held_blas

__all__ = ["ConvergenceError", "SingularStiffnessError", "factorize", "factorize_data",
           "Factorization", "solve_linear", "newton", "mgdcm", "PathResult"]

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
    with held_blas(BLAS_THREADS):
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
        with held_blas(BLAS_THREADS):
            return fn(b)
    return run


_potrf, _potrs, _getrf, _getrs, _pbtrf, _pbtrs = get_lapack_funcs(
    ("potrf", "potrs", "getrf", "getrs", "pbtrf", "pbtrs"), dtype=np.float64)


def solve_linear(model: BarHingeModel, free: NDArray[np.bool_], F: Array,
                 method: str = "auto") -> Array:
    """Nodal displacements (n_dof, k) of the linear problem K u = F at the reference state.

    ``F`` is (n_dof,) or (n_dof, k) (several load cases share one factorisation).
    """
    _, data, asm = model.force_and_tangent_data(model.X0, free, geometric=False)
    lu = factorize_data(asm, data, "stiffness", method=method)
    F = np.asarray(F, dtype=float)
    rhs = F[free] if F.ndim == 1 else F[free, :]
    u = np.zeros(F.shape)
    u[free] = lu.solve(rhs)
    return u


@dataclass
class NewtonInfo:
    iterations: int
    residual: float
    wall_s: float


def newton(model: BarHingeModel, free: NDArray[np.bool_], f_ext: Array,
           x0: Array | None = None, tol: float = 1e-9, max_iter: int = 50,
           method: str = "auto") -> tuple[Array, NewtonInfo]:
    """Full Newton for ``f_int(x) = f_ext`` on the free DOFs.

    Returns the coordinates (n_nodes, 3) and the iteration count, the final
    relative residual ``|f_ext - f_int| / max(|f_ext|, f_scale)`` and wall time.
    Raises ConvergenceError after ``max_iter`` iterations.  ``method``: the
    factorisation (:func:`factorize_data`).
    """
    t0 = time.perf_counter()
    x = (model.X0 if x0 is None else x0).copy()
    f_ext = np.asarray(f_ext, dtype=float).ravel()
    scale = max(np.linalg.norm(f_ext[free]), 1e-300)
    with held_blas(BLAS_THREADS):
        for it in range(1, max_iter + 1):
            f, data, asm = model.force_and_tangent_data(x, free)
            R = (f_ext - f)[free]
            res = np.linalg.norm(R) / scale
            if res < tol:
                return x, NewtonInfo(it - 1, float(res), time.perf_counter() - t0)
            du = np.zeros(model.n_dof)
            du[free] = factorize_data(asm, data, method=method, reuse_buffer=True).solve(R)
            x = x + du.reshape(-1, 3)
            if not np.all(np.isfinite(x)):
                raise ConvergenceError(
                    f"Newton diverged at iteration {it} (non-finite coordinates)")
    raise ConvergenceError(f"Newton did not converge in {max_iter} iterations "
                           f"(relative residual {res:.2e} > tol {tol:g})")


@dataclass
class PathResult:
    """An equilibrium path: load factors, coordinates and solver statistics per increment.

    ``iterations[k]``: corrector iterations of increment k (with the Newton corrector
    each one tangent assembly + factorisation + solve; the predictor is one more).
    ``stats``: totals over the path: ``assemblies`` (force + tangent), ``tangents``
    (factorisations, each with its solves), ``cholesky`` (of which positive definite),
    ``forces`` (force-only evaluations of the modified corrector), ``refreshes``
    (its fresh tangents), ``rejected`` (its undone chord steps), ``t_assembly_s``,
    ``t_factor_s``, ``t_solve_s``, ``t_force_s``, ``cuts`` (step halvings), ``method``,
    ``corrector``.
    """

    lam: Array
    x: Array  # (n_inc + 1, n_nodes, 3)
    iterations: NDArray[np.int64]
    residuals: Array
    wall_s: float
    converged: bool
    message: str
    records: dict[str, Array] = field(default_factory=dict)
    stats: dict = field(default_factory=dict)

    @property
    def n_increments(self) -> int:
        return int(self.lam.size - 1)

    @property
    def total_iterations(self) -> int:
        return int(self.iterations.sum())


def mgdcm(model: BarHingeModel, free: NDArray[np.bool_],
          load: Callable[[Array, Array | None], Array], n_steps: int = 200,
          lam0: float = 0.2, tol: float = 1e-6, max_iter: int = 30, max_cuts: int = 6,
          stop: Callable[[Array, float], bool] | None = None,
          record: Callable[[Array], dict[str, float]] | None = None,
          on_failure: str = "raise", x0: Array | None = None, method: str = "auto",
          target_iter: int | None = None, max_growth: float = 2.0,
          corrector: str = "newton", refresh_rate: float = 0.5) -> PathResult:
    """Trace the equilibrium path of ``model`` under a proportional load by MGDCM.

    Parameters
    ----------
    model, free : the model and its free-DOF mask.
    load : ``load(x, dx_prev) -> P`` the reference load (n_dof,) [N] at the start of
        each increment; ``dx_prev`` is the last converged increment of the
        coordinates (None at the first), for follower loads.
    n_steps : number of increments.
    lam0 : initial load factor (paper: 0.2).
    tol : convergence on ``|R| / |lam P|`` (free DOFs).
    max_iter, max_cuts : iterations per increment; step halvings before giving up.
    stop : ``stop(x, lam) -> bool`` ends the path early (e.g. at a fold angle).
    record : ``record(x) -> {name: value}`` stored per increment.
    on_failure : "raise" (ConvergenceError) or "stop" (return the path so far,
        ``converged=False`` and the reason in ``message``).
    method : factorisation of the tangent (:func:`factorize_data`).
    target_iter : None (the plain GSP step of Yang & Shieh) or a desired number of
        corrector iterations: the step is then also scaled by
        ``sqrt(target_iter / iterations of the last increment)`` (at most
        ``max_growth`` per increment), so easy stretches take longer steps.
    corrector : "newton" (a fresh tangent, assembled and factorised, every corrector
        iteration) or "modified" (chord steps: the factorisation in use, first the
        predictor's, serves the next corrector step and only the internal force is
        evaluated).  A chord step that does not reduce the residual is undone and
        replaced by a Newton step with a fresh tangent where it started (after such a
        failure of the predictor's chord the next 8 increments start with a Newton
        step); one that reduces it by a ratio rho is kept, and chords continue while
        rho <= ``refresh_rate`` and the number of chords still needed at that rate,
        log(tol / res) / log(rho), times the measured cost of a chord step stays below
        the measured cost of a fresh Newton step, and for at most ``max_iter // 2``
        iterations; else a fresh tangent at the current point.  Both correctors solve
        the same constraint (corrector orthogonal to the increment's first predictor),
        so they converge to the same points within
        ``tol``; the converged state's tangent is assembled for the next predictor in
        both.  Chord steps pay off where a factorisation costs many force evaluations.
    refresh_rate : see ``corrector``; in (0, 1).
    """
    if on_failure not in ("raise", "stop"):
        raise ValueError(f"on_failure = {on_failure!r} must be 'raise' or 'stop'")
    if lam0 <= 0 or not np.isfinite(lam0):
        raise ValueError(f"lam0 = {lam0} must be > 0")
    if target_iter is not None and target_iter < 1:
        raise ValueError(f"target_iter = {target_iter} must be >= 1 or None")
    if corrector not in ("newton", "modified"):
        raise ValueError(f"corrector = {corrector!r} must be 'newton' or 'modified'")
    if not 0.0 < refresh_rate < 1.0:
        raise ValueError(f"refresh_rate = {refresh_rate} must be in (0, 1)")
    with held_blas(BLAS_THREADS):
        return _mgdcm(model, free, load, n_steps, lam0, tol, max_iter, max_cuts, stop,
                      record, on_failure, x0, method, target_iter, max_growth,
                      corrector == "modified", refresh_rate)


def _mgdcm(model, free, load, n_steps, lam0, tol, max_iter, max_cuts, stop, record,
           on_failure, x0, method, target_iter, max_growth, modified, refresh_rate
           ) -> PathResult:
    t_start = time.perf_counter()
    x = (model.X0 if x0 is None else x0).copy()
    lam = 0.0
    lams, xs, its, ress = [0.0], [x.copy()], [0], [0.0]
    recs: dict[str, list[float]] = {}
    if record is not None:
        for k, v in record(x).items():
            recs[k] = [v]
    st = dict(assemblies=0, tangents=0, cholesky=0, forces=0, refreshes=0, rejected=0,
              t_assembly_s=0.0, t_factor_s=0.0, t_solve_s=0.0, t_force_s=0.0, cuts=0,
              method="", corrector="modified" if modified else "newton")

    def tangent(xk: Array):
        t0 = time.perf_counter()
        f, data, asm = model.force_and_tangent_data(xk, free)
        cost["assembly"] = time.perf_counter() - t0
        st["t_assembly_s"] += cost["assembly"]
        st["assemblies"] += 1
        return f[free], data, asm

    def force(xk: Array) -> Array:
        t0 = time.perf_counter()
        f = model.force(xk)[free]
        cost["force"] = time.perf_counter() - t0
        st["t_force_s"] += cost["force"]
        st["forces"] += 1
        return f

    def factor(data, asm, slot: str) -> Factorization:
        t1 = time.perf_counter()
        fac = factorize_data(asm, data, method=method, reuse_buffer=slot)
        st["t_factor_s"] += time.perf_counter() - t1
        st["tangents"] += 1
        st["cholesky"] += bool(fac.positive_definite)
        st["method"] = fac.method
        return fac

    def solve(fac: Factorization, *rhs: Array) -> Array:
        t2 = time.perf_counter()
        sol = fac.solve(np.column_stack(rhs))
        st["t_solve_s"] += time.perf_counter() - t2
        return sol

    # modified corrector: last measured costs [s] of a force evaluation, a chord step
    # (force + solve) and a fresh Newton step (assembly + factorisation + solves)
    cost = dict(force=0.0, chord=0.0, fresh=np.inf, assembly=0.0)
    pred_chord_wait = 0  # increments left before the predictor's chord is tried again
    last = None  # (f_int, tangent data, assembler) at the last converged state
    uP11 = None  # predictor of the very first increment
    uP_prev = None
    sign = 1.0
    dx_prev = None
    message, converged = f"completed {n_steps} increments", True
    step_scale = 1.0
    res = np.inf
    it = 1
    k = 0
    while k < n_steps:
        k += 1
        P_full = np.asarray(load(x, dx_prev), dtype=float).ravel()
        P = P_full[free]
        ok = False
        if last is None:
            f_last, data0, asm = tangent(x)
        else:  # the converged state's tangent: the next predictor's (K does not depend on P)
            f_last, data0, asm = last
        t_f = time.perf_counter()
        fac0 = factor(data0, asm, "predictor")
        sol = solve(fac0, P, lam * P - f_last)  # serves every step halving
        if not np.isfinite(cost["fresh"]):  # until a corrector's fresh step is measured
            cost["fresh"] = time.perf_counter() - t_f + cost["assembly"]
        pred_chord_wait = max(pred_chord_wait - 1, 0)
        uP0, uR0 = sol[:, 0], sol[:, 1]
        for cut in range(max_cuts + 1):
            lam_k = lam
            uP, uR = uP0, uR0
            if uP11 is None:
                gsp = 1.0
            else:
                gsp = float(uP11 @ uP11) / float(uP_prev @ uP)
                if gsp < 0 and cut == 0:
                    sign = -sign
            dlam = sign * lam0 * step_scale * np.sqrt(abs(gsp)) / 2.0**cut
            uP1 = uP.copy()
            lam_k += dlam
            dx = np.zeros(model.n_dof)
            dx[free] = dlam * uP + uR
            xk = x + dx.reshape(-1, 3)
            res = np.inf
            fac = fac0  # modified corrector: the factorisation in use (u_P is its)
            chord_from = None  # (xk, lam_k, R, res) before the last chord step
            for it in range(2, max_iter + 2):
                if modified:
                    f_k = force(xk)
                    data = None
                else:
                    f_k, data, asm = tangent(xk)
                R = lam_k * P - f_k
                res = np.linalg.norm(R) / max(abs(lam_k) * np.linalg.norm(P), 1e-300)
                if res < tol and it > 2 or res < 1e-3 * tol:
                    ok = True
                    if data is None:
                        f_k, data, asm = tangent(xk)
                    last = (f_k, data, asm)
                    break
                fresh = not modified
                if chord_from is not None:  # judge the last chord step
                    rho = res / chord_from[3]
                    if not rho < 1.0:  # no progress (or NaN): undo it, fresh tangent there
                        xk, lam_k, R, res = chord_from
                        st["rejected"] += 1
                        fresh = True
                        if it == 3:  # the predictor's chord: skip it for a while
                            pred_chord_wait = 8
                    elif (rho > refresh_rate or it > max_iter // 2
                          or np.log(tol / res) / np.log(rho) * cost["chord"] > cost["fresh"]):
                        fresh = True  # chords too slow for their cost: fresh tangent here
                elif modified and it == 2 and pred_chord_wait > 0:
                    fresh = True
                chord_from = None
                try:
                    if fresh:
                        t_f = time.perf_counter()
                        if data is None:
                            _, data, asm = tangent(xk)
                            st["refreshes"] += 1
                        fac = factor(data, asm, "corrector")
                        sol = solve(fac, P, R)
                        uP, uR = sol[:, 0], sol[:, 1]
                        cost["fresh"] = time.perf_counter() - t_f
                    else:  # chord: the factorisation in use, only the residual is new
                        chord_from = (xk, lam_k, R, res)
                        t_c = time.perf_counter()
                        uR = solve(fac, R)[:, 0]
                        cost["chord"] = time.perf_counter() - t_c + cost["force"]
                except ValueError:
                    break
                dl = -float(uP1 @ uR) / float(uP1 @ uP)
                lam_k += dl
                dx[:] = 0.0
                dx[free] = dl * uP + uR
                xk = xk + dx.reshape(-1, 3)
                if not np.all(np.isfinite(xk)):
                    break
            if ok:
                break
            st["cuts"] += 1
        if not ok:
            message = (f"increment {k} did not converge after {max_cuts} step halvings "
                       f"(relative residual {res:.2e} > tol {tol:g})")
            if on_failure == "raise":
                raise ConvergenceError("MGDCM: " + message)
            converged = False
            break
        if uP11 is None:
            uP11 = uP1
        uP_prev = uP1
        dx_prev = xk - x
        x, lam = xk, lam_k
        lams.append(lam)
        xs.append(x.copy())
        its.append(it - 1)
        ress.append(res)
        if target_iter is not None:
            # keep the halved step for the next increment if this one needed cuts
            step_scale *= min(max_growth, np.sqrt(target_iter / max(it - 1, 1))) / 2.0**cut
        if record is not None:
            for name, v in record(x).items():
                recs.setdefault(name, []).append(v)
        if stop is not None and stop(x, lam):
            message = f"stopped by the stop condition after {k} increments"
            break
    return PathResult(lam=np.array(lams), x=np.array(xs), iterations=np.array(its),
                      residuals=np.array(ress), wall_s=time.perf_counter() - t_start,
                      converged=converged, message=message,
                      records={k_: np.array(v) for k_, v in recs.items()}, stats=st)
