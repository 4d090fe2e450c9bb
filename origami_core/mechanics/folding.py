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

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..kinematics import sway_angle
from ..stack import Stack
from .materials import MYLAR, PAPERBOARD, Material
from .mesh import StackMesh, fixed_dofs, mesh_stack, rigid_state
from .solvers import PathResult, mgdcm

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
           "rigid_velocity", "flat_buckling", "FlatBuckling", "miura_misfit"]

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
                  sheet_bending_factor: float = 1.0) -> FoldingSetup:
    """Mesh ``stack`` and set up the paper's supports and loads (see module doc).

    ``theta0`` [rad] > 0 starts from a stress-free, slightly pre-folded rigid state
    (a geometric perturbation, as in the paper's experiments) instead of the flat one.
    ``beta0`` [rad] starts a double-branch design (eta = 0, 90 or 180 deg) from the
    flat state on its sway branch at that link angle: at theta = 0 every beta is a
    rigid, stress-free state (Special Case 3), so this is an exact start, and a
    beta0 slightly below 90 deg picks the non-penetrating side (Special Case 1).
    ``sheet_bending_factor`` multiplies the sheets' K_B (1: Eq. FBStiffness; a
    sensitivity check, docs/mechanics.md).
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
                      check_contact=False, beta=beta0
                      ).with_sheet_bending_factor(sheet_bending_factor)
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
    s1 = rigid_state(stack, th, beta=beta0, check_contact=False)
    X1 = []
    for k, i, j in pert:
        vij = mesh.layer_vertex_ij[k]
        row = int(np.flatnonzero((vij[:, 0] == i) & (vij[:, 1] == j))[0])
        X1.append(s1.sheet_vertices[k][row])
    d0 = np.array(X1) - mesh.model.X0[pert_nodes]
    d0 /= np.linalg.norm(d0, axis=1, keepdims=True)
    return FoldingSetup(mesh=mesh, free=free, load_nodes=load_nodes,
                        perturb_nodes=pert_nodes, perturb_dir0=d0, perturb_ratio=perturb_ratio)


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
              on_failure: str = "stop") -> FoldPath:
    """Fold from flat by MGDCM until the bottom layer reaches ``theta_max`` [rad]."""
    mesh = setup.mesh
    t0 = time.perf_counter()

    def record(x: Array) -> dict[str, float]:
        b = mesh.link_angles(x)
        return dict(theta=mesh.fold_angle(x), beta=float(np.mean(b)),
                    beta_spread=float(np.ptp(b)), delta=setup.delta(x))

    res = mgdcm(mesh.model, setup.free, setup.load, n_steps=n_steps, lam0=lam0, tol=tol,
                stop=lambda x, lam: mesh.fold_angle(x) >= theta_max, record=record,
                on_failure=on_failure)
    rec = res.records
    cell, link = mesh.stack.cell, mesh.stack.link
    beta_rigid = sway_angle(cell, link, np.clip(rec["theta"], 0.0, np.pi / 2))
    res.wall_s = time.perf_counter() - t0
    return FoldPath(theta=rec["theta"], beta=rec["beta"], beta_spread=rec["beta_spread"],
                    beta_rigid=np.asarray(beta_rigid), lam=res.lam, delta=rec["delta"],
                    path=res, mesh=mesh)


def rigid_velocity(setup: FoldingSetup, theta: float | None = None, h: float = 1e-6) -> Array:
    """Rigid-folding velocity dX/dtheta (n_nodes, 3) [m/rad] of every mesh node.

    One-sided difference of the core's rigid states (``Stack.state`` through
    :func:`rigid_state`, link nodes included) at ``theta`` (default: the mesh's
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
