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
           "triangle_bar_stiffness", "L_STAR_OVER_T", "BAR_AREAS"]

# Readings of the bars' axial stiffness (docs/mechanics.md, "Readings"):
#   "paper":  Eq. BarArea as printed (in-plane stiffness ~0.16 E t on an equilateral mesh);
#   "merlin": calibrated to the continuum membrane, as MERLIN2 / SWOMPS bar areas are
#             (in-plane stiffness ~ E t; Filipov, Liu, Tachi, Schenk & Paulino 2017).
BAR_AREAS = ("paper", "merlin")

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


def _membrane_bar_stiffness(edges: Array, Ls: Array, area: Array, E: Array, nu: Array,
                            t: Array) -> Array:
    """(n_tri, 3) bar stiffness [N/m] matched to the constant-strain (CST) membrane.

    In a triangle the three edge strains eps_k = n_k^T eps n_k determine the uniform
    in-plane strain (eps_xx, eps_yy, gamma_xy) = T^-1 eps_edge, so the membrane energy
    (A t / 2) eps^T D eps, D the plane-stress matrix of E, nu, is the quadratic form
    Q = A t T^-T D T^-1 of the edge strains.  A bar carries (k_k L_k^2 / 2) eps_k^2 and no
    coupling, so k_k = Q_kk / L_k^2: the diagonal of Q.  Q is diagonal (the bars are exact
    for every uniform strain) on an equilateral triangle at nu = 1/3, the triangular-lattice
    limit; elsewhere the bars miss the coupling terms.  This is our own triangle rule with
    the aim of the MERLIN2 / SWOMPS bar areas, an in-plane stiffness close to the continuum
    E t (Filipov, Liu, Tachi, Schenk & Paulino, IJSS 124 (2017) 26; Liu & Paulino, Proc. R.
    Soc. A 473 (2017) 20170348): those are given for N4B5 / N5B8 quadrilateral panels, not
    for the Delaunay patches of our link-carrying panels.
    """
    # a frame in each triangle's plane: e1 along edge 0, e2 in-plane normal to it
    e1 = edges[:, 0] / Ls[:, :1]
    nrm = np.cross(edges[:, 0], -edges[:, 2])
    e2 = np.cross(nrm / np.linalg.norm(nrm, axis=1, keepdims=True), e1)
    c = np.einsum("nki,ni->nk", edges, e1) / Ls  # (n, 3) direction cosines of the edges
    s = np.einsum("nki,ni->nk", edges, e2) / Ls
    T = np.stack([c**2, s**2, c * s], axis=-1)  # (n, 3 edges, 3): eps_edge = T eps
    D = np.zeros((E.size, 3, 3))
    f = E / (1.0 - nu**2)
    D[:, 0, 0] = D[:, 1, 1] = f
    D[:, 0, 1] = D[:, 1, 0] = f * nu
    D[:, 2, 2] = f * (1.0 - nu) / 2.0
    Ti = np.linalg.inv(T)
    Q = (area * t)[:, None, None] * np.einsum("nji,njk,nkl->nil", Ti, D, Ti)
    return np.einsum("nkk->nk", Q) / Ls**2


def triangle_bar_stiffness(p: Array, E: ArrayLike, nu: ArrayLike, t: ArrayLike,
                           bar_area: str = "paper") -> Array:
    """Axial stiffness E A / L_S [N/m] that each triangle gives its three edges.

    Parameters
    ----------
    p : (n_tri, 3, 3) corner coordinates [m]; edge ``e`` joins corners e and (e+1) % 3.
    E, nu, t : per-triangle (or scalar) material constants.
    bar_area : ``"paper"`` (Eq. BarArea as printed) or ``"merlin"`` (the bars matched to
        the triangle's continuum membrane stiffness, :func:`_membrane_bar_stiffness`).

    Returns
    -------
    (n_tri, 3) stiffness of edges (0-1, 1-2, 2-0).
    """
    if bar_area not in BAR_AREAS:
        raise ValueError(f"bar_area = {bar_area!r} must be one of {', '.join(BAR_AREAS)}")
    E, nu, t = (np.broadcast_to(np.asarray(v, dtype=float), p.shape[:1]) for v in (E, nu, t))
    edges = np.roll(p, -1, axis=1) - p
    Ls = np.linalg.norm(edges, axis=2)
    area = 0.5 * np.linalg.norm(np.cross(edges[:, 0], -edges[:, 2]), axis=1)
    if np.any(area <= 0.0):
        raise ValueError("triangle_bar_stiffness: a triangle has zero area")
    if bar_area == "merlin":
        return _membrane_bar_stiffness(edges, Ls, area, E, nu, t)
    perim = Ls.sum(axis=1)
    h = 2.0 * area[:, None] / Ls  # altitude onto the bar
    # Eq. BarArea: A = 0.36 S t / (C (1 - nu)) (h / L_S)^(1/3), K_S = E A / L_S
    A = 0.36 * area[:, None] * t[:, None] / (perim[:, None] * (1.0 - nu[:, None])) \
        * (h / Ls) ** (1.0 / 3.0)
    return E[:, None] * A / Ls
