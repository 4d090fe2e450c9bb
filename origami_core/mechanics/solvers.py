"""Equilibrium solvers: linear statics, Newton equilibrium and MGDCM path following.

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

The factorisations are those of :mod:`.linalg`; one MGDCM run is a :class:`_MGDCM`
(path state, predictor, step control, corrector).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..threads import blas_threads
from ..validation import ConvergenceError
from .linalg import BLAS_THREADS, Factorization, SingularStiffnessError, factorize_data
from .model import BarHingeModel, SparseAssembler

__all__ = ["ConvergenceError", "SingularStiffnessError", "solve_linear", "newton", "NewtonInfo",
           "mgdcm", "PathResult"]

Array = NDArray[np.float64]


def solve_linear(model: BarHingeModel, free: NDArray[np.bool_], F: Array,
                 method: str = "auto", refine: int = 0) -> Array:
    """Nodal displacements (n_dof, k) of the linear problem K u = F at the reference state.

    ``F`` is (n_dof,) or (n_dof, k) (several load cases share one factorisation);
    ``refine``: steps of iterative refinement (:meth:`~.linalg.Factorization.solve`), so
    that every ``method`` gives the same u to ~1e-13 instead of ~cond(K) eps.
    """
    _, data, asm = model.force_and_tangent_data(model.X0, free, geometric=False)
    lu = factorize_data(asm, data, "stiffness", method=method)
    F = np.asarray(F, dtype=float)
    rhs = F[free] if F.ndim == 1 else F[free, :]
    u = np.zeros(F.shape)
    u[free] = lu.solve(rhs, refine=refine)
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
    with blas_threads(BLAS_THREADS):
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
    ``t_factor_s``, ``t_solve_s``, ``t_force_s``, ``cuts`` (step halvings), ``jumps``
    (increments rejected by ``max_jump``), ``flips`` (increments that converged only with
    the other load-step sign, ``max_jump`` set), ``method``, ``corrector``.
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
        """Number of converged increments (the start state not counted)."""
        return int(self.lam.size - 1)

    @property
    def total_iterations(self) -> int:
        """Corrector iterations summed over the path."""
        return int(self.iterations.sum())


def mgdcm(model: BarHingeModel, free: NDArray[np.bool_],
          load: Callable[[Array, Array | None], Array], n_steps: int = 200,
          lam0: float = 0.2, tol: float = 1e-6, max_iter: int = 30, max_cuts: int = 6,
          stop: Callable[[Array, float], bool] | None = None,
          record: Callable[[Array], dict[str, float]] | None = None,
          on_failure: str = "raise", x0: Array | None = None, method: str = "auto",
          target_iter: int | None = None, max_growth: float = 2.0,
          corrector: str = "newton", refresh_rate: float = 0.5,
          max_jump: float | None = None) -> PathResult:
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
    max_jump : None (no check) or the largest accepted ratio |x - x_pred| / |x_pred - x_k|
        of the corrector's total correction to the predicted step (2-norms over all DOFs).
        A corrector that wanders further before it converges has usually found another
        equilibrium branch (near a bifurcation or after a snap-back, where the GSP sign
        can be wrong for one increment): the increment is rejected like a failed one and
        retried with half the step (counted in ``stats["jumps"]``).  With ``max_jump`` set,
        an increment
        that fails every halving is retried once with the other sign of the load step
        (a limit point the GSP sign test missed; ``stats["flips"]``).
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
    if max_jump is not None and not max_jump > 0.0:
        raise ValueError(f"max_jump = {max_jump} must be > 0 or None")
    with blas_threads(BLAS_THREADS):
        return _MGDCM(model, free, load, lam0=lam0, tol=tol, max_iter=max_iter,
                      max_cuts=max_cuts, record=record, x0=x0, method=method,
                      target_iter=target_iter, max_growth=max_growth,
                      modified=corrector == "modified", refresh_rate=refresh_rate,
                      max_jump=max_jump).run(n_steps, stop, on_failure)


class _MGDCM:
    """One MGDCM run of :func:`mgdcm`: the path state and the steps of an increment.

    State: the converged point (``x``, ``lam``), the path so far, the solver statistics
    ``stats`` and, for the step control, the first predictor of the path ``uP11``, that
    of the last increment ``uP_prev``, the load sign and the step scale.  An increment
    is :meth:`predictor` (one factorisation, two solves), :meth:`load_step` (the GSP
    step, halved per cut) and :meth:`corrector` (iterations orthogonal to the first
    predictor); :meth:`accept` moves the state on.  The evaluations (:meth:`tangent`,
    :meth:`force`, :meth:`factor`, :meth:`solve`) count and time themselves.
    """

    def __init__(self, model: BarHingeModel, free: NDArray[np.bool_],
                 load: Callable[[Array, Array | None], Array], *, lam0: float, tol: float,
                 max_iter: int, max_cuts: int,
                 record: Callable[[Array], dict[str, float]] | None, x0: Array | None,
                 method: str, target_iter: int | None, max_growth: float, modified: bool,
                 refresh_rate: float, max_jump: float | None = None) -> None:
        self.t_start = time.perf_counter()
        self.model, self.free, self.load = model, free, load
        self.lam0, self.tol, self.max_iter, self.max_cuts = lam0, tol, max_iter, max_cuts
        self.record, self.method = record, method
        self.target_iter, self.max_growth = target_iter, max_growth
        self.modified, self.refresh_rate = modified, refresh_rate
        self.max_jump = max_jump
        self.x = (model.X0 if x0 is None else x0).copy()
        self.lam = 0.0
        self.lams, self.xs, self.its, self.ress = [0.0], [self.x.copy()], [0], [0.0]
        self.recs: dict[str, list[float]] = {}
        if record is not None:
            for k, v in record(self.x).items():
                self.recs[k] = [v]
        self.stats = dict(assemblies=0, tangents=0, cholesky=0, forces=0, refreshes=0,
                          rejected=0, t_assembly_s=0.0, t_factor_s=0.0, t_solve_s=0.0,
                          t_force_s=0.0, cuts=0, jumps=0, flips=0, method="",
                          corrector="modified" if modified else "newton")
        # modified corrector: last measured costs [s] of a force evaluation, a chord step
        # (force + solve) and a fresh Newton step (assembly + factorisation + solves)
        self.cost = dict(force=0.0, chord=0.0, fresh=np.inf, assembly=0.0)
        self.pred_chord_wait = 0  # increments left before the predictor's chord is tried again
        self.last = None  # (f_int, tangent data, assembler) at the last converged state
        self.uP11: Array | None = None  # predictor of the very first increment
        self.uP_prev: Array | None = None  # first predictor of the last increment
        self.sign = 1.0
        self.dx_prev: Array | None = None
        self.step_scale = 1.0

    # ------------------------------------------------------------ evaluations
    def tangent(self, xk: Array) -> tuple[Array, Array, SparseAssembler]:
        """Internal force on the free DOFs [N] and the tangent data at ``xk``."""
        t0 = time.perf_counter()
        f, data, asm = self.model.force_and_tangent_data(xk, self.free)
        self.cost["assembly"] = time.perf_counter() - t0
        self.stats["t_assembly_s"] += self.cost["assembly"]
        self.stats["assemblies"] += 1
        return f[self.free], data, asm

    def force(self, xk: Array) -> Array:
        """Internal force on the free DOFs [N] at ``xk`` (no tangent)."""
        t0 = time.perf_counter()
        f = self.model.force(xk)[self.free]
        self.cost["force"] = time.perf_counter() - t0
        self.stats["t_force_s"] += self.cost["force"]
        self.stats["forces"] += 1
        return f

    def factor(self, data: Array, asm: SparseAssembler, slot: str) -> Factorization:
        """Factorise tangent data in the buffer ``slot`` ("predictor" or "corrector")."""
        t1 = time.perf_counter()
        fac = factorize_data(asm, data, method=self.method, reuse_buffer=slot)
        self.stats["t_factor_s"] += time.perf_counter() - t1
        self.stats["tangents"] += 1
        self.stats["cholesky"] += bool(fac.positive_definite)
        self.stats["method"] = fac.method
        return fac

    def solve(self, fac: Factorization, *rhs: Array) -> Array:
        """Solutions (n_free, len(rhs)) of the factorised tangent for the right-hand sides."""
        t2 = time.perf_counter()
        sol = fac.solve(np.column_stack(rhs))
        self.stats["t_solve_s"] += time.perf_counter() - t2
        return sol

    # ------------------------------------------------------------ one increment
    def predictor(self, P: Array) -> tuple[Factorization, Array, Array]:
        """Factorisation and solutions (u_P, u_R) at the converged state: K u_P = P,
        K u_R = lam P - f_int (the converged state's tangent; K does not depend on P)."""
        if self.last is None:
            f_last, data0, asm = self.tangent(self.x)
        else:
            f_last, data0, asm = self.last
        t_f = time.perf_counter()
        fac0 = self.factor(data0, asm, "predictor")
        sol = self.solve(fac0, P, self.lam * P - f_last)  # serves every step halving
        if not np.isfinite(self.cost["fresh"]):  # until a corrector's fresh step is measured
            self.cost["fresh"] = time.perf_counter() - t_f + self.cost["assembly"]
        self.pred_chord_wait = max(self.pred_chord_wait - 1, 0)
        return fac0, sol[:, 0], sol[:, 1]

    def load_step(self, uP: Array, cut: int, sign_test: bool = True) -> float:
        """The load increment dlam of the first iteration (Yang & Shieh's GSP step).

        dlam = +- lam0 sqrt(|GSP|) / 2^cut, GSP = (u_P^1 . u_P^1) / (u_P^{k-1} . u_P^k);
        the sign flips where GSP < 0 (past a limit point) unless ``sign_test`` is False.
        """
        if self.uP11 is None:
            gsp = 1.0
        else:
            gsp = float(self.uP11 @ self.uP11) / float(self.uP_prev @ uP)
            if gsp < 0 and cut == 0 and sign_test:
                self.sign = -self.sign
        return self.sign * self.lam0 * self.step_scale * np.sqrt(abs(gsp)) / 2.0**cut

    def _chords_too_slow(self, rho: float, res: float, it: int) -> bool:
        """A chord step that contracted the residual by ``rho`` is followed by a fresh
        tangent: past the contraction ``refresh_rate`` or ``max_iter // 2`` iterations, or
        where log(tol / res) / log(rho) more chords cost more than one fresh step."""
        return bool(rho > self.refresh_rate or it > self.max_iter // 2
                    or np.log(self.tol / res) / np.log(rho) * self.cost["chord"]
                    > self.cost["fresh"])

    def corrector(self, P: Array, fac0: Factorization, uP0: Array, uR0: Array, dlam: float
                  ) -> tuple[bool, Array, float, Array, float, int]:
        """Iterate from the predicted point to equilibrium.

        Iteration j > 1: dlam = -(u_P^{k,1} . u_R) / (u_P^{k,1} . u_P), du = dlam u_P + u_R.
        Returns (converged, x, lam, u_P^{k,1}, relative residual, last iteration index).
        """
        model, free = self.model, self.free
        uP, uR = uP0, uR0
        uP1 = uP.copy()
        lam_k = self.lam
        lam_k += dlam
        dx = np.zeros(model.n_dof)
        dx[free] = dlam * uP + uR
        xk = self.x + dx.reshape(-1, 3)
        x_pred, step = xk.copy(), float(np.linalg.norm(dx))
        res = np.inf
        fac = fac0  # modified corrector: the factorisation in use (u_P is its)
        chord_from = None  # (xk, lam_k, R, res) before the last chord step
        it = 1
        for it in range(2, self.max_iter + 2):
            if self.modified:
                f_k = self.force(xk)
                data = None
            else:
                f_k, data, asm = self.tangent(xk)
            R = lam_k * P - f_k
            res = np.linalg.norm(R) / max(abs(lam_k) * np.linalg.norm(P), 1e-300)
            if res < self.tol and it > 2 or res < 1e-3 * self.tol:
                if self.max_jump is not None and self._jumped(xk, x_pred, step):
                    self.stats["jumps"] += 1  # converged on another branch: reject, halve
                    return False, xk, lam_k, uP1, res, it
                if data is None:
                    f_k, data, asm = self.tangent(xk)
                self.last = (f_k, data, asm)
                return True, xk, lam_k, uP1, res, it
            fresh = not self.modified
            if chord_from is not None:  # judge the last chord step
                rho = res / chord_from[3]
                if not rho < 1.0:  # no progress (or NaN): undo it, fresh tangent there
                    xk, lam_k, R, res = chord_from
                    self.stats["rejected"] += 1
                    fresh = True
                    if it == 3:  # the predictor's chord: skip it for a while
                        self.pred_chord_wait = 8
                elif self._chords_too_slow(rho, res, it):
                    fresh = True  # chords too slow for their cost: fresh tangent here
            elif self.modified and it == 2 and self.pred_chord_wait > 0:
                fresh = True
            chord_from = None
            try:
                if fresh:
                    t_f = time.perf_counter()
                    if data is None:
                        _, data, asm = self.tangent(xk)
                        self.stats["refreshes"] += 1
                    fac = self.factor(data, asm, "corrector")
                    sol = self.solve(fac, P, R)
                    uP, uR = sol[:, 0], sol[:, 1]
                    self.cost["fresh"] = time.perf_counter() - t_f
                else:  # chord: the factorisation in use, only the residual is new
                    chord_from = (xk, lam_k, R, res)
                    t_c = time.perf_counter()
                    uR = self.solve(fac, R)[:, 0]
                    self.cost["chord"] = time.perf_counter() - t_c + self.cost["force"]
            except ValueError:
                break
            dl = -float(uP1 @ uR) / float(uP1 @ uP)
            lam_k += dl
            dx[:] = 0.0
            dx[free] = dl * uP + uR
            xk = xk + dx.reshape(-1, 3)
            if not np.all(np.isfinite(xk)):
                break
        return False, xk, lam_k, uP1, res, it

    def _jumped(self, xk: Array, x_pred: Array, step: float) -> bool:
        """The converged point ``xk`` is off the traced branch: the corrector moved it
        more than ``max_jump`` times the predicted ``step`` from the predicted point
        ``x_pred``.  (A test on the increment turning back against the previous one was
        tried and dropped: the E = 0.8 E0 eta = 90 deg path turns sharply at its second
        limit point, theta = 53 deg, and no step halving then passes it.)"""
        return bool(np.linalg.norm(xk - x_pred) > self.max_jump * step)

    def accept(self, xk: Array, lam_k: float, uP1: Array, res: float, it: int,
               cut: int) -> None:
        """Move the state to the converged point of an increment and record it."""
        if self.uP11 is None:
            self.uP11 = uP1
        self.uP_prev = uP1
        self.dx_prev = xk - self.x
        self.x, self.lam = xk, lam_k
        self.lams.append(self.lam)
        self.xs.append(self.x.copy())
        self.its.append(it - 1)
        self.ress.append(res)
        if self.target_iter is not None:
            # keep the halved step for the next increment if this one needed cuts
            self.step_scale *= (min(self.max_growth, np.sqrt(self.target_iter / max(it - 1, 1)))
                                / 2.0**cut)
        if self.record is not None:
            for name, v in self.record(self.x).items():
                self.recs.setdefault(name, []).append(v)

    # ------------------------------------------------------------ the path
    def run(self, n_steps: int, stop: Callable[[Array, float], bool] | None,
            on_failure: str) -> PathResult:
        """Trace ``n_steps`` increments (or until ``stop``); see :func:`mgdcm`."""
        free = self.free
        message, converged = f"completed {n_steps} increments", True
        res = np.inf
        k = 0
        while k < n_steps:
            k += 1
            P = np.asarray(self.load(self.x, self.dx_prev), dtype=float).ravel()[free]
            fac0, uP0, uR0 = self.predictor(P)
            ok = False
            for cut in range(self.max_cuts + 1):
                dlam = self.load_step(uP0, cut)
                ok, xk, lam_k, uP1, res, it = self.corrector(P, fac0, uP0, uR0, dlam)
                if ok:
                    break
                self.stats["cuts"] += 1
            if not ok and self.max_jump is not None and self.uP11 is not None:
                # near a limit point the GSP sign test can miss the sign change of the
                # load step: try the other sign once (max_jump rejects a landing on
                # another branch)
                self.sign = -self.sign
                for cut in range(self.max_cuts + 1):
                    dlam = self.load_step(uP0, cut, sign_test=False)
                    ok, xk, lam_k, uP1, res, it = self.corrector(P, fac0, uP0, uR0, dlam)
                    if ok:
                        self.stats["flips"] += 1
                        break
                    self.stats["cuts"] += 1
                if not ok:
                    self.sign = -self.sign
            if not ok:
                message = (f"increment {k} did not converge after {self.max_cuts} step "
                           f"halvings (relative residual {res:.2e} > tol {self.tol:g})")
                if on_failure == "raise":
                    raise ConvergenceError("MGDCM: " + message)
                converged = False
                break
            self.accept(xk, lam_k, uP1, res, it, cut)
            if stop is not None and stop(self.x, self.lam):
                message = f"stopped by the stop condition after {k} increments"
                break
        return PathResult(lam=np.array(self.lams), x=np.array(self.xs),
                          iterations=np.array(self.its), residuals=np.array(self.ress),
                          wall_s=time.perf_counter() - self.t_start, converged=converged,
                          message=message,
                          records={k_: np.array(v) for k_, v in self.recs.items()},
                          stats=self.stats)
