"""Rigid-folding kinematics of a spaced Miura stack (Tu & Filipov, Sec. 3.1 and 4.1).

All functions broadcast over numpy arrays of ``theta`` (and of ``eta`` and ``d``
where they take them explicitly, and of the sector angle of a :func:`cell_grid`),
return radians, and never return NaN.

Conventions, checked against an independent 3-D closure in the tests:

* the paper's constants (Eq. Constants) simplify to ``c3 = a cos(eta)`` and
  ``c6 = b cos(gamma - eta)``;
* the offset of the upper sheet is ``R (0, d cos(beta), -d sin(beta))`` with the
  paper's rotation matrix R (its third column is the *downward* panel normal);
  read literally with ``+d sin(beta)`` the text gives ``pi - beta``, a link
  through the panel;
* the general solution (Eq. GeneralSolution) is printed with a plain arctan; we
  use the atan2 branch that lands in [0, pi], so beta > pi/2 for eta > pi/2;
* as theta -> pi/2 the compatibility equation gives beta -> 0 (eta < pi/2) or
  beta -> pi (eta > pi/2), not pi/2 as the text of Sec. 4.1 says.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .geometry import SNAP, Link, MiuraCell, MiuraGeometry, check_theta, triangle_wave
from .validation import check_range

__all__ = [
    "compat_constants",
    "sway_angle",
    "top_offset",
    "contact_margin",
    "ridge_crossings",
    "contact_margin_min",
    "SwayBranches",
    "sway_branches",
    "LinkClass",
    "classify",
    "classify_link",
    "locking_angle",
    "is_double_branch",
    "locking_angle_grid",
    "flat_foldable_grid",
    "link_grid",
    "cell_grid",
]

Array = NDArray[np.float64]


def _cos_eta(eta: Array) -> Array:
    """cos(eta), exactly 0 at eta = pi/2 (float pi/2 gives 6e-17, which would pick a branch)."""
    return np.where(np.abs(eta - np.pi / 2) < SNAP, 0.0, np.cos(eta))


def compat_constants(cell: MiuraCell, eta: ArrayLike, theta: ArrayLike) -> tuple[Array, ...]:
    """The paper's c1..c6 (Eq. Constants) broadcast over ``eta`` and ``theta``."""
    return _constants(cell, eta, cell.geometry(theta))


def _constants(cell: MiuraCell, eta: ArrayLike, g: MiuraGeometry) -> tuple[Array, ...]:
    """c1..c6 from the cell's geometry ``g`` at the fold angles (computed once by callers
    that also need H and L)."""
    eta = np.asarray(eta, dtype=float)
    # Eq. Constants
    c1 = g.L
    c2 = cell.a * np.sin(g.psi)  # = H
    c3 = np.sqrt(g.L**2 + c2**2) * _cos_eta(eta)  # = a cos(eta)
    c4 = -g.S
    c5 = cell.b * np.cos(g.xi)  # = V
    c6 = np.sqrt(g.S**2 + c5**2) * np.cos(cell.gamma - eta)  # = b cos(gamma - eta)
    return np.broadcast_arrays(c1, c2, c3, c4, c5, c6)


def _norms(c: tuple[Array, ...]) -> tuple[Array, Array]:
    c1, c2, c3, c4, c5, c6 = c
    n1 = np.sqrt((c3 * c4) ** 2 + (c2 * c6) ** 2 + (c1 * c6 - c3 * c5) ** 2)
    n2 = np.sqrt((c2 * c5) ** 2 + (c2 * c4) ** 2 + (c1 * c4) ** 2)
    return n1, n2


def _beta_general(cell: MiuraCell, eta: ArrayLike, theta: ArrayLike) -> Array:
    c = compat_constants(cell, eta, theta)
    return _beta_of(c, _norms(c), theta)


def _beta_of(c: tuple[Array, ...], norms: tuple[Array, Array], theta: ArrayLike) -> Array:
    """beta [rad] on the rigid path from the constants ``c`` and their ``norms``."""
    c1, c2, c3, c4, c5, c6 = c
    n1, n2 = norms
    # Eq. Final_Eq: (-c3 c4 / n1) cos(beta) = (c2 c5 / n2) sin(beta), both sides times n1 n2;
    # Eq. GeneralSolution with the atan2 branch in [0, pi]
    beta = np.arctan2(-c3 * c4 * n2, c2 * c5 * n1)
    beta = np.where(beta < 0.0, beta + np.pi, beta)
    # theta = 0 (Special Case 2, and Special Case 3 with eta = pi/2): the deployed state,
    # links upright; the other members of the singular family come from sway_branches.
    th = np.broadcast_to(np.asarray(theta, dtype=float), beta.shape)
    return np.where(th == 0.0, np.pi / 2, beta)


def sway_angle(cell: MiuraCell, link: Link, theta: ArrayLike) -> Array:
    """Link rotation angle beta [rad] in [0, pi] on the rigid folding path.

    Parameters
    ----------
    cell : the Miura cell (a, b, gamma).
    link : the link (only ``eta`` matters: beta depends on gamma, eta, theta,
        not on a, b or d).
    theta : fold angle(s) [rad] in [0, pi/2].

    Special cases (Sec. 4.1): theta = 0 gives beta = pi/2 (links upright);
    eta = pi/2 gives beta = 0 for theta > 0 (Special Case 1, the beta = pi
    root penetrates); eta = 0 or pi returns the symmetric member of the
    singular family.  The sway branches are in :func:`sway_branches`.

    >>> cell = MiuraCell(0.04, 0.04, np.deg2rad(60))
    >>> float(np.rad2deg(sway_angle(cell, Link(np.deg2rad(60), 0.02), 0.0)))
    90.0
    """
    th = check_theta(theta)
    return _beta_general(cell, link.eta, th)


def top_offset(cell: MiuraCell, link: Link, theta: ArrayLike, beta: ArrayLike | None = None,
               ) -> Array:
    """Offset (dx, dy, dz) [m] of the upper sheet over the lower one, shape ``(..., 3)``.

    Eq. Delta_xyz, i.e. ``R (0, d cos beta, -d sin beta)``.  ``beta`` defaults to
    the rigid path :func:`sway_angle`; pass it to evaluate a sway state.
    """
    th = check_theta(theta)
    c, (n1, n2), cb, sb = _offset_terms(cell, link, cell.geometry(th), beta)
    c1, c2, c3, c4, c5, c6 = c
    # Eq. Delta_xyz
    dx = link.d * (-c3 * c4 * cb / n1 - c2 * c5 * sb / n2)
    return np.stack(np.broadcast_arrays(dx, *_offset_yz(link, c, (n1, n2), cb, sb)), axis=-1)


def _offset_terms(cell: MiuraCell, link: Link, g: MiuraGeometry, beta: ArrayLike | None,
                  ) -> tuple[tuple[Array, ...], tuple[Array, Array], Array, Array]:
    """Constants, norms, cos(beta), sin(beta) of Eq. Delta_xyz at the geometry ``g`` (beta
    on the rigid path if None, in [0, pi] by construction; a given beta is validated in
    [0, 180] deg); evaluated once for the offset and the margin."""
    c = _constants(cell, link.eta, g)
    norms = _norms(c)
    if beta is None:
        beta = _beta_of(c, norms, g.theta)
    else:
        beta = np.asarray(beta, dtype=float)
        check_range("beta", np.rad2deg(beta), 0.0, 180.0, unit="deg")
    return c, norms, np.cos(beta), np.sin(beta)


def _offset_yz(link: Link, c: tuple[Array, ...], norms: tuple[Array, Array], cb: Array,
               sb: Array) -> tuple[Array, Array]:
    """dy, dz [m] of Eq. Delta_xyz (the two the contact condition reads)."""
    c1, c2, c3, c4, c5, c6 = c
    n1, n2 = norms
    d = link.d
    dy = d * ((c1 * c6 - c3 * c5) * cb / n1 + c2 * c4 * sb / n2)
    dz = d * (c2 * c6 * cb / n1 - c1 * c4 * sb / n2)
    return dy, dz


def link_grid(eta: ArrayLike, d: ArrayLike = 1.0) -> Link:
    """A :class:`Link` whose ``eta`` [rad] and ``d`` [m] are arrays, for vectorised maps.

    The scalar constructor validates one design; this one checks whole grids.
    """
    eta = np.asarray(eta, dtype=float)
    d = np.asarray(d, dtype=float)
    check_range("eta", np.rad2deg(eta), 0.0, 180.0, unit="deg")
    check_range("d", d, 0.0, lo_open=True, unit="m")
    lk = Link.__new__(Link)
    object.__setattr__(lk, "eta", eta)
    object.__setattr__(lk, "d", d)
    object.__setattr__(lk, "w", 0.01)
    object.__setattr__(lk, "t", 0.6e-3)
    return lk


def cell_grid(a: float, b: float, gamma: ArrayLike) -> MiuraCell:
    """A :class:`MiuraCell` with sides ``a``, ``b`` [m] whose sector angle ``gamma`` [rad]
    is an array, for maps over gamma.

    The functions of this module broadcast its gamma with eta, d and theta (as they do the
    arrays of :func:`link_grid`); the scalar constructor validates one cell, this one the
    whole grid (gamma in (0, 90) deg).
    """
    gamma = np.asarray(gamma, dtype=float)
    check_range("gamma", np.rad2deg(gamma), 0.0, 90.0, lo_open=True, hi_open=True, unit="deg")
    cell = MiuraCell(a, b, np.pi / 4)  # validates a and b
    object.__setattr__(cell, "gamma", gamma)
    return cell


def _by_rows(cell: MiuraCell, eta: ArrayLike, d: ArrayLike,
             rows_fn: Callable[[MiuraCell, Array, Array], np.ndarray]) -> np.ndarray:
    """``rows_fn(cell, eta, d)`` over the designs broadcast from (cell.gamma, eta, d), as one
    axis of rows (gamma, eta, d of shape (R,)), :data:`ROWS_PER_PASS` rows at a time; its
    results (shape (..., R)) are put back in the broadcast shape, ``(..., *shape)``."""
    eta = link_grid(eta, d).eta
    d = np.asarray(d, dtype=float)
    gamma = np.asarray(cell.gamma, dtype=float)
    shape = np.broadcast_shapes(gamma.shape, eta.shape, d.shape)
    g_b, eta_b, d_b = (np.broadcast_to(v, shape).ravel() for v in (gamma, eta, d))
    parts = [rows_fn(cell_grid(cell.a, cell.b, g_b[rows]), eta_b[rows], d_b[rows])
             for rows in (slice(s, s + ROWS_PER_PASS)
                          for s in range(0, max(g_b.size, 1), ROWS_PER_PASS))]
    out = np.concatenate(parts, axis=-1)
    return out.reshape(out.shape[:-1] + shape)


ROWS_PER_PASS = 4096
"""Designs evaluated together by :func:`locking_angle_grid` and :func:`contact_margin_min`
(their (designs x fold angles) arrays stay ~12 MB; a design's result does not depend on
which others share its pass)."""


def contact_margin(cell: MiuraCell, link: Link, theta: ArrayLike,
                   beta: ArrayLike | None = None) -> Array:
    """Clearance [m] of the upper sheet above the lower one (Eq. Condition_Contact).

    ``dz - H tri(dy / L)`` where tri is the triangle wave of the Miura profile:
    the panels touch or penetrate where this is <= 0.  Exact for the sheets as
    zero-thickness surfaces (the profile is the same at every x because dx = 0).
    """
    th = check_theta(theta)
    g = cell.geometry(th)
    dy, dz = _offset_yz(link, *_offset_terms(cell, link, g, beta))
    # Eq. Condition_Contact: the lower profile is H tri(y / L); contact where dz <= it
    return dz - g.H * triangle_wave(dy / g.L)


@dataclass(frozen=True)
class SwayBranches:
    """The two branches of a double-branch design (eta = 0, pi/2 or pi).

    ``sway_beta``: beta [rad] along the sway branch (Path (i)) at theta = 0,
    from 0 to pi; ``theta`` and ``fold_beta``: the folding branch (Path (ii)).
    ``shared_beta``: beta where the two branches meet at theta = 0.
    """

    sway_beta: Array
    theta: Array
    fold_beta: Array
    shared_beta: float


def is_double_branch(link: Link) -> bool:
    """True for eta = 0, pi/2, pi (within 1e-12 rad): a sway branch exists at theta = 0."""
    return bool(min(abs(link.eta), abs(link.eta - np.pi / 2), abs(link.eta - np.pi)) < SNAP)


def sway_branches(cell: MiuraCell, link: Link, theta: ArrayLike | None = None,
                  n_sway: int = 181) -> SwayBranches:
    """Both branches of a double-branch design (Fig. Kinematics, black and red lines).

    Raises ValueError for an eta that is not 0, 90 or 180 deg (those designs
    have one branch).  For eta = pi/2 the folding branch is beta = 0 for
    theta > 0 and meets the sway branch at beta = 0; for eta = 0 or pi it is
    the symmetric general solution, which meets the sway branch at pi/2.
    """
    if not is_double_branch(link):
        raise ValueError(
            f"eta = {np.rad2deg(link.eta):g} deg has a single branch; sway branches exist "
            "only for eta in {0, 90, 180} deg"
        )
    th = check_theta(np.linspace(0.0, np.pi / 2, 91) if theta is None else theta)
    fold = _beta_general(cell, link.eta, th)
    perpendicular = abs(link.eta - np.pi / 2) < SNAP
    if perpendicular:
        fold = np.zeros_like(th)  # Path (ii): beta = 0 from (theta, beta) = (0, 0) on
    return SwayBranches(
        sway_beta=np.linspace(0.0, np.pi, n_sway),
        theta=th,
        fold_beta=fold,
        shared_beta=0.0 if perpendicular else np.pi / 2,
    )


# ----------------------------------------------------------------- classification

def ridge_crossings(cell: MiuraCell, link: Link, m: ArrayLike) -> tuple[Array, NDArray[np.bool_]]:
    """Fold angles [rad] where the upper sheet passes over ridge ``m`` of the lower one.

    Ridge m (odd) of the lower profile ``H tri(y / L)`` is at ``|y| = m L``; on the rigid
    path the offset's ``|dy| / L`` rises monotonically from 0 (theta = 0) to
    ``(d / a) |sin(gamma - eta)| / cos(gamma)`` (theta = pi/2), and equals ``m`` at

        tan(theta_m) = m |cos(eta)| / sqrt((d / a)^2 sin^2(gamma - eta) - m^2 cos^2(gamma))

    (Eq. Condition_1 and the rectangular link put the offset along ``e_x x hinge``;
    then ``(dy / L)^2 = (d/a)^2 sin^2(gamma - eta) sin^2(theta) / (cos^2(eta) -
    (sin^2(gamma) - sin^2(eta)) sin^2(theta))``).  There the margin of
    :func:`contact_margin` has its V-shaped minima ``dz - H``.

    ``link`` may hold arrays of eta [rad] and d [m] (:func:`link_grid`); ``m`` broadcasts
    with them.  Returns ``(theta, exists)``: ``exists`` is False where the offset never
    reaches ridge m before the flat state (theta is pi/2 there), and for eta = pi/2.
    """
    eta = np.asarray(link.eta, dtype=float)
    r = np.asarray(link.d, dtype=float) / cell.a
    m = np.asarray(m, dtype=float)
    g = cell.gamma
    num = m * np.abs(_cos_eta(eta))
    rad = (r * np.sin(g - eta)) ** 2 - (m * np.cos(g)) ** 2
    exists = (num > 0.0) & (rad > 0.0)
    # Eq. Condition_Contact's ridges |dy| = m L (n = ceil(dy / L) changes parity there)
    theta = np.where(exists, np.arctan2(num, np.sqrt(np.maximum(rad, 0.0))), np.pi / 2)
    return theta, exists


def _ridge_count(cell: MiuraCell, link: Link, theta: Array) -> Array:
    """Number of odd ridges ``m`` with ``|dy| / L >= m`` at fold angle ``theta`` (closed form)."""
    eta = np.asarray(link.eta, dtype=float)
    r = np.asarray(link.d, dtype=float) / cell.a
    s2 = np.sin(theta) ** 2
    den = _cos_eta(eta) ** 2 - (np.sin(cell.gamma) ** 2 - np.sin(eta) ** 2) * s2
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.sqrt(np.where(den > 0.0, (r * np.sin(cell.gamma - eta)) ** 2 * s2 / den, np.inf))
    return np.floor((np.minimum(u, 1e9) + 1.0) / 2.0)


def _ridge_blocks(cell: MiuraCell, link: Link, theta_max: Array, rows: int):
    """Yield ``(m, theta, exists)`` for the odd ridges passed below ``theta_max`` [rad], in
    blocks of ascending m (memory bounded: about 2^20 values per block)."""
    n = int(np.max(_ridge_count(cell, link, theta_max[..., None]), initial=0.0))
    block = max(1, min(n, 2**20 // max(rows, 1)))
    for start in range(0, n, block):
        m = 2.0 * np.arange(start, min(n, start + block)) + 1.0
        theta, exists = ridge_crossings(cell, link, m)
        yield m, theta, exists & (theta < theta_max[..., None])


def _theta_samples(n_theta: int) -> Array:
    """Fold angles (0, pi/2) sampled uniformly plus 20 clustered geometrically towards pi/2
    (down to 1e-11 rad from it), where designs near a boundary touch."""
    return np.union1d(np.linspace(0.0, np.pi / 2, n_theta + 1)[1:-1],
                      np.pi / 2 - np.logspace(-1.5, -11, 20))


def _golden_min(f, a: Array, b: Array, iters: int) -> tuple[Array, Array]:
    """Golden-section search for the minimum of ``f`` on [a, b] (arrays, elementwise):
    returns ``(argmin, min)`` after ``iters`` steps (bracket shrinks by 0.618 each)."""
    phi = (np.sqrt(5.0) - 1.0) / 2.0
    c, e = b - phi * (b - a), a + phi * (b - a)
    fc, fe = f(c), f(e)
    for _ in range(iters):
        left = fc < fe
        b = np.where(left, e, b)
        a = np.where(left, a, c)
        c, e = np.where(left, b - phi * (b - a), e), np.where(left, c, a + phi * (b - a))
        f_new = f(np.where(left, c, e))
        fc, fe = np.where(left, f_new, fe), np.where(left, fc, f_new)
    return np.where(fc < fe, c, e), np.minimum(fc, fe)


def _local_minima(cell: MiuraCell, eta: Array, d: Array, th: Array, mg: Array,
                  keep: NDArray[np.bool_], iters: int) -> tuple[NDArray[np.int64], Array, Array]:
    """Refine the local minima of a sampled margin by golden-section search.

    ``eta``, ``d`` (and ``cell.gamma``, or a scalar gamma): the designs, shape (R,);
    ``th`` (n,) the samples, ``mg`` (R, n) the
    margin there; ``keep`` (R, n - 2) which interior samples may be refined.  Each
    interior sample below its left and not above its right neighbour is refined on its
    two neighbouring intervals (only these points are evaluated: a sparse set, not the
    grid).  Returns
    ``(rows, theta, margin)``: the design index of each refined minimum, and the minimum.
    """
    inner = keep & (mg[:, 1:-1] < mg[:, :-2]) & (mg[:, 1:-1] <= mg[:, 2:])
    rows, i = np.nonzero(inner)
    lk = link_grid(eta[rows], d[rows])
    cl = cell_grid(cell.a, cell.b, np.broadcast_to(cell.gamma, eta.shape)[rows])
    t, f = _golden_min(lambda x: contact_margin(cl, lk, x), th[i], th[i + 2], iters)
    return rows, t, f


def locking_angle_grid(cell: MiuraCell, eta: ArrayLike, d: ArrayLike, n_theta: int = 361,
                       iters: int = 60) -> Array:
    """Fold angle [rad] of first panel contact, broadcast over ``eta`` and ``d``.

    Returns pi/2 where no contact happens before the flat state (flat-foldable).
    The margin of :func:`contact_margin` is evaluated at ``n_theta`` fold angles
    in (0, pi/2) plus 20 clustered towards pi/2 (:func:`_theta_samples`); exactly
    at every ridge crossing (:func:`ridge_crossings`: its V-shaped minima, whose
    penetration windows can be far narrower than the sampling); and at every
    local minimum of the samples, refined by golden-section search (a smooth dip
    next to a ridge).  The first penetration among these is refined by bisection
    (``iters`` halvings: ~1e-18 rad) from the last point known to be clear.  A
    contact closer than 1e-11 rad to the flat state counts as flat-foldable.
    eta = pi/2 touches with zero gap at every theta > 0 (margin = 0 up to rounding)
    and is flat-foldable by the paper's reading; it is mapped to pi/2 here (see
    :func:`classify`).  A :func:`cell_grid` broadcasts its gamma with eta and d (a
    design space in one call; the same values as one call per gamma).
    """
    th = _theta_samples(n_theta)
    return _by_rows(cell, eta, d, lambda c, e, dd: _locking_rows(c, e, dd, th, iters, True))


def flat_foldable_grid(cell: MiuraCell, eta: ArrayLike, d: ArrayLike, n_theta: int = 361,
                       iters: int = 60) -> NDArray[np.bool_]:
    """``locking_angle_grid(cell, eta, d, n_theta, iters) >= pi/2``, broadcast the same way
    (a :func:`cell_grid` too), without the final bisection: a design locks iff a
    penetration is found, and the bisection only moves its angle below that point."""
    th = _theta_samples(n_theta)
    return ~_by_rows(cell, eta, d, lambda c, e, dd: _locking_rows(c, e, dd, th, iters, False))


def _locking_rows(cell: MiuraCell, eta_b: Array, d_b: Array, th: Array, iters: int,
                  bisect: bool) -> Array:
    """:func:`locking_angle_grid` for designs on one axis: ``cell.gamma``, ``eta_b`` [rad]
    and ``d_b`` [m] of shape (R,); the samples ``th`` on a trailing axis.  Without
    ``bisect``: whether each design locks (bool)."""
    cell_r = cell_grid(cell.a, cell.b, cell.gamma[:, None])  # against the samples
    lk = link_grid(eta_b[:, None], d_b[:, None])
    scale = d_b * 1e-12

    # first sampled penetration
    mg = contact_margin(cell_r, lk, th)
    hit = mg < -scale[..., None]
    any_hit = hit.any(axis=-1)
    k = np.argmax(hit, axis=-1)
    lo_s = np.where(k > 0, th[np.maximum(k - 1, 0)], 0.0)
    bound = np.where(any_hit, th[k], th[-1])
    first = bound.copy()  # earliest penetrating point found so far

    # penetrating ridge crossings (exact V-shaped minima) before it
    m_first = np.zeros(eta_b.shape)
    for m, t, ok in _ridge_blocks(cell_r, lk, bound, eta_b.size):
        t_eval = np.where(ok, t, bound[..., None])
        pen = ok & (contact_margin(cell_r, lk, t_eval) < -scale[..., None])
        new = pen.any(axis=-1) & (m_first == 0)
        j = np.argmax(pen, axis=-1)
        m_first = np.where(new, m[j], m_first)
        first = np.where(new, np.take_along_axis(t_eval, j[..., None], -1)[..., 0], first)
        if np.all(m_first > 0):
            break
    t_prev, _ = ridge_crossings(cell, link_grid(eta_b, d_b), np.maximum(m_first - 2.0, 1.0))
    t_prev = np.where(m_first > 1, t_prev, 0.0)

    # penetrating smooth minima between the samples before it
    keep = (th[2:] <= bound[..., None]) & ~hit[..., 1:-1]
    rows, t_g, f_g = _local_minima(cell, eta_b, d_b, th, mg, keep, iters)
    pen = (f_g < -scale[rows]) & (t_g < first[rows])
    np.minimum.at(first, rows[pen], t_g[pen])

    found = first < bound
    locks = (any_hit | found) & (np.abs(eta_b - np.pi / 2) >= SNAP)
    if not bisect:
        return locks
    below = np.searchsorted(th, first) - 1
    t_below = np.where(below >= 0, th[np.maximum(below, 0)], 0.0)
    at_ridge = found & (m_first > 0)
    lo = np.where(found, np.where(at_ridge, np.maximum(t_prev, t_below), t_below), lo_s)
    lo = np.minimum(lo, first)[..., None]
    hi = first[..., None]
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        pen = contact_margin(cell_r, lk, mid) < -scale[..., None]
        hi = np.where(pen, mid, hi)
        lo = np.where(pen, lo, mid)
    # hi < pi/2 (it starts at the first penetration, below the last sample, and only falls)
    return np.where(locks, hi[..., 0], np.pi / 2)


def contact_margin_min(cell: MiuraCell, eta: ArrayLike, d: ArrayLike,
                       theta_max: float = np.pi / 2, n_theta: int = 361, iters: int = 80,
                       ) -> tuple[Array, Array]:
    """Minimum [m] of :func:`contact_margin` over the rigid path, theta in [0, theta_max].

    Broadcast over ``eta`` [rad] and ``d`` [m]; returns ``(margin_min, theta_at)``
    [m, rad].  The candidates are the samples of :func:`locking_angle_grid` with the
    ends, every ridge crossing below ``theta_max`` (the V-shaped minima, exact:
    :func:`ridge_crossings`) and every local minimum of the samples, refined by
    golden-section search over its two neighbouring intervals (``iters`` steps).  A
    :func:`cell_grid` broadcasts its gamma with eta and d.
    """
    tmax = float(check_theta(theta_max, "theta_max"))
    th = np.unique(np.minimum(np.concatenate([[0.0], _theta_samples(n_theta), [np.pi / 2]]),
                              tmax))
    out = _by_rows(cell, eta, d, lambda c, e, dd: np.stack(
        _margin_min_rows(c, e, dd, th, tmax, iters)))
    return out[0, ...], out[1, ...]


def _margin_min_rows(cell: MiuraCell, eta_b: Array, d_b: Array, th: Array, tmax: float,
                     iters: int) -> tuple[Array, Array]:
    """:func:`contact_margin_min` for designs on one axis (``cell.gamma``, ``eta_b``,
    ``d_b`` of shape (R,)) over the samples ``th`` in [0, tmax] [rad]."""
    cell_r = cell_grid(cell.a, cell.b, cell.gamma[:, None])
    lk = link_grid(eta_b[:, None], d_b[:, None])
    mg = contact_margin(cell_r, lk, th)
    best = mg.min(axis=-1)
    where_ = th[np.argmin(mg, axis=-1)]
    if th.size >= 3:
        rows, t_g, f_g = _local_minima(cell, eta_b, d_b, th, mg,
                                       np.ones(mg[:, 1:-1].shape, bool), iters)
        # the lowest refined minimum of each design: sort by (design, margin), take firsts
        order = np.lexsort((f_g, rows))
        r, first = np.unique(rows[order], return_index=True)
        f_r, t_r = f_g[order][first], t_g[order][first]
        better = f_r < best[r]
        best[r[better]], where_[r[better]] = f_r[better], t_r[better]
    for _, t, ok in _ridge_blocks(cell_r, lk, np.full(eta_b.shape, np.nextafter(tmax, np.inf)),
                                  eta_b.size):
        f = np.where(ok, contact_margin(cell_r, lk, np.where(ok, t, 0.0)), np.inf)
        j = np.argmin(f, axis=-1)
        f_j = np.take_along_axis(f, j[..., None], -1)[..., 0]
        better = f_j < best
        best = np.where(better, f_j, best)
        where_ = np.where(better, np.take_along_axis(t, j[..., None], -1)[..., 0], where_)
    return best, where_


@dataclass(frozen=True)
class LinkClass:
    """Classification of a design: ``kind`` is "flat-foldable" or "self-locking";
    ``locking_angle`` [rad] is the fold angle of first contact (pi/2 if none);
    ``double_branch`` marks eta = 0, 90, 180 deg."""

    kind: str
    locking_angle: float
    double_branch: bool


def classify(cell: MiuraCell, link: Link) -> LinkClass:
    """Classify a design by the contact condition along its rigid folding path.

    Self-locking: the sheets touch before the flat state (theta < pi/2);
    flat-foldable: they do not (touching only at theta = pi/2 is allowed).
    eta = pi/2 is handled on purpose: on Path (ii) (beta = 0) the links lie in
    the panels and the sheets are stacked with zero gap for every theta > 0;
    the paper's "<=" would call that contact, the paper calls it flat-foldable,
    and so do we (the sheets touch but never interpenetrate).
    """
    lock = float(locking_angle_grid(cell, link.eta, link.d))
    kind = "self-locking" if lock < np.pi / 2 else "flat-foldable"
    return LinkClass(kind=kind, locking_angle=lock, double_branch=is_double_branch(link))


def classify_link(cell: MiuraCell, link: Link) -> str:
    """"flat-foldable" or "self-locking" (see :func:`classify`)."""
    return classify(cell, link).kind


def locking_angle(cell: MiuraCell, link: Link) -> float:
    """Fold angle [rad] at which the panels first touch; pi/2 for flat-foldable designs."""
    return classify(cell, link).locking_angle
