"""Materials and bar-and-hinge stiffness parameters (Tu & Filipov, Eqs. FBStiffness, BarArea).

    K_F = (L_F / L*) E t^3 / (12 (1 - nu^2)),        L* = 600 t
    K_B = (L_B / t)^(1/3) E t^3 / (12 (1 - nu^2))    (the paper writes mu for nu)
    A   = 0.36 S t / (C (1 - nu)) (h / L_S)^(1/3),   K_S = E A / L_S

summed over the triangles that share a bar.  ``h`` is not defined in the text
beyond "the height of the triangular panel associated with the bar"; we take the
altitude of the triangle onto that bar, ``h = 2 S / L_S``.  A bar shared by a
sheet triangle and a link triangle sums the two contributions with each
triangle's own E, nu and t.  Constants of the paper's prototype (Sec.
"Modeling of the elastic-folding mechanics"): paperboard sheets E1 = 1.5 GPa,
t1 = 0.8 mm; Mylar links E2 = 4 GPa, t2 = 0.6 mm; nu = 0.3.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..validation import check_range

__all__ = ["Material", "PAPERBOARD", "MYLAR", "fold_stiffness", "bend_stiffness",
           "triangle_bar_stiffness", "L_STAR_OVER_T"]

Array = NDArray[np.float64]

L_STAR_OVER_T = 600.0  # L* = 600 t (paper, after Eq. FBStiffness)


@dataclass(frozen=True)
class Material:
    """A thin sheet: Young's modulus ``E`` [Pa], Poisson's ratio ``nu`` [-], thickness ``t`` [m]."""

    E: float
    nu: float
    t: float

    def __post_init__(self) -> None:
        check_range("E", self.E, 0.0, lo_open=True, unit="Pa")
        check_range("nu", self.nu, -1.0, 0.5, lo_open=True, hi_open=True)
        check_range("t", self.t, 0.0, lo_open=True, unit="m")

    @property
    def D(self) -> float:
        """Plate bending rigidity E t^3 / (12 (1 - nu^2)) [N m]."""
        # Eq. FBStiffness: the factor E t^3 / (12 (1 - nu^2)) of K_F and K_B
        return self.E * self.t**3 / (12.0 * (1.0 - self.nu**2))

    def scaled(self, factor: float) -> Material:
        """The same sheet with Young's modulus times ``factor``."""
        check_range("E factor", factor, 0.0, lo_open=True)
        return Material(self.E * factor, self.nu, self.t)


PAPERBOARD = Material(E=1.5e9, nu=0.3, t=0.8e-3)  # sheets of the prototype
MYLAR = Material(E=4.0e9, nu=0.3, t=0.6e-3)  # links of the prototype


def fold_stiffness(L_F: ArrayLike, mat: Material, l_star_over_t: float = L_STAR_OVER_T) -> Array:
    """Rotational stiffness of folding hinges of length ``L_F`` [m] -> [N m / rad]."""
    check_range("l_star_over_t", l_star_over_t, 0.0, lo_open=True)
    # Eq. FBStiffness: K_F = (L_F / L*) E t^3 / (12 (1 - nu^2)), L* = l_star_over_t t
    return np.asarray(L_F, dtype=float) / (l_star_over_t * mat.t) * mat.D


def bend_stiffness(L_B: ArrayLike, mat: Material) -> Array:
    """Rotational stiffness of bending hinges of length ``L_B`` [m] -> [N m / rad]."""
    # Eq. FBStiffness: K_B = (L_B / t)^(1/3) E t^3 / (12 (1 - nu^2)) (the paper's mu read as nu)
    return (np.asarray(L_B, dtype=float) / mat.t) ** (1.0 / 3.0) * mat.D


def triangle_bar_stiffness(p: Array, E: ArrayLike, nu: ArrayLike, t: ArrayLike) -> Array:
    """Axial stiffness E A / L_S [N/m] that each triangle gives its three edges.

    Parameters
    ----------
    p : (n_tri, 3, 3) corner coordinates [m]; edge ``e`` joins corners e and (e+1) % 3.
    E, nu, t : per-triangle (or scalar) material constants.

    Returns
    -------
    (n_tri, 3) stiffness of edges (0-1, 1-2, 2-0) from Eq. BarArea.
    """
    E, nu, t = (np.broadcast_to(np.asarray(v, dtype=float), p.shape[:1]) for v in (E, nu, t))
    edges = np.roll(p, -1, axis=1) - p
    Ls = np.linalg.norm(edges, axis=2)
    area = 0.5 * np.linalg.norm(np.cross(edges[:, 0], -edges[:, 2]), axis=1)
    if np.any(area <= 0.0):
        raise ValueError("triangle_bar_stiffness: a triangle has zero area")
    perim = Ls.sum(axis=1)
    h = 2.0 * area[:, None] / Ls  # altitude onto the bar
    # Eq. BarArea: A = 0.36 S t / (C (1 - nu)) (h / L_S)^(1/3), K_S = E A / L_S
    A = 0.36 * area[:, None] * t[:, None] / (perim[:, None] * (1.0 - nu[:, None])) \
        * (h / Ls) ** (1.0 / 3.0)
    return E[:, None] * A / Ls
