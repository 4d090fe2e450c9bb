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

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import xarray as xr
from numpy.typing import NDArray

from ..geometry import Link, MiuraCell, check_theta
from ..stack import LinkSite, Sheet, Stack
from ..validation import check_count, check_range
from .linalg import factorize
from .materials import MYLAR, PAPERBOARD, Material
from .mesh import SUPPORTS, StackMesh, fixed_dofs, mesh_stack
from .model import HINGE_BEND, HINGE_FOLD, HINGE_LINK, HINGE_TIE, BarHingeModel

if TYPE_CHECKING:
    from .pipelines import StiffnessParams

__all__ = ["locked_stiffness", "LockedStiffness", "eta_sweep", "IsotropicPoint", "SUPPORTS",
           "LOCKS", "DEFAULTS", "polar_stiffness", "isotropic_point", "locked_setup",
           "locked_response", "locked_mesh", "energy_shares", "ENERGY_GROUPS",
           "stiffness_study", "StiffnessStudy", "EtaStarSearch", "READINGS", "readings_table",
           "reading_options", "layered_assembly"]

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
        """|C_xy| / sqrt(C_xx C_yy) [-]."""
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
                    lock_factor: float = DEFAULTS["lock_factor"]
                    ) -> tuple[Array, Array, BarHingeModel]:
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
                sheet_bending_factor: float = 1.0, bar_area: str = "paper",
                sheets: str = "elastic", link_panel_mesh: str = "embedded",
                n_layers: int = 2) -> StackMesh:
    """The meshed basic assembly at fold angle ``theta`` [rad] for the locked studies
    (parameters as :func:`locked_stiffness`)."""
    th = float(check_theta(theta))
    mat = link_material or Material(MYLAR.E, MYLAR.nu, link.t)
    stack = layered_assembly(cell, link, n_layers, u=tuple(u), v=v)
    return mesh_stack(stack, th, sheet=sheet, link=mat, refine=refine,
                      check_contact=check_contact, bar_area=bar_area, sheets=sheets,
                      link_panel_mesh=link_panel_mesh
                      ).with_sheet_bending_factor(sheet_bending_factor)


def layered_assembly(cell: MiuraCell, link: Link, n_layers: int = 2,
                     u: tuple[float, float] = DEFAULTS["u"], v: float = DEFAULTS["v"]
                     ) -> Stack:
    """The basic assembly with ``n_layers`` sheets of 2 x 3 panels (2: the paper's, links
    at panel-local ``v``), every gap holding its eight links on the same panels; with more
    than two layers the links sit at v = 1/3 in even gaps and 2/3 in odd ones (as
    ``Stack.uniform``), so that a middle panel carries the upper hinges of the links below
    and the lower hinges of those above at distinct points (``v`` is then not used)."""
    n = int(check_count("n_layers", n_layers, 2, 50))
    if n == 2:
        return Stack.basic_assembly(cell, link, u=tuple(u), v=v)
    sites = [LinkSite(k, i, j, uu, 1 / 3 if k % 2 == 0 else 2 / 3)
             for k in range(n - 1) for i in (0, 1) for j in (0, 2) for uu in u]
    return Stack(cell, link, [Sheet.rect(2, 3) for _ in range(n)], sites)


# The readings of Eqs. FBStiffness / BarArea compared in the readings table (docs/mechanics.md,
# "Readings"): name -> (bar_area, sheets) of :func:`~.mesh.mesh_stack`.
READINGS: dict[str, dict[str, str]] = {
    "paper": {},  # the equations as printed
    "merlin": dict(bar_area="merlin"),  # bars matched to the continuum membrane (~E t)
    "rigid_sheets": dict(sheets="rigid"),  # only the creases and the links deform
    "merlin_rigid_sheets": dict(bar_area="merlin", sheets="rigid"),
    "rigid_link_panels": dict(link_panel_mesh="rigid"),  # the link-carrying panels only
    "tied_link_panels": dict(link_panel_mesh="tied"),  # N4B5 panels, links tied to them
}
READING_DEFAULTS = dict(bar_area="paper", sheets="elastic", link_panel_mesh="embedded")


def reading_options(name: str) -> dict[str, str]:
    """The mesh options (bar_area, sheets, link_panel_mesh) of reading ``name``."""
    return {**READING_DEFAULTS, **READINGS[name]}


ENERGY_GROUPS = ("link_bars", "sheet_bars", "link_bending", "link_hinges",
                 "bending_link_panels", "bending_plain_panels", "sheet_folds", "locks", "ties")


def energy_shares(cell: MiuraCell, link: Link, theta: float, axis: int = 0, *,
                  supports: str = DEFAULTS["supports"], locks: str = DEFAULTS["locks"],
                  lock_factor: float = DEFAULTS["lock_factor"],
                  u: tuple[float, float] = DEFAULTS["u"], v: float = DEFAULTS["v"],
                  sheet: Material = PAPERBOARD, link_material: Material | None = None,
                  sheet_bending_factor: float = 1.0, bar_area: str = "paper",
                  sheets: str = "elastic", link_panel_mesh: str = "embedded",
                  n_layers: int = 2) -> dict[str, float]:
    """Where the strain energy of the locked stack goes under an in-plane or axial load.

    Shares (summing to 1) of the linear strain energy, load along ``axis`` (0, 1, 2 =
    x, y, z), by element group (:data:`ENERGY_GROUPS`): bars inside links / all other
    bars; bending hinges inside links / in the sheet panels that carry link nodes / in
    the other panels; link-to-panel folding hinges; unlocked sheet creases; locked
    creases; the ties of ``link_panel_mesh = "tied"`` (bars and hinges; 0 otherwise).
    ``"K"`` is 1 / (2 U) [N/m] for the 1 N load, equal to the stiffness
    K_axis (energy route: a check of the compliance).
    """
    if axis not in (0, 1, 2):
        raise ValueError(f"axis = {axis} must be 0, 1 or 2")
    mesh = locked_mesh(cell, link, theta, u=u, v=v, sheet=sheet, link_material=link_material,
                       sheet_bending_factor=sheet_bending_factor, bar_area=bar_area,
                       sheets=sheets, link_panel_mesh=link_panel_mesh, n_layers=n_layers)
    _, U, model = locked_response(mesh, supports, locks, lock_factor)
    dL, dphi = model.element_rates(model.X0, U[:, axis].reshape(-1, 3))
    e_bar = 0.5 * model.k_bar * dL**2
    e_hinge = 0.5 * model.k_hinge * dphi**2
    in_link_bar = mesh.link_bars  # all nodes in ONE link (not merely link nodes)
    tie = mesh.tie_bars
    hl = model.hinges >= mesh.n_lattice_nodes
    kind = model.hinge_kind
    sheet_bend = mesh.sheet_bending
    locked = (kind == HINGE_FOLD) & (model.k_hinge > mesh.model.k_hinge * (1 + 1e-12))
    groups = {
        "link_bars": e_bar[in_link_bar].sum(), "sheet_bars": e_bar[~in_link_bar & ~tie].sum(),
        "link_bending": e_hinge[(kind == HINGE_BEND) & ~sheet_bend].sum(),
        "link_hinges": e_hinge[kind == HINGE_LINK].sum(),
        "bending_link_panels": e_hinge[sheet_bend & hl.any(axis=1)].sum(),
        "bending_plain_panels": e_hinge[sheet_bend & ~hl.any(axis=1)].sum(),
        "sheet_folds": e_hinge[(kind == HINGE_FOLD) & ~locked].sum(),
        "locks": e_hinge[(kind == HINGE_FOLD) & locked].sum(),
        "ties": e_bar[tie].sum() + e_hinge[kind == HINGE_TIE].sum(),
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
                     sheet_bending_factor: float = 1.0, bar_area: str = "paper",
                     sheets: str = "elastic", link_panel_mesh: str = "embedded",
                     n_layers: int = 2) -> LockedStiffness:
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
    bar_area, sheets, link_panel_mesh : readings of the bar areas ("paper", "merlin"), the
        sheets ("elastic", "rigid") and the link-carrying panels ("embedded", "rigid"), see
        :func:`~.mesh.mesh_stack`.
    n_layers : sheets of the assembly (:func:`layered_assembly`; 2: the paper's); the load
        acts on the top sheet, the supports and locks on the bottom one.

    >>> import numpy as np
    >>> cell = MiuraCell(0.04, 0.04, np.deg2rad(60))
    >>> Kx, Ky, Kz = locked_stiffness(cell, Link(np.deg2rad(56), 0.02), np.deg2rad(45))
    >>> bool(Kz > max(Kx, Ky) > 0)
    True
    """
    mesh = locked_mesh(cell, link, theta, u=u, v=v, sheet=sheet, link_material=link_material,
                       refine=refine, check_contact=check_contact,
                       sheet_bending_factor=sheet_bending_factor, bar_area=bar_area,
                       sheets=sheets, link_panel_mesh=link_panel_mesh, n_layers=n_layers)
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


# ---------------------------------------------------------------- the stiffness study
class EtaStarSearch:
    """eta* and K* of the locked basic assembly, refined on a search grid of eta.

    ``params``: a :class:`~origami_core.mechanics.pipelines.StiffnessParams` (geometry,
    materials and the open choices); ``step`` [rad]: the grid spacing over (0, 90] deg.
    Every call may override the cell, the fold angle ``theta`` [rad], the link ``d``, ``w``,
    ``t`` [m] and any keyword of :func:`locked_stiffness` (supports, locks, ...).
    """

    def __init__(self, params: StiffnessParams, step: float) -> None:
        p = self.params = params
        self.cell = MiuraCell(p.a, p.b, p.gamma)
        self.base = dict(supports=p.supports, locks=p.locks, lock_factor=p.lock_factor,
                         sheet_bending_factor=p.sheet_bending_factor,
                         u=(p.u1, p.u2), v=p.v, sheet=Material(p.E1, p.nu, p.t1),
                         bar_area=p.bar_area, sheets=p.sheets,
                         link_panel_mesh=p.link_panel_mesh, n_layers=p.n_layers)
        self.grid = np.arange(step, np.pi / 2 + 1e-12, step)

    def link_material(self, t: float) -> Material:
        """The links' material at thickness ``t`` [m]."""
        return Material(self.params.E2, self.params.nu, t)

    def sweep(self, eta: Array, cell: MiuraCell | None = None, theta: float | None = None,
              d: float | None = None, w: float | None = None, t: float | None = None,
              **over) -> Array:
        """Compliance matrices (n_eta, 3, 3) [m/N] over ``eta`` [rad] (:func:`eta_sweep`)."""
        p = self.params
        t = p.t if t is None else t
        return eta_sweep(self.cell if cell is None else cell, eta,
                         p.theta if theta is None else theta, p.d if d is None else d,
                         p.w if w is None else w, t, link_material=self.link_material(t),
                         **{**self.base, **over})

    def star(self, coarse: bool = False, **over) -> tuple[float, float]:
        """(eta* [rad], K* [N/m]) on the search grid (every other point with ``coarse``);
        NaN where fewer than two grid points mesh or K_x and K_y do not cross."""
        ok, rows = [], []
        for e in self.grid[1::2] if coarse else self.grid:  # coarse: the exponent fits
            try:
                rows.append(self.sweep([e], **over)[0])
                ok.append(e)
            except ValueError:  # wide links do not fit the panel at this eta: drop it
                pass
        if len(ok) < 2:
            return np.nan, np.nan
        grid, Cs = np.array(ok), np.array(rows)
        try:  # a choice with no K_x = K_y crossing gives NaN (reported)
            ip = isotropic_point(grid, 1 / Cs[:, 0, 0], 1 / Cs[:, 1, 1])
        except ValueError:
            return np.nan, np.nan
        return ip.eta, ip.K

    def star_near(self, guess: float, coarse: bool = False, **over) -> tuple[float, float]:
        """(eta* [rad], K* [N/m]) as :meth:`star`, but the grid is walked outwards from
        ``guess`` [rad] and stops at the first K_x = K_y sign change between neighbouring
        grid points: the same grid and interpolation, so the same crossing wherever it is
        the one nearest ``guess`` (a few solves instead of the whole grid); NaN where the
        whole grid has none, :meth:`star` where a grid point does not mesh."""
        grid = self.grid[1::2] if coarse else self.grid
        order = np.argsort(np.abs(grid - guess), kind="stable")
        g: dict[int, float] = {}
        Kx: dict[int, float] = {}
        for i in order:
            try:
                C = self.sweep([grid[i]], **over)[0]
            except ValueError:  # does not mesh at this eta: search the whole grid
                return self.star(coarse=coarse, **over)
            Kx[i], g[i] = 1 / C[0, 0], float(np.log(C[1, 1] / C[0, 0]))  # log K_x / K_y
            for j in (i - 1, i + 1):
                lo, hi = min(i, j), max(i, j)
                if j in g and np.sign(g[lo]) * np.sign(g[hi]) <= 0 and g[lo] != g[hi]:
                    ip = isotropic_point(grid[[lo, hi]], np.array([Kx[lo], Kx[hi]]),
                                         np.array([Kx[lo], Kx[hi]]) / np.exp(
                                             [g[lo], g[hi]]), window=(0.0, np.pi))
                    return ip.eta, ip.K
        return np.nan, np.nan  # every grid point walked: no crossing (as star would say)

    def exponent(self, name: str, factors: Array, rows: list[tuple[str, str, float, float]],
                 tag: str = "", near: float | None = None, **over) -> float:
        """Log-log slope of K* against the link's ``name`` ("d", "w" or "t") scaled by
        ``factors``; each K* is appended to ``rows`` as ("scale_<name><tag>", value, NaN, K*).
        ``near`` [rad]: search each K* from there (:meth:`star_near`) instead of the grid."""
        p = self.params
        vals = {"d": p.d, "w": p.w, "t": p.t}[name] * factors
        ks = np.array([(self.star(**{name: float(v)}, coarse=True, **over) if near is None
                        else self.star_near(near, **{name: float(v)}, coarse=True, **over))[1]
                       for v in vals])
        ok = np.isfinite(ks)
        for v, kk in zip(vals, ks, strict=True):
            rows.append((f"scale_{name}{tag}", f"{v:g}", np.nan, kk))
        return (float(np.polyfit(np.log(vals[ok]), np.log(ks[ok]), 1)[0])
                if ok.sum() >= 2 else float("nan"))


@dataclass
class StiffnessStudy:
    """The result of :func:`stiffness_study`: its Dataset and the numbers the summary reads.

    ``eta`` [rad], ``K`` (n_eta, 3) [N/m]; ``coarse``: the K_x = K_y crossings on the eta
    grid; ``eta_star`` [rad], ``K_star`` [N/m] refined on the search grid; ``K_xy_all``
    (n_eta, n_phi) [N/m]; ``reachable`` (n_eta,): theta within the locking angle;
    ``coupling`` at eta*; ``energy_shares`` {"x", "y": :func:`energy_shares`};
    ``gammas`` [rad] with ``eta_star_gamma`` [rad] and ``K_star_gamma`` [N/m];
    ``sensitivity``: rows (parameter, value, eta* [rad], K* [N/m]); ``exponents`` and
    ``exponents_stiff`` (the sheets' K_B times ``stiff_factor``): K* ~ d, w, t;
    ``K_star_over_K_xy_max_theta`` {theta [deg]: K* / max K_xy over all eta};
    ``wall_s`` [s]; ``readings``: :func:`readings_table`.
    """

    dataset: xr.Dataset
    eta: Array
    K: Array
    coarse: IsotropicPoint
    eta_star: float
    K_star: float
    K_xy_all: Array
    reachable: NDArray[np.bool_]
    coupling: float
    energy_shares: dict[str, dict[str, float]]
    gammas: Array
    eta_star_gamma: Array
    K_star_gamma: Array
    sensitivity: list[tuple[str, str, float, float]]
    exponents: dict[str, float]
    exponents_stiff: dict[str, float]
    stiff_factor: float | None
    K_star_over_K_xy_max_theta: dict[float, float]
    wall_s: float
    readings: dict[str, dict[str, float | str]] = field(default_factory=dict)


def _sensitivity(search: EtaStarSearch, quick: bool
                 ) -> tuple[list[tuple[str, str, float, float]], dict[str, float],
                            dict[str, float], float | None]:
    """eta* and K* under each open choice, and the K* exponents of d, w, t (rows,
    exponents, exponents with stiff sheet panels, their K_B factor)."""
    p = search.params
    star = search.star
    rows: list[tuple[str, str, float, float]] = []
    for th in p.sens_theta[::2] if quick else p.sens_theta:
        rows.append(("theta_deg", f"{np.rad2deg(th):g}", *star(theta=th)))
    for s in (("axis", "clamped") if quick else ("axis", "edge", "corner", "clamped")):
        rows.append(("supports", s, *star(supports=s)))
    for lk in (("a_line", "all") if quick else ("a_line", "mixed_j1", "mixed_j2", "all",
                                                "none")):
        rows.append(("locks", lk, *star(locks=lk)))
    for lf in (p.sens_lock_factor[::2] if quick else p.sens_lock_factor):
        rows.append(("lock_factor", f"{lf:g}", *star(lock_factor=lf)))
    for u1 in p.sens_u1:
        rows.append(("u1", f"{u1:.3g}", *star(u=(u1, 1 - u1))))
    for sb in (p.sens_sheet_bending[-1:] if quick else p.sens_sheet_bending):
        rows.append(("sheet_bending_factor", f"{sb:g}", *star(sheet_bending_factor=sb)))
    facs = np.array(p.scale_factors)
    exps = {name: search.exponent(name, facs, rows) for name in ("d", "w", "t")}
    exps_stiff: dict[str, float] = {}
    stiff = None
    if p.sens_sheet_bending and not quick:
        stiff = max(p.sens_sheet_bending)
        exps_stiff = {name: search.exponent(name, facs, rows, f"_kb{stiff:g}",
                                            sheet_bending_factor=stiff)
                      for name in ("d", "w", "t")}
    return rows, exps, exps_stiff, stiff if exps_stiff else None


def readings_table(search: EtaStarSearch, eta_star: float, K_star: float,
                   exponents: dict[str, float], quick: bool = False
                   ) -> dict[str, dict[str, float | str]]:
    """eta* [deg], K* [N/m] and the K* exponents of d, w, t under each reading of
    :data:`READINGS` (bar areas x sheets), the other choices those of ``search``.

    The row of the params' own reading is the study's ``eta_star`` [rad], ``K_star`` and
    ``exponents`` (so it equals the summary's headline); the others are searched on the
    same grid (eta*: the whole grid; the exponents on the coarse grid as the study's,
    each K* from the reading's eta*, :meth:`EtaStarSearch.star_near`).  ``quick``: eta*
    walked from the study's (:meth:`EtaStarSearch.star_near`), no exponents (NaN) but the
    params' own reading's.
    """
    p = search.params
    facs = np.array(p.scale_factors)

    table: dict[str, dict[str, float | str]] = {}
    own = {k: getattr(p, k) for k in READING_DEFAULTS}
    for name in READINGS:
        over = reading_options(name)
        if over == own:
            e, k, ex = eta_star, K_star, exponents
        else:
            e, k = search.star_near(eta_star, **over) if quick else search.star(**over)
            near = e if np.isfinite(e) else eta_star
            ex = ({} if quick else  # quick: eta* and K* only (the exponents cost 12 K*)
                  {n: search.exponent(n, facs, [], near=near, **over) for n in ("d", "w", "t")})
        table[name] = {**over, "eta_star_deg": float(np.rad2deg(e)), "K_star_N_per_m": float(k),
                       **{f"exponent_{n}": float(ex.get(n, np.nan)) for n in ("d", "w", "t")}}
    return table


def stiffness_study(p: StiffnessParams, quick: bool = False) -> StiffnessStudy:
    """The locked-stiffness study of the ``stiffness`` pipeline (Sec. "Directional stiffness").

    K_x, K_y, K_z over eta, eta* and K* (refined on a search grid), the polar K_xy, the
    energy shares at eta*, eta*(gamma), and (``p.sensitivity``) eta* and K* under each open
    choice and the K* exponents of d, w, t.  ``quick``: 37 eta samples, a 3 deg search
    grid and every other sensitivity value.
    """
    from ..kinematics import locking_angle_grid

    t0 = time.perf_counter()
    search = EtaStarSearch(p, np.deg2rad(3.0) if quick else p.search_step)
    cell = search.cell
    eta = np.linspace(0.0, np.pi, min(p.n_eta, 37) if quick else p.n_eta)
    C = search.sweep(eta)
    K = 1.0 / np.einsum("nii->ni", C)
    coarse = isotropic_point(eta, K[:, 0], K[:, 1])
    eta_star, K_star = search.star()  # refined on the search grid
    C_star = search.sweep([eta_star])[0]
    phi = np.linspace(0.0, 2 * np.pi, 73)
    polar_eta = np.array(sorted(set(np.round(list(p.polar_eta) + [eta_star], 12))))
    Kxy = polar_stiffness(search.sweep(polar_eta), phi)
    Kxy_all = polar_stiffness(C, phi)
    coupling = abs(0.5 * (C_star[0, 1] + C_star[1, 0])) / np.sqrt(C_star[0, 0] * C_star[1, 1])
    # where the strain energy goes at eta* (why the K* exponents differ from the paper's)
    shares = {ax: energy_shares(cell, Link(eta_star, p.d, p.w, p.t), p.theta, i,
                                link_material=search.link_material(p.t), **search.base)
              for i, ax in enumerate("xy")}
    gammas = np.array(p.gammas[::3] if quick else p.gammas)
    gs = [search.star(cell=MiuraCell(p.a, p.b, float(g))) for g in gammas]
    eta_g = np.array([s[0] for s in gs])
    K_g = np.array([s[1] for s in gs])
    rows, exps, exps_stiff, stiff = (_sensitivity(search, quick) if p.sensitivity
                                     else ([], {}, {}, None))
    readings = (readings_table(search, eta_star, K_star, exps, quick)
                if p.readings and p.sensitivity else {})
    # a self-locking design cannot deploy past its locking angle: at a larger theta
    # the rigid state interpenetrates (no contact model), so such points are flagged
    lock = locking_angle_grid(cell, eta, p.d)
    reach = p.theta <= lock + 1e-12
    ds = xr.Dataset(
        {
            "K_x": ("eta", K[:, 0], dict(units="N m-1", long_name="stiffness along x")),
            "K_y": ("eta", K[:, 1], dict(units="N m-1", long_name="stiffness along y")),
            "K_z": ("eta", K[:, 2], dict(units="N m-1", long_name="stiffness along z")),
            "locking_angle": ("eta", np.rad2deg(lock), dict(
                units="deg", long_name="self-locking angle (90: flat-foldable)")),
            "reachable": ("eta", reach, dict(
                long_name="theta <= locking angle (else the rigid state interpenetrates)")),
            "compliance": (("eta", "axis", "load"), C,
                           dict(units="m N-1", long_name="mean top-node displacement per N")),
            "K_xy": (("eta_polar", "phi"), Kxy,
                     dict(units="N m-1", long_name="in-plane stiffness by load direction")),
            "eta_star_gamma": ("gamma", np.rad2deg(eta_g),
                               dict(units="deg", long_name="isotropic link orientation")),
            "K_star_gamma": ("gamma", K_g, dict(units="N m-1",
                                                long_name="isotropic in-plane stiffness")),
        },
        coords={
            "eta": ("eta", np.rad2deg(eta), dict(units="deg", long_name="link orientation")),
            "axis": ["x", "y", "z"], "load": ["x", "y", "z"],
            "eta_polar": ("eta_polar", np.rad2deg(polar_eta), dict(units="deg")),
            "phi": ("phi", np.rad2deg(phi), dict(units="deg", long_name="load direction")),
            "gamma": ("gamma", np.rad2deg(gammas), dict(units="deg")),
        },
    )
    if rows:
        ds["sens_eta_star"] = ("run", np.rad2deg([r[2] for r in rows]),
                               dict(units="deg", long_name="eta* of the sensitivity run"))
        ds["sens_K_star"] = ("run", np.array([r[3] for r in rows]),
                             dict(units="N m-1", long_name="K* of the sensitivity run"))
        ds = ds.assign_coords(run=[f"{r[0]}={r[1]}" for r in rows])
    n_nodes = locked_mesh(cell, Link(float(eta[0]), p.d, p.w, p.t), p.theta, u=(p.u1, p.u2),
                          v=p.v, n_layers=p.n_layers).model.n_nodes
    wall = time.perf_counter() - t0
    ds.attrs.update(solver="sparse LU (SuperLU), one factorisation per eta, 3 load cases",
                    mesh_nodes=n_nodes, wall_s=wall, theta_deg=float(np.rad2deg(p.theta)),
                    supports=p.supports, locks=p.locks, lock_factor=p.lock_factor)
    # K* / max K_xy over all eta (no reachability filter) at other fold angles too
    ratio_theta = {}
    for th_deg in (15.0, 30.0):
        th = float(np.deg2rad(th_deg))
        C_th = search.sweep(eta, theta=th)
        known = [r[3] for r in rows if r[:2] == ("theta_deg", f"{th_deg:g}")]
        k_th = known[0] if known else search.star(theta=th)[1]
        ratio_theta[th_deg] = float(k_th / np.nanmax(polar_stiffness(C_th, phi)))
    return StiffnessStudy(
        dataset=ds, eta=eta, K=K, coarse=coarse, eta_star=float(eta_star), K_star=float(K_star),
        K_xy_all=Kxy_all, reachable=reach, coupling=float(coupling), energy_shares=shares,
        gammas=gammas, eta_star_gamma=eta_g, K_star_gamma=K_g, sensitivity=rows,
        exponents=exps, exponents_stiff=exps_stiff, stiff_factor=stiff,
        K_star_over_K_xy_max_theta=ratio_theta, wall_s=wall, readings=readings)
