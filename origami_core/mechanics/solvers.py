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
predictor of the increment (the "modified" form).  One sparse LU factorisation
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

from .model import BarHingeModel

__all__ = ["ConvergenceError", "SingularStiffnessError", "factorize", "solve_linear",
           "newton", "mgdcm", "PathResult"]

Array = NDArray[np.float64]


class ConvergenceError(RuntimeError):
    """A Newton or MGDCM iteration did not converge (the message says where and why)."""


class SingularStiffnessError(ValueError):
    """The free-DOF stiffness is singular: a mechanism or rigid motion is left unconstrained."""


def factorize(K: sp.spmatrix, what: str = "stiffness", rcond: float = 1e-13):
    """Sparse LU of ``K`` (SuperLU); raises SingularStiffnessError for a singular K.

    The test is on the pivots: ``min |U_ii| < rcond * max |U_ii|`` means a
    (numerically) zero-energy mode, i.e. an unconstrained mechanism.
    """
    K = sp.csc_matrix(K)
    if not np.all(np.isfinite(K.data)):
        raise ValueError(f"{what} matrix has non-finite entries")
    try:
        lu = spla.splu(K)
    except RuntimeError as exc:
        raise SingularStiffnessError(
            f"{what} matrix is exactly singular ({exc}): a mechanism or rigid-body "
            "motion is not constrained; add supports or lock creases") from exc
    d = np.abs(lu.U.diagonal())
    if d.min() < rcond * d.max():
        raise SingularStiffnessError(
            f"{what} matrix is singular (pivot ratio {d.min() / d.max():.1e} < {rcond:g}): "
            "a mechanism or rigid-body motion is not constrained; add supports or lock creases")
    return lu


def solve_linear(model: BarHingeModel, free: NDArray[np.bool_], F: Array) -> Array:
    """Nodal displacements (n_dof, k) of the linear problem K u = F at the reference state.

    ``F`` is (n_dof,) or (n_dof, k) (several load cases share one factorisation).
    """
    K = model.stiffness(free)
    lu = factorize(K)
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
           x0: Array | None = None, tol: float = 1e-9, max_iter: int = 50
           ) -> tuple[Array, NewtonInfo]:
    """Full Newton for ``f_int(x) = f_ext`` on the free DOFs.

    Returns the coordinates (n_nodes, 3) and the iteration count, the final
    relative residual ``|f_ext - f_int| / max(|f_ext|, f_scale)`` and wall time.
    Raises ConvergenceError after ``max_iter`` iterations.
    """
    t0 = time.perf_counter()
    x = (model.X0 if x0 is None else x0).copy()
    f_ext = np.asarray(f_ext, dtype=float).ravel()
    scale = max(np.linalg.norm(f_ext[free]), 1e-300)
    for it in range(1, max_iter + 1):
        f, K = model.force_and_tangent(x, free)
        R = (f_ext - f)[free]
        res = np.linalg.norm(R) / scale
        if res < tol:
            return x, NewtonInfo(it - 1, float(res), time.perf_counter() - t0)
        du = np.zeros(model.n_dof)
        du[free] = factorize(K, "tangent stiffness").solve(R)
        x = x + du.reshape(-1, 3)
        if not np.all(np.isfinite(x)):
            raise ConvergenceError(f"Newton diverged at iteration {it} (non-finite coordinates)")
    raise ConvergenceError(f"Newton did not converge in {max_iter} iterations "
                           f"(relative residual {res:.2e} > tol {tol:g})")


@dataclass
class PathResult:
    """An equilibrium path: load factors, coordinates and solver statistics per increment."""

    lam: Array
    x: Array  # (n_inc + 1, n_nodes, 3)
    iterations: NDArray[np.int64]
    residuals: Array
    wall_s: float
    converged: bool
    message: str
    records: dict[str, Array] = field(default_factory=dict)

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
          on_failure: str = "raise", x0: Array | None = None) -> PathResult:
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
    """
    if on_failure not in ("raise", "stop"):
        raise ValueError(f"on_failure = {on_failure!r} must be 'raise' or 'stop'")
    if lam0 <= 0 or not np.isfinite(lam0):
        raise ValueError(f"lam0 = {lam0} must be > 0")
    t_start = time.perf_counter()
    x = (model.X0 if x0 is None else x0).copy()
    lam = 0.0
    lams, xs, its, ress = [0.0], [x.copy()], [0], [0.0]
    recs: dict[str, list[float]] = {}
    if record is not None:
        for k, v in record(x).items():
            recs[k] = [v]
    uP11 = None  # predictor of the very first increment
    uP_prev = None
    sign = 1.0
    dx_prev = None
    message, converged = f"completed {n_steps} increments", True
    step_scale = 1.0
    k = 0
    while k < n_steps:
        k += 1
        P_full = np.asarray(load(x, dx_prev), dtype=float).ravel()
        P = P_full[free]
        ok = False
        for cut in range(max_cuts + 1):
            xk = x.copy()
            lam_k = lam
            f, K = model.force_and_tangent(xk, free)
            lu = factorize(K, "tangent stiffness")
            R = lam_k * P - f[free]
            sol = lu.solve(np.column_stack([P, R]))
            uP, uR = sol[:, 0], sol[:, 1]
            if uP11 is None:
                gsp = 1.0
            else:
                gsp = float(uP11 @ uP11) / float(uP_prev @ uP)
                if gsp < 0:
                    sign = -sign
            dlam = sign * lam0 * step_scale * np.sqrt(abs(gsp)) / 2.0**cut
            du = dlam * uP + uR
            uP1 = uP.copy()
            lam_k += dlam
            dx = np.zeros(model.n_dof)
            dx[free] = du
            xk = xk + dx.reshape(-1, 3)
            res = np.inf
            for it in range(2, max_iter + 2):
                f, K = model.force_and_tangent(xk, free)
                R = lam_k * P - f[free]
                res = np.linalg.norm(R) / max(abs(lam_k) * np.linalg.norm(P), 1e-300)
                if res < tol and it > 2 or res < 1e-3 * tol:
                    ok = True
                    break
                try:
                    lu = factorize(K, "tangent stiffness")
                except ValueError:
                    break
                sol = lu.solve(np.column_stack([P, R]))
                uP, uR = sol[:, 0], sol[:, 1]
                dl = -float(uP1 @ uR) / float(uP1 @ uP)
                lam_k += dl
                dx[:] = 0.0
                dx[free] = dl * uP + uR
                xk = xk + dx.reshape(-1, 3)
                if not np.all(np.isfinite(xk)):
                    break
            if ok:
                break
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
        if record is not None:
            for name, v in record(x).items():
                recs.setdefault(name, []).append(v)
        if stop is not None and stop(x, lam):
            message = f"stopped by the stop condition after {k} increments"
            break
    return PathResult(lam=np.array(lams), x=np.array(xs), iterations=np.array(its),
                      residuals=np.array(ress), wall_s=time.perf_counter() - t_start,
                      converged=converged, message=message,
                      records={k_: np.array(v) for k_, v in recs.items()})
