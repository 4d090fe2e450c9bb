"""Elastic folding of a stack from the flat state (Tu & Filipov, Sec. "Modeling of the
elastic-folding mechanics", Fig. 2(g); results in Sec. "Elastic folding paths").

Loading of the paper, made concrete for a stack whose bottom layer spans
vertices i = 0..nx, j = 0..ny (the basic assembly: nx = 2, ny = 3):

* six constraints on three bottom nodes that leave rigid folding free:
  vertex (0, 0): x, y, z; vertex (0, 2): x, z; vertex (nx, 0): z (every even-j
  vertex stays at z = 0 and the x = 0 edge stays at x = 0 while folding);
* the folding load: unit forces along -x on the outer edge i = nx of the two
  outermost layers (4 + 4 = 8 nodes for the basic assembly);
* the perturbation: 1/100 of the folding load on four bottom nodes with odd j
  at the two x-edges, along the displacement of those nodes when the rigid
  stack folds from the flat state (from the core's ``Stack.state``), then as
  a follower load parallel to each node's last increment (Fig. 2(g) caption).

Delta is the mean displacement of the folding-load nodes along -x.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import xarray as xr
from numpy.typing import ArrayLike, NDArray

from ..geometry import Link, MiuraCell
from ..kinematics import classify, sway_angle
from ..stack import Stack
from .materials import MYLAR, PAPERBOARD, Material
from .mesh import StackMesh, fixed_dofs, mesh_stack
from .solvers import PathResult, mgdcm

if TYPE_CHECKING:
    from .pipelines import FoldingPathsParams

# perturbation nodes: (layer, i offset or "nx", j offset), j offsets odd
PERTURB = {
    "edges_both": [("bottom", 0, 1), ("bottom", "nx", 1), ("top", 0, 1), ("top", "nx", 1)],
    "edges_bottom": [("bottom", 0, 1), ("bottom", "nx", 1), ("bottom", 0, 3),
                     ("bottom", "nx", 3)],
    "centre_both": [("bottom", 1, 1), ("bottom", 1, 3), ("top", 1, 1), ("top", 1, 3)],
    "centre_bottom": [("bottom", 1, 1), ("bottom", 1, 3), ("bottom", 0, 1),
                      ("bottom", "nx", 1)],
}

__all__ = ["FoldingSetup", "folding_setup", "folding_supports", "fold_path", "FoldPath",
           "rigid_velocity", "flat_buckling", "FlatBuckling", "miura_misfit",
           "folding_paths_study", "FoldingPathsStudy", "FoldingRun"]

Array = NDArray[np.float64]


@dataclass
class FoldingSetup:
    mesh: StackMesh
    free: NDArray[np.bool_]
    load_nodes: NDArray[np.int64]
    perturb_nodes: NDArray[np.int64]
    perturb_dir0: Array  # (4, 3) unit initial perturbation directions
    perturb_ratio: float

    def load(self, x: Array, dx_prev: Array | None) -> Array:
        """Reference load (n_dof,) [N]: unit folding forces plus the follower perturbation."""
        P = np.zeros((self.mesh.model.n_nodes, 3))
        P[self.load_nodes, 0] = -1.0
        if dx_prev is None:
            d = self.perturb_dir0
        else:
            d = dx_prev[self.perturb_nodes]
            nrm = np.linalg.norm(d, axis=1, keepdims=True)
            d = np.where(nrm > 0, d / np.where(nrm > 0, nrm, 1.0), self.perturb_dir0)
        P[self.perturb_nodes] += self.perturb_ratio * d
        return P.ravel()

    def delta(self, x: Array) -> float:
        """Mean displacement of the folding-load nodes along -x [m]."""
        return float(-np.mean(x[self.load_nodes, 0] - self.mesh.model.X0[self.load_nodes, 0]))


def folding_supports(mesh: StackMesh, supports: str = "edge"
                     ) -> tuple[NDArray[np.bool_], NDArray[np.int64]]:
    """The paper's six constraints on three bottom nodes (:data:`~.mesh.SUPPORTS`, "edge" or
    "spread" in the folding set-up) and the folding-load nodes (the outer edge i = nx of
    the bottom and top layers): the free-DOF mask (n_dof,) and the load node ids (see the
    module doc)."""
    fixed = fixed_dofs(mesh, supports)
    stack = mesh.stack
    bottom = stack.sheets[0]
    nx = int(bottom.mask.shape[0] + bottom.i0)
    layers = sorted({0, stack.n_layers - 1})
    load_nodes = np.array([n for k in layers for n, (i, _) in
                           zip(mesh.layer_vertex_nodes[k], mesh.layer_vertex_ij[k], strict=True)
                           if i == nx])
    return ~fixed.ravel(), load_nodes


def folding_setup(stack: Stack, sheet: Material = PAPERBOARD, link: Material = MYLAR,
                  refine: int = 1, perturb_ratio: float = 0.01,
                  supports: str = "edge", perturb: str = "edges_both",
                  probe_deg: float = 1.0, theta0: float = 0.0,
                  beta0: float | None = None,
                  sheet_bending_factor: float = 1.0, bar_area: str = "paper",
                  sheets: str = "elastic", link_panel_mesh: str = "embedded"
                  ) -> FoldingSetup:
    """Mesh ``stack`` and set up the paper's supports and loads (see module doc).

    ``theta0`` [rad] > 0 starts from a stress-free, slightly pre-folded rigid state
    (a geometric perturbation, as in the paper's experiments) instead of the flat one.
    ``beta0`` [rad] starts a double-branch design (eta = 0, 90 or 180 deg) from the
    flat state on its sway branch at that link angle: at theta = 0 every beta is a
    rigid, stress-free state (Special Case 3), so this is an exact start, and a
    beta0 slightly below 90 deg picks the non-penetrating side (Special Case 1).
    ``sheet_bending_factor`` multiplies the sheets' K_B (1: Eq. FBStiffness; a
    sensitivity check, docs/mechanics.md); ``bar_area``, ``sheets``, ``link_panel_mesh``:
    the readings of :func:`~.mesh.mesh_stack`.
    """
    if beta0 is not None:
        if theta0 != 0.0:
            raise ValueError(f"beta0 = {beta0} needs theta0 = 0 (a sway state is rigid only "
                             f"when flat), got theta0 = {theta0}")
        eta = stack.link.eta
        if min(abs(eta), abs(eta - np.pi / 2), abs(eta - np.pi)) > 1e-12:
            raise ValueError(f"beta0 is only meaningful for eta = 0, 90 or 180 deg (a sway "
                             f"branch), got eta = {np.rad2deg(eta):g} deg")
        if not 0.0 < beta0 < np.pi:
            raise ValueError(f"beta0 = {np.rad2deg(beta0):g} deg must be in (0, 180) deg")
    mesh = mesh_stack(stack, theta0, sheet=sheet, link=link, refine=refine,
                      check_contact=False, beta=beta0, bar_area=bar_area, sheets=sheets,
                      rigid_factor=RIGID_SHEET_FACTOR_PATHS, link_panel_mesh=link_panel_mesh,
                      tie_factor=TIE_FACTOR_PATHS).with_sheet_bending_factor(sheet_bending_factor)
    free, load_nodes = folding_supports(mesh, supports)
    bottom = stack.sheets[0]
    nx = int(bottom.mask.shape[0] + bottom.i0)
    i0, j0 = bottom.i0, bottom.j0
    if perturb not in PERTURB:
        raise ValueError(f"perturb = {perturb!r} must be one of {', '.join(PERTURB)}")
    top = stack.n_layers - 1
    pert = [(0 if k == "bottom" else top, nx if di == "nx" else i0 + di, j0 + dj)
            for k, di, dj in PERTURB[perturb]]
    pert_nodes = np.array([mesh.node(k, i, j) for k, i, j in pert])
    # direction: rigid displacement of those vertices from flat to a slightly folded state
    th = theta0 + np.deg2rad(probe_deg)
    s1 = stack.state(th, beta0, check_contact=False, on_path=False)
    X1 = []
    for k, i, j in pert:
        vij = mesh.layer_vertex_ij[k]
        row = int(np.flatnonzero((vij[:, 0] == i) & (vij[:, 1] == j))[0])
        X1.append(s1.sheet_vertices[k][row])
    d0 = np.array(X1) - mesh.model.X0[pert_nodes]
    d0 /= np.linalg.norm(d0, axis=1, keepdims=True)
    return FoldingSetup(mesh=mesh, free=free, load_nodes=load_nodes,
                        perturb_nodes=pert_nodes, perturb_dir0=d0, perturb_ratio=perturb_ratio)


# A mean link rotation larger than this within one increment is a jump between branches
# (the steps change beta by < 4 deg on the paths of folding_paths; the runaway E = 0.5 E0
# path of issue 13 jumped by 58 deg)
BETA_JUMP = np.deg2rad(20.0)
# sheets = "rigid" on the folding paths: the sheets' bars and bending hinges x 100 (with
# the locked-stiffness factor 1e5 the residual cannot fall below ~1e-6 |lam P|, tol 1e-8:
# round-off of the stiff sheets' internal force; x 100 already cuts the eta = 60 deg
# deviation from 8.0 to 0.04 deg over the first 14 deg)
RIGID_SHEET_FACTOR_PATHS = 1e2
# link_panel_mesh = "tied" on the folding paths: ties 10 x E1 t1 (the locked-stiffness 1e3
# leaves a residual floor of ~1e-5 |lam P| (1e2: 1e-6), above tol 1e-8: round-off of the
# tie hinges' moments; the eta = 60 deg deviation is 3.323 deg at 10 and 3.318 at 30)
TIE_FACTOR_PATHS = 10.0
# The corrector's total correction may not exceed the predicted step (solvers.mgdcm
# max_jump): larger ones landed on the other eta = 90 deg branch after the snap-back
MAX_JUMP = 1.0


@dataclass
class FoldPath:
    """An elastic folding path with its rigid reference."""

    theta: Array  # fold angle of the bottom layer [rad]
    beta: Array  # mean link angle [rad]
    beta_spread: Array  # max - min over links [rad]
    beta_rigid: Array  # rigid beta at the same theta [rad]
    lam: Array  # folding force per load node [N]
    delta: Array  # Delta [m]
    path: PathResult
    mesh: StackMesh | None = None  # the model the path was traced on

    @property
    def max_beta_deviation(self) -> float:
        """max |beta - beta_rigid| over the path [rad]."""
        return float(np.max(np.abs(self.beta - self.beta_rigid)))

    def left_branch(self, beta_jump: float = BETA_JUMP) -> bool:
        """True where the path has left the physical folding branch: the folding force
        turns negative (under a proportional folding load the path has passed back through
        the unloaded state and folds the other way, the runaway of issue 13) or the mean
        link angle jumps by more than ``beta_jump`` [rad] within one increment (the
        corrector converged on another equilibrium branch)."""
        lam = self.lam[1:]
        neg = bool(np.any(lam < -1e-9 * max(float(np.abs(lam).max(initial=0.0)), 1e-300)))
        jump = bool(self.beta.size > 1 and np.abs(np.diff(self.beta)).max() > beta_jump)
        return neg or jump

    @property
    def ok(self) -> bool:
        """Converged and on the physical branch (:meth:`left_branch`)."""
        return bool(self.path.converged and not self.left_branch())

    def transition(self, beta_switch: float = np.pi / 4) -> tuple[float, float] | None:
        """Sway-to-fold transition of a double-branch path (eta = 90 deg).

        The limit point: the increment of peak folding force before beta first
        falls below ``beta_switch`` [rad].  Returns (theta [rad], force per load
        node [N]), or None when beta never falls below ``beta_switch``.  A rigid
        assembly switches at theta = 0 (the corner of Fig. FoldingPaths(c, i)).
        Past the limit point the path snaps back; where MGDCM lands after it
        depends on the step size, so only the limit point is reported.
        """
        k = self.transition_increment(beta_switch)
        return None if k is None else (float(self.theta[k]), float(self.lam[k]))

    def transition_increment(self, beta_switch: float = np.pi / 4) -> int | None:
        """Increment of the limit point of :meth:`transition` (None: no transition)."""
        below = np.flatnonzero(self.beta < beta_switch)
        if below.size == 0:
            return None
        return int(np.argmax(self.lam[: below[0] + 1]))


def fold_path(setup: FoldingSetup, n_steps: int = 200, lam0: float = 0.2,
              theta_max: float = np.deg2rad(80.0), tol: float = 1e-8,
              on_failure: str = "stop", max_jump: float | None = MAX_JUMP,
              max_iter: int = 30, max_cuts: int = 6) -> FoldPath:
    """Fold from flat by MGDCM until the bottom layer reaches ``theta_max`` [rad]
    (``max_jump``, ``max_iter``, ``max_cuts``: the branch-jump check, iteration and
    step-halving limits of :func:`~.solvers.mgdcm`)."""
    mesh = setup.mesh
    t0 = time.perf_counter()

    def record(x: Array) -> dict[str, float]:
        # link angles in (-90, 270] deg: a link of a self-locking design rotating past
        # 180 deg (deep past its locking angle) would wrap to -180 and jump the mean
        b = mesh.link_angles(x)
        b = np.where(b <= -np.pi / 2, b + 2.0 * np.pi, b)
        return dict(theta=mesh.fold_angle(x), beta=float(np.mean(b)),
                    beta_spread=float(np.ptp(b)), delta=setup.delta(x))

    res = mgdcm(mesh.model, setup.free, setup.load, n_steps=n_steps, lam0=lam0, tol=tol,
                stop=lambda x, lam: mesh.fold_angle(x) >= theta_max, record=record,
                on_failure=on_failure, max_jump=max_jump, max_iter=max_iter,
                max_cuts=max_cuts)
    rec = res.records
    cell, link = mesh.stack.cell, mesh.stack.link
    beta_rigid = sway_angle(cell, link, np.clip(rec["theta"], 0.0, np.pi / 2))
    res.wall_s = time.perf_counter() - t0
    return FoldPath(theta=rec["theta"], beta=rec["beta"], beta_spread=rec["beta_spread"],
                    beta_rigid=np.asarray(beta_rigid), lam=res.lam, delta=rec["delta"],
                    path=res, mesh=mesh)


def rigid_velocity(setup: FoldingSetup, theta: float | None = None, h: float = 1e-6) -> Array:
    """Rigid-folding velocity dX/dtheta (n_nodes, 3) [m/rad] of every mesh node.

    One-sided difference of the core's rigid states (``Stack.state``, link nodes
    included) at ``theta`` (default: the mesh's
    reference state), with the supported node (0, 0) held: the displacement
    direction of a folding Miura that the paper's perturbation follows.
    """
    mesh = setup.mesh
    th = mesh.theta if theta is None else theta
    X = []
    for t in (th, th + h):
        m1 = mesh_stack(mesh.stack, t, check_contact=False, refine=mesh.refine)
        X.append(m1.model.X0 - m1.model.X0[mesh.node(0, *mesh.layer_vertex_ij[0][0])])
    return (X[1] - X[0]) / h


@dataclass
class FlatBuckling:
    """Linear buckling of the reference state under the folding load alone.

    ``load_factor`` (n,): critical folding force per load node [N], ascending;
    ``miura_overlap`` (n,): |cos| of the angle between each mode and the rigid
    Miura folding velocity V (free DOFs); ``modes`` (n, n_nodes, 3);
    ``miura_load``: the Rayleigh quotient ``V^T K0 V / (-V^T K_sigma V)`` [N], the
    load at which the pure Miura folding field would lose stability: where it is
    above ``load_factor[0]``, the flat state buckles first into a mode that is not
    the Miura one.
    """

    load_factor: Array
    miura_overlap: Array
    modes: Array
    miura_load: float


def flat_buckling(setup: FoldingSetup, n_modes: int = 6) -> FlatBuckling:
    """Critical loads and modes of the flat (reference) state: (K0 + lam K_sigma) phi = 0.

    K0 is the material stiffness at the reference state, K_sigma the stress
    stiffness of the linear response to the unit folding load (no perturbation).
    A dense generalized eigenproblem (the basic assembly has 168 DOF).
    """
    import scipy.linalg as sla

    model, free = setup.mesh.model, setup.free
    P = np.zeros((model.n_nodes, 3))
    P[setup.load_nodes, 0] = -1.0
    _, data, asm = model.force_and_tangent_data(model.X0, free, geometric=False)
    K0 = asm.csc(data).toarray()
    u = np.zeros(model.n_dof)
    u[free] = np.linalg.solve(K0, P.ravel()[free])
    dL, dphi = model.element_rates(model.X0, u.reshape(-1, 3))
    Ks = model.geometric_stiffness(model.X0, free, model.k_bar * dL,
                                   model.k_hinge * dphi).toarray()
    mu, vec = sla.eig(-Ks, K0)  # K0 phi = lam (-Ks) phi  ->  mu = 1 / lam
    mu = mu.real
    pos = np.flatnonzero(mu > 0)
    order = pos[np.argsort(-mu[pos])][:n_modes]
    lam = 1.0 / mu[order]
    V = rigid_velocity(setup).ravel()[free]
    V /= np.linalg.norm(V)
    modes = np.zeros((order.size, model.n_dof))
    modes[:, free] = vec[:, order].real.T
    modes /= np.linalg.norm(modes, axis=1, keepdims=True)
    overlap = np.abs(modes[:, free] @ V)
    miura = float(V @ K0 @ V / -(V @ Ks @ V))
    return FlatBuckling(load_factor=lam, miura_overlap=overlap,
                        modes=modes.reshape(order.size, -1, 3), miura_load=miura)


def _aligned_rms(P: Array, Q: Array) -> Array:
    """RMS distance [m] between the point set P (n, 3) and each set Q (..., n, 3) after
    the best rotation and translation of P onto Q (Kabsch: SVD of the cross-covariance,
    no reflection)."""
    P = P - P.mean(axis=0)
    Q = Q - Q.mean(axis=-2, keepdims=True)
    U, _, Vt = np.linalg.svd(np.einsum("ni,...nj->...ij", P, Q))
    D = np.ones(U.shape[:-1])
    D[..., 2] = np.sign(np.linalg.det(U @ Vt))
    R = (U * D[..., None, :]) @ Vt
    return np.sqrt(np.mean(np.sum((np.einsum("ni,...ij->...nj", P, R) - Q) ** 2, -1), -1))


def miura_misfit(mesh: StackMesh, x: Array, layer: int = 0) -> float:
    """How far a layer is from a rigidly folded Miura sheet: the RMS distance of its
    lattice vertices from the nearest rigid Miura state (any fold angle, any rigid
    placement; ``MiuraCell.vertices``), divided by the panel edge a [-].  0 for rigid
    folding; an elastic path with a large misfit folds the sheet in another mode
    (panel bending)."""
    from scipy.optimize import minimize_scalar

    n_layers = len(mesh.layer_vertex_ij)
    if int(layer) != layer or not 0 <= layer < n_layers:
        raise ValueError(f"layer = {layer} must be an integer in [0, {n_layers - 1}]")
    cell = mesh.stack.cell
    ij = mesh.layer_vertex_ij[layer]
    P = x[mesh.layer_vertex_nodes[layer]]
    n_i, n_j = (int(v) for v in ij.max(axis=0))

    def rms(th: ArrayLike) -> Array:
        return _aligned_rms(P, cell.vertices(th, n_i, n_j)[..., ij[:, 0], ij[:, 1], :])

    grid = np.linspace(0.0, np.deg2rad(89.0), 90)  # bracket first: rms(theta) is not convex
    r = rms(grid)
    k = int(np.argmin(r))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
    best = minimize_scalar(lambda t: float(rms(t)), bounds=(lo, hi), method="bounded",
                           options=dict(xatol=1e-7))
    return float(min(best.fun, r[k]) / cell.a)


# ---------------------------------------------------------------- the folding_paths study
def _is_double_branch(eta: float) -> bool:
    """eta = 90 deg: the double-branch design whose paths start on the sway branch."""
    return abs(eta - np.pi / 2) < 1e-9


@dataclass
class FoldingRun:
    """One elastic folding path of :func:`folding_paths_study` and what its summary reads.

    ``name`` ("eta=60", "eta=60,KB=10", "eta=90,E=0.5E0"), ``eta`` [rad], ``E_factor``
    (E / E0 of the scaled moduli), ``fold`` the path; ``locking_angle`` [rad] of the
    rigid design; ``max_beta_deviation`` [rad]: max |beta - beta_rigid| up to locking;
    ``max_miura_misfit`` [-]: the bottom sheet's largest distance from a rigid Miura
    over 12 increments before locking (None for eta = 90 deg); ``transition``: the
    increment of the sway-to-fold limit point (eta = 90 deg; None where there is none)
    and ``misfit_at_transition`` [-] there.
    """

    name: str
    eta: float
    E_factor: float
    fold: FoldPath
    locking_angle: float
    max_beta_deviation: float
    max_miura_misfit: float | None
    transition: int | None
    misfit_at_transition: float | None

    @property
    def double_branch(self) -> bool:
        """The eta = 90 deg path (started flat on its sway branch)."""
        return _is_double_branch(self.eta)


@dataclass
class FoldingPathsStudy:
    """The result of :func:`folding_paths_study`: the Dataset of all paths, the paths
    (:class:`FoldingRun`), the linear buckling of the flat assembly per eta [rad] and the
    study's wall time [s] (paths only)."""

    dataset: xr.Dataset
    runs: list[FoldingRun]
    flat: dict[float, FlatBuckling]
    wall_s: float


def _folding_run(name: str, eta: float, e_factor: float, fp: FoldPath, cell: MiuraCell,
                 link: Link) -> FoldingRun:
    """Compare a path with the rigid design: deviation, misfit, transition."""
    lock = classify(cell, link).locking_angle
    before = fp.theta <= lock  # past self-locking the layers would interpenetrate
    dev = float(np.abs(fp.beta - fp.beta_rigid)[before].max())
    misfit = k_tr = at_tr = None
    if not _is_double_branch(eta):  # is the bottom sheet still a rigid Miura?
        ks = np.unique(np.linspace(0, np.flatnonzero(before)[-1], 12).astype(int))
        misfit = max(miura_misfit(fp.mesh, fp.path.x[k]) for k in ks)
    else:
        k_tr = fp.transition_increment()
        at_tr = None if k_tr is None else miura_misfit(fp.mesh, fp.path.x[k_tr])
    return FoldingRun(name=name, eta=eta, E_factor=e_factor, fold=fp,
                      locking_angle=float(lock), max_beta_deviation=dev,
                      max_miura_misfit=misfit, transition=k_tr, misfit_at_transition=at_tr)


def _reading_of(name: str) -> str:
    """The reading a path name ends with ("eta=60,rigid_sheets"), else "paper"."""
    from .stiffness import READINGS

    tail = name.rsplit(",", 1)[-1]
    return tail if tail in READINGS else "paper"


def _pad(a: ArrayLike, n: int) -> Array:
    """``a`` padded with NaN to length ``n``."""
    out = np.full(n, np.nan)
    out[: len(a)] = a
    return out


def folding_paths_study(p: FoldingPathsParams, quick: bool = False) -> FoldingPathsStudy:
    """The elastic folding paths of the ``folding_paths`` pipeline (Sec. "Elastic folding
    paths", Fig. FoldingPaths): one MGDCM path per eta of ``p.etas`` (eta = 90 deg from
    its flat sway state), the eta != 90 deg paths again with the sheets' K_B x
    ``p.sens_sheet_bending``, the eta = 90 deg path for each E factor, and the linear
    buckling of the flat assembly per eta.  ``quick``: at most 40 (450 at eta = 90 deg)
    increments and every other E factor.
    """
    from .stiffness import READINGS, reading_options

    t0 = time.perf_counter()
    cell = MiuraCell(p.a, p.b, p.gamma)
    n_steps = min(p.n_steps, 40) if quick else p.n_steps
    sheet0 = Material(p.E1, p.nu, p.t1)
    link0 = Material(p.E2, p.nu, p.t)
    n_steps_90 = min(p.n_steps_90, 450) if quick else p.n_steps_90

    def path(eta: float, f: float = 1.0, kb: float = 1.0, reading: str = "paper"
             ) -> FoldPath:
        st = Stack.basic_assembly(cell, Link(float(eta), p.d, p.w, p.t))
        sm = sheet0.scaled(f) if p.E_scaled in ("sheets", "both") else sheet0
        lm = link0.scaled(f) if p.E_scaled in ("links", "both") else link0
        if _is_double_branch(eta):
            # double branch: start flat on the sway branch (rigid, stress-free); its
            # sway-to-fold snap-back needs smaller steps than lam0 = 0.2 (with 0.2 the
            # path after the snap depends on the step: docs/mechanics.md)
            setup = folding_setup(st, sheet=sm, link=lm, supports=p.supports,
                                  perturb=p.perturb, beta0=p.beta0_90)
            return fold_path(setup, n_steps=n_steps_90, lam0=p.lam0_90, theta_max=p.theta_max)
        setup = folding_setup(st, sheet=sm, link=lm, supports=p.supports,
                              perturb=p.perturb, theta0=p.theta0, sheet_bending_factor=kb,
                              **reading_options(reading))
        return fold_path(setup, n_steps=n_steps, lam0=p.lam0, theta_max=p.theta_max)

    runs = [(f"eta={np.rad2deg(eta):g}", float(eta), 1.0, path(float(eta))) for eta in p.etas]
    if p.sens_sheet_bending != 1.0:
        runs += [(f"eta={np.rad2deg(eta):g},KB={p.sens_sheet_bending:g}", float(eta), 1.0,
                  path(float(eta), kb=p.sens_sheet_bending))
                 for eta in p.etas if not _is_double_branch(eta)]
    if p.readings:  # the eta != 90 deg paths under the other readings (readings table)
        # merlin_rigid_sheets is left out: its stiff bars leave a residual floor above tol
        # even at x 100 (the first increment never converges; docs/mechanics.md)
        runs += [(f"eta={np.rad2deg(eta):g},{name}", float(eta), 1.0,
                  path(float(eta), reading=name))
                 for name in READINGS if name not in ("paper", "merlin_rigid_sheets")
                 and not (quick and name == "tied_link_panels")  # quick: as before
                 for eta in p.etas if not _is_double_branch(eta)]
    if any(_is_double_branch(e) for e in p.etas):
        for f in (p.E_factors[::2] if quick else p.E_factors):
            if f != 1.0:
                runs.append((f"eta=90,E={f:g}E0", np.pi / 2, f, path(np.pi / 2, f)))
    n = max(len(r[3].theta) for r in runs)
    ds = xr.Dataset(
        {
            "theta": (("path", "step"), np.rad2deg([_pad(r[3].theta, n) for r in runs]),
                      dict(units="deg", long_name="fold angle of the bottom sheet")),
            "beta": (("path", "step"), np.rad2deg([_pad(r[3].beta, n) for r in runs]),
                     dict(units="deg", long_name="mean link rotation angle")),
            "beta_rigid": (("path", "step"),
                           np.rad2deg([_pad(r[3].beta_rigid, n) for r in runs]),
                           dict(units="deg", long_name="rigid-path beta at that theta")),
            "beta_spread": (("path", "step"),
                            np.rad2deg([_pad(r[3].beta_spread, n) for r in runs]),
                            dict(units="deg", long_name="max - min beta over the links")),
            "force": (("path", "step"), [_pad(r[3].lam, n) for r in runs],
                      dict(units="N", long_name="folding force per load node")),
            "delta": (("path", "step"), [_pad(r[3].delta, n) for r in runs],
                      dict(units="m", long_name="mean displacement along -x")),
            "iterations": (("path", "step"),
                           [_pad(r[3].path.iterations.astype(float), n) for r in runs],
                           dict(units="1", long_name="MGDCM iterations")),
        },
        coords={"path": [r[0] for r in runs], "step": np.arange(n),
                "eta": ("path", [np.rad2deg(r[1]) for r in runs], dict(units="deg")),
                "E_factor": ("path", [r[2] for r in runs],
                             dict(units="1", long_name="E / E0 of the path")),
                "reading": ("path", [_reading_of(r[0]) for r in runs],
                            dict(long_name="reading of the bar areas and sheets"))},
    )
    ds["converged"] = ("path", [bool(r[3].path.converged) for r in runs], dict(
        long_name="every increment converged (else the path stops short)"))
    ds["left_branch"] = ("path", [r[3].left_branch() for r in runs], dict(
        long_name="left the physical folding branch (force < 0 or a link-angle jump)"))
    wall = time.perf_counter() - t0
    ds.attrs.update(solver="MGDCM", wall_s=wall, supports=p.supports, perturb=p.perturb,
                    messages="; ".join(f"{r[0]}: {r[3].path.message}" for r in runs))
    done = [_folding_run(name, eta, f, fp, cell, Link(eta, p.d, p.w, p.t))
            for name, eta, f, fp in runs]
    # why the exactly flat start fails (docs/mechanics.md): linear buckling of the
    # flat assembly under the folding load, against the pure Miura folding field
    flat = {float(eta): flat_buckling(folding_setup(
        Stack.basic_assembly(cell, Link(float(eta), p.d, p.w, p.t)), sheet=sheet0, link=link0,
        supports=p.supports, perturb=p.perturb, theta0=0.0)) for eta in p.etas}
    return FoldingPathsStudy(dataset=ds, runs=done, flat=flat, wall_s=wall)
