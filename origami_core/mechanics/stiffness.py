"""Linear stiffness of a locked, deployed stack (Tu & Filipov, Sec. "Directional stiffness").

The paper: six constraints on the base remove the rigid-body motions, three
folding creases of the bottom sheet are locked by a large folding stiffness, equal
forces on the 12 nodes of the top sheet give ``K = F / Delta`` with ``F`` the total
load and ``Delta`` the mean displacement of those nodes along the load, from
``K u = F`` at the deployed state (linear, stress-free reference).

Choices the paper leaves open are parameters here (defaults in
:data:`DEFAULTS`; their effect is the sensitivity study of the ``stiffness``
pipeline and docs/mechanics.md):

* ``theta``: the fold angle of the deployed state;
* ``supports``: a support set of :data:`~origami_core.mechanics.mesh.SUPPORTS` (the
  folding set-up uses the same table): ``"axis"`` (vertices (1,0): xyz, (1,2): xz,
  (1,1): x, all on the s-s symmetry plane, so the set is mirror-symmetric), ``"edge"``
  ((0,0): xyz, (0,2): xz, (2,0): z), ``"corner"`` ((0,0): xyz, (2,0): yz, (0,2): z) or
  ``"clamped"`` (every bottom vertex fixed: over-constrained, for comparison);
* ``locks``: which bottom creases get ``lock_factor`` x K_F: ``"a_line"`` (the
  three a-crease segments on the s-s axis i = 1), ``"mixed_j1"`` / ``"mixed_j2"``
  (the middle a-segment and the two b-segments of row j = 1 / j = 2), ``"all"``
  or ``"none"``;
* ``lock_factor``: the multiplier of K_F on locked creases;
* ``u``, ``v``: panel-local positions of the two links on each panel.

With all six constraints on the symmetry plane and a mirror-symmetric lock set
the in-plane compliance has no x-y coupling, so ``K_x = K_y`` is an isotropic
(circular) polar plot; otherwise the coupling is reported.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..geometry import Link, MiuraCell, check_theta
from ..stack import Stack
from ..validation import check_range
from .linalg import factorize
from .materials import MYLAR, PAPERBOARD, Material
from .mesh import SUPPORTS, StackMesh, fixed_dofs, mesh_stack
from .model import HINGE_BEND, HINGE_FOLD, HINGE_LINK

__all__ = ["locked_stiffness", "LockedStiffness", "eta_sweep", "IsotropicPoint", "SUPPORTS",
           "LOCKS", "DEFAULTS", "polar_stiffness", "isotropic_point", "locked_setup",
           "locked_response", "locked_mesh", "energy_shares", "ENERGY_GROUPS"]

Array = NDArray[np.float64]

LOCKS = {
    "a_line": [(1, 0, 1, 1), (1, 1, 1, 2), (1, 2, 1, 3)],
    "mixed_j1": [(1, 1, 1, 2), (0, 1, 1, 1), (1, 1, 2, 1)],
    "mixed_j2": [(1, 1, 1, 2), (0, 2, 1, 2), (1, 2, 2, 2)],
    "all": "all",
    "none": [],
}
DEFAULTS = dict(theta_deg=45.0, supports="axis", locks="a_line", lock_factor=1e6,
                u=(1 / 3, 2 / 3), v=0.5, refine=1)


@dataclass
class LockedStiffness:
    """K_x, K_y, K_z [N/m] of a locked stack (iterates as ``K_x, K_y, K_z``).

    ``compliance`` (3, 3): mean displacement of the loaded nodes [m] along axis a
    under a total force of 1 N along axis b; ``K_a = 1 / compliance[a, a]``.
    ``coupling``: |C_xy| / sqrt(C_xx C_yy), 0 for a mirror-symmetric set-up.
    """

    K_x: float
    K_y: float
    K_z: float
    compliance: Array
    counts: dict = field(default_factory=dict)

    def __iter__(self):
        return iter((self.K_x, self.K_y, self.K_z))

    @property
    def coupling(self) -> float:
        C = self.compliance
        return float(abs(0.5 * (C[0, 1] + C[1, 0])) / np.sqrt(C[0, 0] * C[1, 1]))

    def K_xy(self, phi: Array) -> Array:
        """In-plane stiffness [N/m] for loads at angle ``phi`` [rad] from x (polar plot)."""
        return polar_stiffness(self.compliance, phi)


def polar_stiffness(C: Array, phi: Array) -> Array:
    """``1 / (d^T C d)`` for in-plane directions d = (cos phi, sin phi) [N/m]; C (..., 3, 3)."""
    phi = np.asarray(phi, dtype=float)
    c, s = np.cos(phi), np.sin(phi)
    C = np.asarray(C)
    cxx = C[..., 0, 0][..., None]
    cyy = C[..., 1, 1][..., None]
    cxy = 0.5 * (C[..., 0, 1] + C[..., 1, 0])[..., None]
    return 1.0 / (cxx * c**2 + 2 * cxy * c * s + cyy * s**2)


def _bottom_offset(stack: Stack) -> tuple[int, int]:
    b = stack.sheets[0]
    return b.i0, b.j0


def locked_setup(mesh: StackMesh, supports: str, locks: str, lock_factor: float
                 ) -> tuple[NDArray[np.bool_], Array, NDArray[np.int64]]:
    """Free-DOF mask, hinge stiffness with locks, and the loaded (top-layer) nodes."""
    fixed = fixed_dofs(mesh, supports)
    if locks not in LOCKS:
        raise ValueError(f"locks = {locks!r} must be one of {', '.join(LOCKS)}")
    check_range("lock_factor", lock_factor, 1.0)
    i0, j0 = _bottom_offset(mesh.stack)
    k = mesh.model.k_hinge.copy()
    cr = mesh.crease
    bottom_fold = (mesh.model.hinge_kind == HINGE_FOLD) & (cr[:, 0] == 0)
    sel = LOCKS[locks]
    if sel == "all":
        locked = bottom_fold
    else:
        locked = np.zeros_like(bottom_fold)
        for (ia, ja, ib, jb) in sel:
            locked |= bottom_fold & (cr[:, 1] == i0 + ia) & (cr[:, 2] == j0 + ja) \
                & (cr[:, 3] == i0 + ib) & (cr[:, 4] == j0 + jb)
        if int(locked.sum()) != len(sel) * mesh.refine:
            raise ValueError(f"locks = {locks!r}: the stack's bottom layer lacks those creases")
    k[locked] *= lock_factor
    top = mesh.stack.n_layers - 1
    return ~fixed.ravel(), k, np.asarray(mesh.layer_vertex_nodes[top])


def locked_response(mesh: StackMesh, supports: str = "axis", locks: str = "a_line",
                    lock_factor: float = DEFAULTS["lock_factor"]):
    """Linear response of the locked stack to a total force of 1 N on the top-layer
    nodes along x, y and z: ``(C, u, model)`` with the compliance ``C`` (3, 3) [m/N]
    (see LockedStiffness), the displacements ``u`` (n_dof, 3) [m] of the three load
    cases and the model with the locked hinge stiffnesses."""
    free, k, nodes = locked_setup(mesh, supports, locks, lock_factor)
    model = mesh.model.with_hinge_stiffness(k)
    lu = factorize(model.stiffness(free), "locked stiffness")
    n = model.n_dof
    F = np.zeros((n, 3))
    for a in range(3):
        F[3 * nodes + a, a] = 1.0 / nodes.size  # total force 1 N along axis a
    u = np.zeros((n, 3))
    u[free] = lu.solve(F[free])
    disp = u.reshape(-1, 3, 3)[nodes]  # (n_nodes, component, load case)
    return disp.mean(axis=0), u, model


def locked_compliance(mesh: StackMesh, supports: str = "axis", locks: str = "a_line",
                      lock_factor: float = DEFAULTS["lock_factor"]) -> Array:
    """Compliance matrix (3, 3) [m/N] of the loaded top-layer nodes (see LockedStiffness)."""
    return locked_response(mesh, supports, locks, lock_factor)[0]


def locked_mesh(cell: MiuraCell, link: Link, theta: float, *,
                u: tuple[float, float] = DEFAULTS["u"], v: float = DEFAULTS["v"],
                sheet: Material = PAPERBOARD, link_material: Material | None = None,
                refine: int = 1, check_contact: bool = False,
                sheet_bending_factor: float = 1.0) -> StackMesh:
    """The meshed basic assembly at fold angle ``theta`` [rad] for the locked studies
    (parameters as :func:`locked_stiffness`)."""
    th = float(check_theta(theta))
    mat = link_material or Material(MYLAR.E, MYLAR.nu, link.t)
    stack = Stack.basic_assembly(cell, link, u=tuple(u), v=v)
    return mesh_stack(stack, th, sheet=sheet, link=mat, refine=refine,
                      check_contact=check_contact
                      ).with_sheet_bending_factor(sheet_bending_factor)


ENERGY_GROUPS = ("link_bars", "sheet_bars", "link_bending", "link_hinges",
                 "bending_link_panels", "bending_plain_panels", "sheet_folds", "locks")


def energy_shares(cell: MiuraCell, link: Link, theta: float, axis: int = 0, *,
                  supports: str = DEFAULTS["supports"], locks: str = DEFAULTS["locks"],
                  lock_factor: float = DEFAULTS["lock_factor"],
                  u: tuple[float, float] = DEFAULTS["u"], v: float = DEFAULTS["v"],
                  sheet: Material = PAPERBOARD, link_material: Material | None = None,
                  sheet_bending_factor: float = 1.0) -> dict[str, float]:
    """Where the strain energy of the locked stack goes under an in-plane or axial load.

    Shares (summing to 1) of the linear strain energy, load along ``axis`` (0, 1, 2 =
    x, y, z), by element group (:data:`ENERGY_GROUPS`): bars inside links / all other
    bars; bending hinges inside links / in the sheet panels that carry link nodes / in
    the other panels; link-to-panel folding hinges; unlocked sheet creases; locked
    creases.  ``"K"`` is 1 / (2 U) [N/m] for the 1 N load, equal to the stiffness
    K_axis (energy route: a check of the compliance).
    """
    if axis not in (0, 1, 2):
        raise ValueError(f"axis = {axis} must be 0, 1 or 2")
    mesh = locked_mesh(cell, link, theta, u=u, v=v, sheet=sheet, link_material=link_material,
                       sheet_bending_factor=sheet_bending_factor)
    _, U, model = locked_response(mesh, supports, locks, lock_factor)
    dL, dphi = model.element_rates(model.X0, U[:, axis].reshape(-1, 3))
    e_bar = 0.5 * model.k_bar * dL**2
    e_hinge = 0.5 * model.k_hinge * dphi**2
    in_link_bar = (model.bars >= mesh.n_lattice_nodes).all(axis=1)
    hl = model.hinges >= mesh.n_lattice_nodes
    kind = model.hinge_kind
    sheet_bend = mesh.sheet_bending
    locked = (kind == HINGE_FOLD) & (model.k_hinge > mesh.model.k_hinge * (1 + 1e-12))
    groups = {
        "link_bars": e_bar[in_link_bar].sum(), "sheet_bars": e_bar[~in_link_bar].sum(),
        "link_bending": e_hinge[(kind == HINGE_BEND) & ~sheet_bend].sum(),
        "link_hinges": e_hinge[kind == HINGE_LINK].sum(),
        "bending_link_panels": e_hinge[sheet_bend & hl.any(axis=1)].sum(),
        "bending_plain_panels": e_hinge[sheet_bend & ~hl.any(axis=1)].sum(),
        "sheet_folds": e_hinge[(kind == HINGE_FOLD) & ~locked].sum(),
        "locks": e_hinge[(kind == HINGE_FOLD) & locked].sum(),
    }
    total = float(sum(groups.values()))
    out = {g: float(e / total) for g, e in groups.items()}
    out["K"] = 1.0 / (2.0 * total)
    return out


def locked_stiffness(cell: MiuraCell, link: Link, theta: float, *,
                     supports: str = DEFAULTS["supports"], locks: str = DEFAULTS["locks"],
                     lock_factor: float = DEFAULTS["lock_factor"],
                     u: tuple[float, float] = DEFAULTS["u"], v: float = DEFAULTS["v"],
                     sheet: Material = PAPERBOARD, link_material: Material | None = None,
                     refine: int = 1, check_contact: bool = False,
                     sheet_bending_factor: float = 1.0) -> LockedStiffness:
    """Locked-state linear stiffness K_x, K_y, K_z [N/m] of the basic assembly.

    Parameters
    ----------
    cell, link : Miura cell (a, b, gamma) and link (eta, d, w, t).
    theta : fold angle of the deployed, locked state [rad].
    supports, locks, lock_factor, u, v : the open choices (module docstring).
    sheet : sheet material (paper: paperboard, E1 = 1.5 GPa, t1 = 0.8 mm).
    link_material : link material; default Mylar (E2 = 4 GPa, nu = 0.3) with the
        link's own thickness ``link.t``.
    refine : panel subdivision of the mesh.
    check_contact : refuse a theta past the self-locking angle (default: allow,
        the model has no contact).
    sheet_bending_factor : multiplier of the sheets' K_B (1: Eq. FBStiffness; a
        sensitivity check, docs/mechanics.md).

    >>> import numpy as np
    >>> cell = MiuraCell(0.04, 0.04, np.deg2rad(60))
    >>> Kx, Ky, Kz = locked_stiffness(cell, Link(np.deg2rad(56), 0.02), np.deg2rad(45))
    >>> bool(Kz > max(Kx, Ky) > 0)
    True
    """
    mesh = locked_mesh(cell, link, theta, u=u, v=v, sheet=sheet, link_material=link_material,
                       refine=refine, check_contact=check_contact,
                       sheet_bending_factor=sheet_bending_factor)
    C = locked_compliance(mesh, supports, locks, lock_factor)
    return LockedStiffness(K_x=float(1 / C[0, 0]), K_y=float(1 / C[1, 1]),
                           K_z=float(1 / C[2, 2]), compliance=C, counts=mesh.counts)


@dataclass
class IsotropicPoint:
    """Where K_x = K_y along an eta sweep: ``eta`` [rad], ``K`` [N/m], all ``crossings``."""

    eta: float
    K: float
    crossings: Array
    crossing_K: Array


def isotropic_point(eta: Array, K_x: Array, K_y: Array,
                    window: tuple[float, float] = (0.0, np.pi / 2)) -> IsotropicPoint:
    """Crossings of K_x and K_y over an eta sweep (linear interpolation of log K).

    ``eta*`` is the first crossing inside ``window`` [rad] (the paper's eta* lies
    in the flat-foldable range); raises ValueError if there is none.
    """
    g = np.log(K_x) - np.log(K_y)
    idx = np.flatnonzero(np.sign(g[:-1]) * np.sign(g[1:]) <= 0)
    idx = idx[g[idx] != g[idx + 1]]
    t = g[idx] / (g[idx] - g[idx + 1])
    cross = eta[idx] + t * (eta[idx + 1] - eta[idx])
    lk = np.log(K_x[idx]) + t * (np.log(K_x[idx + 1]) - np.log(K_x[idx]))
    cross, uniq = np.unique(np.round(cross, 12), return_index=True)
    Kc = np.exp(lk[uniq])
    inside = (cross > window[0]) & (cross < window[1])
    if not inside.any():
        raise ValueError("no crossing of K_x and K_y inside eta in "
                         f"({np.rad2deg(window[0]):g}, {np.rad2deg(window[1]):g}) deg")
    k = int(np.flatnonzero(inside)[0])
    return IsotropicPoint(eta=float(cross[k]), K=float(Kc[k]), crossings=cross, crossing_K=Kc)


def eta_sweep(cell: MiuraCell, eta: Array, theta: float, d: float, w: float = 0.01,
              t: float = 0.6e-3, **kw) -> Array:
    """Compliance matrices (n_eta, 3, 3) [m/N] of the locked basic assembly over ``eta`` [rad].

    Each eta is a new mesh (the link hinges move); every mesh is assembled
    vectorised and factorised once for its three load cases.  ``kw`` go to
    :func:`locked_stiffness` (supports, locks, lock_factor, u, v, sheet, ...).
    """
    eta = np.atleast_1d(np.asarray(eta, dtype=float))
    return np.array([locked_stiffness(cell, Link(float(e), d, w, t), theta, **kw).compliance
                     for e in eta])
