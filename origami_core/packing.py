"""Packing ratio (Tu & Filipov, Sec. 4.3): deployed volume over stowed volume.

The volume is that of the circumscribed cuboid of the whole stack; the stowed
state is theta = 85 deg, the deployed one theta = 0.  For a uniform block of
``n_layers`` identical nx x ny-panel sheets the cuboid has the closed form

    (nx S) * (ny L + V + (N - 1) |dy|) * (H + (N - 1) |dz|)

(links lie between their two panels, so they never widen the union of the
sheets' boxes); :meth:`origami_core.stack.StackState.volume` computes the same
from vertex coordinates and the tests check the two agree.  :func:`packing_ratio`
takes either a uniform block (cell and link) or any :class:`~origami_core.stack.Stack`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .geometry import Link, MiuraCell, check_theta
from .kinematics import cell_grid, link_grid, locking_angle_grid, top_offset
from .stack import Stack
from .validation import check_count

__all__ = ["block_volume", "packing_ratio", "packing_ratio_grid", "STOWED_THETA"]

STOWED_THETA = np.deg2rad(85.0)  # Sec. 4.3: "we calculate the volume when theta = 85 deg"


def block_volume(cell: MiuraCell, eta: ArrayLike, d: ArrayLike, theta: ArrayLike,
                 nx: int, ny: int, n_layers: int) -> NDArray[np.float64]:
    """Circumscribed-cuboid volume [m^3] of a uniform block on the rigid path,
    broadcast over ``eta``, ``d`` and ``theta``."""
    th = check_theta(theta)
    g = cell.geometry(th)
    off = top_offset(cell, link_grid(eta), th) * np.asarray(d, dtype=float)[..., None]
    gaps = n_layers - 1
    # the circumscribed cuboid of Sec. 4.3, from Eq. Constants and Eq. Delta_xyz
    ex = nx * g.S
    ey = ny * g.L + (g.V if nx >= 1 else 0.0) + gaps * np.abs(off[..., 1])
    ez = g.H + gaps * np.abs(off[..., 2])
    return ex * ey * ez


def packing_ratio_grid(cell: MiuraCell, eta: ArrayLike, d: ArrayLike, *, m: int = 4, n: int = 3,
                       n_layers: int = 2, theta_stowed: float = STOWED_THETA,
                       ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Packing ratios of m x n-cell blocks of ``n_layers`` over grids of eta [rad], d [m].

    A :func:`~origami_core.kinematics.cell_grid` broadcasts its gamma with eta and d.
    Returns ``(ratio, reachable)``: ``reachable`` is False where the design
    self-locks before ``theta_stowed`` (its ratio there is the geometric value
    at theta_stowed, which the folding cannot reach; mask it when plotting).
    """
    eta = link_grid(eta, d).eta
    d = np.asarray(d, dtype=float)
    if n_layers < 2:
        raise ValueError(f"n_layers = {n_layers} must be >= 2 (one layer has no deployed volume)")
    nx, ny = 2 * int(check_count("m", m, 1)), 2 * int(check_count("n", n, 1))
    # the ratio is scale-free: evaluate it in units of the panel size, so that tiny or
    # huge lengths (a = 1e-300 m) neither underflow nor overflow
    scale = max(cell.a, cell.b)
    unit = cell_grid(cell.a / scale, cell.b / scale, cell.gamma)
    d_unit = d / scale
    with np.errstate(over="ignore", invalid="ignore"):  # non-finite ratios raise below
        deployed = block_volume(unit, eta, d_unit, 0.0, nx, ny, n_layers)
        stowed = block_volume(unit, eta, d_unit, theta_stowed, nx, ny, n_layers)
        ratio = deployed / stowed
    reachable = locking_angle_grid(unit, eta, d_unit) >= theta_stowed
    if not np.all(np.isfinite(ratio)):
        raise ValueError(f"packing ratio is not finite for a = {cell.a:g} m, b = {cell.b:g} m "
                         f"and d in [{np.min(d):g}, {np.max(d):g}] m: lengths that differ by "
                         "more than double precision resolves")
    return ratio, reachable


def _locks_before(lock: float, theta_stowed: float, allow_locking: bool, what: str) -> float:
    """The fold angle [rad] a packing ratio is evaluated at: ``theta_stowed``, or the locking
    angle ``lock`` if the design self-locks first (ValueError unless ``allow_locking``)."""
    if lock >= theta_stowed:
        return theta_stowed
    if not allow_locking:
        raise ValueError(
            f"{what} self-locks at theta = {np.rad2deg(lock):.3f} deg < theta_stowed = "
            f"{np.rad2deg(theta_stowed):g} deg; pass allow_locking=True for the ratio at the "
            "locking angle")
    return lock


def packing_ratio(design: MiuraCell | Stack, link: Link | None = None, *, m: int = 4, n: int = 3,
                  n_layers: int = 2, theta_stowed: float = STOWED_THETA,
                  allow_locking: bool = False) -> float:
    """Packing ratio (Sec. 4.3): deployed cuboid volume (theta = 0) over the stowed one.

    ``design`` is a :class:`~origami_core.stack.Stack` (any layers, masks and links: the
    volumes of its states' vertex bounding boxes), or a :class:`MiuraCell` with ``link``
    for a uniform m x n-cell block of ``n_layers`` (closed form; the paper's 4 x 3 x 2
    default).  The stowed state is ``theta_stowed`` [rad] (85 deg).  A design that
    self-locks before it cannot reach it: ValueError unless ``allow_locking`` (then the
    ratio at its locking angle is returned).

    >>> cell = MiuraCell(0.04, 0.04, np.deg2rad(60))
    >>> round(packing_ratio(cell, Link(np.deg2rad(60), 0.08)), 2)
    6.55
    >>> round(packing_ratio(Stack.uniform(cell, Link(np.deg2rad(60), 0.08), 2, 8, 6)), 2)
    6.55
    """
    theta_stowed = float(check_theta(theta_stowed, "theta_stowed"))
    if isinstance(design, Stack):
        if link is not None:
            raise TypeError("packing_ratio(stack) takes no link: the stack has its own")
        what = (f"eta = {np.rad2deg(design.link.eta):g} deg, d = {design.link.d:g} m"
                if design.n_gaps else "the stack")
        lock = design.link_class.locking_angle if design.n_gaps else np.pi / 2
        th = _locks_before(lock, theta_stowed, allow_locking, what)
        return design.state(0.0).volume / design.state(th).volume
    if link is None:
        raise TypeError("packing_ratio(cell, link): a MiuraCell needs a Link")
    cell = design
    ratio, ok = packing_ratio_grid(cell, link.eta, link.d, m=m, n=n, n_layers=n_layers,
                                   theta_stowed=theta_stowed)
    if bool(ok):
        return float(ratio)
    lock = float(locking_angle_grid(cell, link.eta, link.d))
    th = _locks_before(lock, theta_stowed, allow_locking,
                       f"eta = {np.rad2deg(link.eta):g} deg, d = {link.d:g} m")
    r, _ = packing_ratio_grid(cell, link.eta, link.d, m=m, n=n, n_layers=n_layers,
                              theta_stowed=th)
    return float(r)
