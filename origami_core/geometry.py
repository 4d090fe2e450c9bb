"""Miura-ori unit cell and link geometry (SI units, radians).

The Miura relations follow Schenk & Guest, "Geometry of Miura-folded
metamaterials", PNAS 110 (2013) 3276, as written in Tu & Filipov,
Eq. (Constants):

    H = a sin(gamma) sin(theta)
    S = b tan(gamma) cos(theta) / sqrt(1 + tan^2(gamma) cos^2(theta))
    L = a sqrt(1 - sin^2(gamma) sin^2(theta))
    V = b / sqrt(1 + tan^2(gamma) cos^2(theta))
    tan(xi) = cos(theta) tan(gamma),  sin(psi) = sin(theta) sin(gamma)

Frame: x along the zig-zag of the b-creases (cell width 2S), y along the
a-creases (cell length 2L), z up (cell height H).  Vertex (i, j) of a sheet
sits at ``(i S, j L + V [i odd], H [j odd])``: the a-edges are ``(0, L, +-H)``
and the b-edges ``(S, +-V, 0)``, so every edge keeps its length while theta
changes (checked in the tests).  theta is the dihedral angle between a panel
and the x-y plane; theta = 0 is the flat sheet, theta = pi/2 fully folded.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .validation import check_range

__all__ = ["MiuraCell", "MiuraGeometry", "Link", "check_theta", "panel_frame", "hinge_direction",
           "triangle_wave", "SNAP"]

Array = NDArray[np.float64]

SNAP = 1e-12
"""Angles [rad] this close to 0, pi/2 or pi are treated as exactly singular."""


def triangle_wave(u: ArrayLike) -> Array:
    """The Miura profile in units of its half period: 0 at even ``u``, 1 at odd ``u``,
    slope +-1 between (dimensionless; ``z = H tri(y / L)`` along an a-crease column)."""
    u = np.asarray(u, dtype=float)
    return np.abs(np.mod(u + 1.0, 2.0) - 1.0)


def hinge_direction(gamma: ArrayLike, eta: ArrayLike, ea: ArrayLike, eb: ArrayLike) -> Array:
    """Unit hinge direction at angle ``eta`` [rad] from a panel's a-edge towards its b-edge.

    ``ea``, ``eb``: the panel's edge vectors divided by their lengths (unit vectors in
    space, shape ``(..., k)``; or the panel-local scales ``(1/a, 0)``, ``(0, 1/b)`` [1/m]
    to get the hinge in edge fractions per metre); ``gamma`` [rad] is the angle between
    them.  In the edge basis the direction is ``(sin(gamma - eta) ea + sin(eta) eb) /
    sin(gamma)`` (the sine rule in the panel's parallelogram).
    """
    gamma = np.asarray(gamma, dtype=float)
    eta = np.asarray(eta, dtype=float)
    ea, eb = np.asarray(ea, dtype=float), np.asarray(eb, dtype=float)
    return (np.sin(gamma - eta)[..., None] * ea + np.sin(eta)[..., None] * eb) / np.sin(gamma)


def check_theta(theta: ArrayLike, name: str = "theta") -> Array:
    """Return ``theta`` as a float array, raising ValueError outside [0, pi/2]."""
    th = np.asarray(theta, dtype=float)
    # a few ulps of slack so that np.deg2rad(90) is accepted
    check_range(name, np.rad2deg(th), 0.0, 90.0 + 1e-9, unit="deg")
    return np.clip(th, 0.0, np.pi / 2)


@dataclass(frozen=True)
class MiuraGeometry:
    """Projected dimensions of a folded Miura cell; every field broadcasts like theta.

    H : height of a cell [m]; S : half width along x [m]; L : half length along
    y [m]; V : y-offset of the b-zig-zag [m]; xi, psi : auxiliary angles [rad].
    """

    theta: Array
    H: Array
    S: Array
    L: Array
    V: Array
    xi: Array
    psi: Array


@dataclass(frozen=True)
class MiuraCell:
    """A Miura-ori unit cell of parallelogram panels with sides ``a``, ``b`` [m] and
    sector angle ``gamma`` [rad] in (0, pi/2)."""

    a: float
    b: float
    gamma: float

    def __post_init__(self) -> None:
        check_range("a", self.a, 0.0, lo_open=True, unit="m")
        check_range("b", self.b, 0.0, lo_open=True, unit="m")
        check_range("gamma", np.rad2deg(self.gamma), 0.0, 90.0, lo_open=True, hi_open=True,
                    unit="deg")

    def geometry(self, theta: ArrayLike) -> MiuraGeometry:
        """Miura relations at fold angle(s) ``theta`` [rad], 0 <= theta <= pi/2.

        >>> g = MiuraCell(0.04, 0.04, np.deg2rad(60)).geometry(0.0)
        >>> bool(np.isclose(g.S, 0.04 * np.sin(np.deg2rad(60))) and np.isclose(g.L, 0.04))
        True
        """
        th = check_theta(theta)
        a, b, g = self.a, self.b, self.gamma
        ct, st = np.cos(th), np.sin(th)
        root = np.sqrt(1.0 + (np.tan(g) * ct) ** 2)
        # Eq. Constants: H, S, L, V, xi, psi
        return MiuraGeometry(
            theta=th,
            H=a * np.sin(g) * st,
            S=b * np.tan(g) * ct / root,
            L=a * np.sqrt(1.0 - (np.sin(g) * st) ** 2),
            V=b / root,
            xi=np.arctan(ct * np.tan(g)),
            psi=np.arcsin(st * np.sin(g)),
        )

    def lattice(self, theta: ArrayLike, ij: ArrayLike) -> Array:
        """Positions [m] of lattice vertices ``ij = (i, j)`` (integers, shape ``(..., 2)``)
        at fold angle(s) ``theta`` [rad]; shape ``theta.shape + ij.shape[:-1] + (3,)``.

        Vertex (i, j) is at ``(i S, j L + V [i odd], H [j odd])`` (the module's frame).
        """
        g = self.geometry(theta)
        ij = np.asarray(ij)
        i, j = ij[..., 0], ij[..., 1]
        extra = (None,) * i.ndim
        S, L, V, H = (np.asarray(v)[(..., *extra)] for v in (g.S, g.L, g.V, g.H))
        # Eq. Constants (Schenk & Guest vertex positions)
        x = i * S
        y = j * L + V * (i % 2)
        z = H * (j % 2)
        return np.stack(np.broadcast_arrays(x, y, z), axis=-1).astype(float)

    def vertices(self, theta: ArrayLike, nx: int = 2, ny: int = 2) -> Array:
        """Vertex coordinates of an ``nx`` x ``ny`` grid of panels, shape
        ``theta.shape + (nx + 1, ny + 1, 3)`` [m]; the unit cell is nx = ny = 2
        (nine vertices).  See :meth:`lattice`.
        """
        ij = np.stack(np.meshgrid(np.arange(nx + 1), np.arange(ny + 1), indexing="ij"), axis=-1)
        return self.lattice(theta, ij)


def panel_frame(cell: MiuraCell, eta: ArrayLike, theta: ArrayLike) -> tuple[Array, Array, Array]:
    """Unit vectors of a link hinge on the reference panel, from the edge vectors.

    The reference panel has its sector-angle corner at the origin, a-edge
    ``(0, L, H)`` and b-edge ``(-S, V, 0)`` (the panel of the paper's Fig. 2(e),
    left of the symmetry axis).  Returns ``(x1, y1, n)``: the hinge direction at
    angle ``eta`` from the a-edge towards the b-edge, the in-panel direction
    ``y1 = x1 x n`` normal to the hinge, and the upward panel normal ``n``; each
    of shape ``broadcast(eta, theta).shape + (3,)``.  The paper's local z1 axis
    is ``-n`` (its rotation matrix, Eq. Trans_Matrix, has the downward normal
    as third column).
    """
    g = cell.geometry(theta)
    eta = np.asarray(eta, dtype=float)
    zero = np.zeros_like(g.H)
    ea = np.stack([zero, g.L, g.H], axis=-1) / cell.a
    eb = np.stack([-g.S, g.V, zero], axis=-1) / cell.b
    x1 = hinge_direction(cell.gamma, eta, ea, eb)
    n = np.cross(ea, eb)
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    y1 = np.cross(x1, n)
    return x1, y1, n


@dataclass(frozen=True)
class Link:
    """A rectangular link of length ``d`` (the sheet spacing), width ``w`` and
    thickness ``t`` [m], hinged at orientation angle ``eta`` [rad] in [0, pi]
    measured from the panel's a-edge towards its b-edge."""

    eta: float
    d: float
    w: float = 0.01
    t: float = 0.6e-3

    def __post_init__(self) -> None:
        check_range("eta", np.rad2deg(self.eta), 0.0, 180.0, unit="deg")
        check_range("d", self.d, 0.0, lo_open=True, unit="m")
        check_range("w", self.w, 0.0, lo_open=True, unit="m")
        check_range("t", self.t, 0.0, lo_open=True, unit="m")
