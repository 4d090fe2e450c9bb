"""Ground-cloak design: the linear map, its transformation medium, and the plates' effective medium.

Linear ground-cloak map (Li & Pendry, PRL 101, 203901 (2008); Popa, Zigoneanu &
Cummer, PRL 106, 253901 (2011)), right half ``0 <= x <= w`` (the left half is
its mirror image)::

    x' = x,   y' = H1 (1 - x / w) + y (H2 - H1) / H2

maps the virtual triangle under ``y = H2 (1 - x/w)`` onto the cloak between the
object surface ``y' = H1 (1 - x/w)`` and the outer surface ``y' = H2 (1 - x/w)``.
With the Jacobian ``A = [[1, 0], [-alpha, c]]``, ``alpha = H1 / w``,
``c = (H2 - H1) / H2``, transformation acoustics (Norris, Proc. R. Soc. A 464,
2411 (2008)) gives the cloak medium

    rho0 rho'^-1 = A A^T / det A,      kappa0 / kappa' = 1 / det A = 1 / c.

Its density tensor has principal values ``rho0 c / lambda_i`` (``lambda_i`` the
eigenvalues of ``A A^T``); the lighter principal axis (largest ``lambda``) is
the direction along which the plates must lie, and the anisotropy is
``lambda_max / lambda_min``.  Fixing that axis at the plates' tilt (23.1 deg)
leaves a one-parameter family of triangles (:func:`family_member`); the
anisotropy grows steeply as the cloak gets flatter (``c -> 0``), and matching it
to the anisotropy of the perforated plates picks one member
(:func:`design_triangle`).

Perforated rigid plates of thickness ``t`` at spacing ``d`` (a layered medium,
low-frequency limit; e.g. Popa et al. 2011, supplementary; Schwan et al.):

    rho_par  = rho0 d / (d - t)                     (along the plates)
    rho_perp = rho0 [(d - t) + ell] / d             (across; ell = M / rho0)
    kappa    = kappa0 d / (d - t (1 - phi))         (the plates take volume)

with the perforation's acoustic mass ``M = rho0 ell`` per unit plate area,
``ell = (t + 2 delta) / phi`` for holes of porosity ``phi`` and end correction
``delta`` (:func:`hole_inertance`, :func:`slit_inertance`).  The plates can only
raise ``kappa`` above ``kappa0`` while the map asks for ``c kappa0 < kappa0``,
so a plate cloak that matches the anisotropy is impedance-mismatched
(:func:`impedance_mismatch`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

from origami_core.validation import check_range

__all__ = ["GroundCloakMap", "family_member", "design_triangle", "hole_inertance",
           "slit_inertance", "hole_end_correction", "slit_end_correction", "PlateMedium",
           "equivalent_slit_width", "rotated_tensor"]

Array = NDArray[np.float64]


def rotated_tensor(along: float, across: float, angle: float) -> Array:
    """Symmetric 2x2 tensor with eigenvalue ``along`` on the axis at ``angle`` [rad] from +x."""
    u = np.array([np.cos(angle), np.sin(angle)])
    n = np.array([-u[1], u[0]])
    return along * np.outer(u, u) + across * np.outer(n, n)


@dataclass(frozen=True)
class GroundCloakMap:
    """The linear ground-cloak map of a triangle of half-base ``w``, object height
    ``H1`` and cloak height ``H2`` [m] (``0 < H1 < H2``)."""

    w: float
    H1: float
    H2: float

    def __post_init__(self) -> None:
        check_range("w", self.w, 0.0, lo_open=True, unit="m")
        check_range("H1", self.H1, 0.0, lo_open=True, unit="m")
        check_range("H2", self.H2, self.H1, lo_open=True, unit="m")

    @property
    def alpha(self) -> float:
        return self.H1 / self.w

    @property
    def c(self) -> float:
        """``det A = (H2 - H1) / H2``, also ``kappa' / kappa0``."""
        return (self.H2 - self.H1) / self.H2

    def jacobian(self, side: int = +1) -> Array:
        """``A`` of the right (``side = +1``) or left (``-1``) half."""
        return np.array([[1.0, 0.0], [-side * self.alpha, self.c]])

    def rho_inv(self, side: int = +1) -> Array:
        """``rho0 rho'^-1 = A A^T / det A`` (dimensionless, symmetric)."""
        A = self.jacobian(side)
        return A @ A.T / self.c

    @property
    def kappa_inv(self) -> float:
        """``kappa0 / kappa' = 1 / det A``."""
        return 1.0 / self.c

    def principal(self, side: int = +1) -> tuple[float, float, float]:
        """(angle of the light axis [rad] in (-pi/2, pi/2], rho_light / rho0, rho_heavy / rho0)."""
        lam, vec = np.linalg.eigh(self.rho_inv(side))
        v = vec[:, 1]
        ang = float(np.arctan2(v[1], v[0]))
        if ang <= -np.pi / 2:
            ang += np.pi
        elif ang > np.pi / 2:
            ang -= np.pi
        return ang, float(1.0 / lam[1]), float(1.0 / lam[0])

    @property
    def anisotropy(self) -> float:
        """``rho_heavy / rho_light`` of the cloak medium."""
        _, lo, hi = self.principal()
        return hi / lo

    def object_polygon(self) -> Array:
        """Vertices of the object triangle (counter-clockwise) [m]."""
        return np.array([[-self.w, 0.0], [self.w, 0.0], [0.0, self.H1]])

    def half_polygon(self, side: int = +1) -> Array:
        """Cloak region of one half: triangle (0, H1), (side w, 0), (0, H2)."""
        return np.array([[0.0, self.H1], [side * self.w, 0.0], [0.0, self.H2]])

    def forward(self, x: Array, y: Array) -> tuple[Array, Array]:
        """Map virtual-space points (inside the virtual triangle) to the cloak."""
        x, y = np.asarray(x, float), np.asarray(y, float)
        return x, self.H1 * (1.0 - np.abs(x) / self.w) + y * self.c


def _light_axis_tilt(alpha: float, c: float) -> float:
    """Tilt [rad] of the light axis below the ground in the right half (> 0: slopes down)."""
    return -GroundCloakMap(1.0, alpha, alpha / (1.0 - c)).principal(+1)[0]


def family_member(tilt: float, c: float) -> float:
    """``alpha = H1 / w`` of the member with light axis at ``tilt`` [rad] below the
    ground (right half) and ``det A = c``; ValueError if there is none."""
    check_range("c", c, 0.0, 1.0, lo_open=True, hi_open=True)
    check_range("tilt", np.rad2deg(tilt), 0.0, 45.0, lo_open=True, hi_open=True, unit="deg")
    f = lambda a: _light_axis_tilt(a, c) - tilt  # noqa: E731
    lo, hi = 1e-9, 50.0
    if f(lo) * f(hi) > 0:
        raise ValueError(f"no triangle with a light axis at {np.rad2deg(tilt):g} deg for c = {c:g}")
    return float(brentq(f, lo, hi, xtol=1e-14))


def design_triangle(tilt: float, anisotropy: float) -> tuple[float, float]:
    """``(alpha, c)`` of the family member whose light axis is at ``tilt`` [rad] and
    whose anisotropy ``rho_heavy / rho_light`` equals ``anisotropy`` (> 1)."""
    check_range("anisotropy", anisotropy, 1.0, lo_open=True)

    def g(c):
        a = family_member(tilt, c)
        return np.log(GroundCloakMap(1.0, a, a / (1.0 - c)).anisotropy / anisotropy)

    lo, hi = 1e-4, 1 - 1e-6
    if g(lo) * g(hi) > 0:
        raise ValueError(f"anisotropy = {anisotropy:g} is not reached by any member at tilt "
                         f"{np.rad2deg(tilt):g} deg")
    c = float(brentq(g, lo, hi, xtol=1e-14))
    return family_member(tilt, c), c


# ----------------------------------------------------------------- perforations
def hole_end_correction(radius: float, porosity: float) -> float:
    """End correction [m] of one side of a circular hole in a lattice of porosity ``phi``.

    Fok's interaction correction (Ingard, JASA 25, 1037 (1953); Allard &
    Atalla, *Propagation of Sound in Porous Media*, 2nd ed., Eq. 9.28):
    ``delta = 0.85 r (1 - 1.47 sqrt(phi) + 0.47 phi^1.5)``.
    """
    check_range("radius", radius, 0.0, lo_open=True, unit="m")
    check_range("porosity", porosity, 0.0, 1.0, lo_open=True, hi_open=True)
    s = np.sqrt(porosity)
    return float(0.85 * radius * (1.0 - 1.47 * s + 0.47 * s**3))


def slit_end_correction(width: float, porosity: float) -> float:
    """End correction [m] of one side of a slit of ``width`` in a periodic slit array.

    Conformal-mapping result for an array of slits of porosity ``phi = width / pitch``
    (Morse & Ingard, *Theoretical Acoustics*, 1968, Sec. 9.1; Kergomard & Garcia,
    J. Sound Vib. 114, 465 (1987)): ``delta = (width / pi) ln(1 / sin(pi phi / 2))``.
    """
    check_range("width", width, 0.0, lo_open=True, unit="m")
    check_range("porosity", porosity, 0.0, 1.0, lo_open=True, hi_open=True)
    return float(width / np.pi * np.log(1.0 / np.sin(np.pi * porosity / 2.0)))


def hole_inertance(thickness: float, diameter: float, pitch: float) -> float:
    """``ell = M / rho0`` [m] of a plate with circular holes on a square lattice of ``pitch``."""
    check_range("thickness", thickness, 0.0, unit="m")
    check_range("diameter", diameter, 0.0, pitch, lo_open=True, hi_open=True, unit="m")
    phi = np.pi * diameter**2 / (4.0 * pitch**2)
    return float((thickness + 2.0 * hole_end_correction(diameter / 2, phi)) / phi)


def slit_inertance(thickness: float, width: float, pitch: float) -> float:
    """``ell = M / rho0`` [m] of a plate with slits of ``width`` at ``pitch`` (2-D)."""
    check_range("thickness", thickness, 0.0, unit="m")
    check_range("width", width, 0.0, pitch, lo_open=True, hi_open=True, unit="m")
    phi = width / pitch
    return float((thickness + 2.0 * slit_end_correction(width, phi)) / phi)


def equivalent_slit_width(ell: float, thickness: float, pitch: float) -> float:
    """Slit width [m] whose :func:`slit_inertance` equals ``ell`` (same thickness, pitch)."""
    check_range("ell", ell, 0.0, lo_open=True, unit="m")
    f = lambda w: np.log(slit_inertance(thickness, w, pitch) / ell)  # noqa: E731
    lo, hi = 1e-7 * pitch, 0.999 * pitch
    if f(lo) * f(hi) > 0:
        raise ValueError(f"no slit at pitch {pitch:g} m has inertance ell = {ell:g} m")
    return float(brentq(f, lo, hi, xtol=1e-13))


@dataclass(frozen=True)
class PlateMedium:
    """Effective medium of rigid plates of thickness ``t`` at spacing ``d`` [m] whose
    perforation has inertance ``ell`` [m] and open-area fraction ``porosity``."""

    d: float
    t: float
    ell: float
    porosity: float

    def __post_init__(self) -> None:
        check_range("d", self.d, 0.0, lo_open=True, unit="m")
        check_range("t", self.t, 0.0, self.d, hi_open=True, unit="m")
        check_range("ell", self.ell, 0.0, lo_open=True, unit="m")
        check_range("porosity", self.porosity, 0.0, 1.0, lo_open=True, hi_open=True)

    @property
    def rho_par(self) -> float:
        """Density along the plates / rho0."""
        return self.d / (self.d - self.t)

    @property
    def rho_perp(self) -> float:
        """Density across the plates / rho0."""
        return ((self.d - self.t) + self.ell) / self.d

    @property
    def anisotropy(self) -> float:
        return self.rho_perp / self.rho_par

    @property
    def kappa(self) -> float:
        """Bulk modulus / kappa0."""
        return self.d / (self.d - self.t * (1.0 - self.porosity))

    @property
    def crack_ell(self) -> float:
        """Inertance [m] of a zero-thickness crack that, with the air column ``d``
        around it, gives the same ``rho_perp``: ``ell - t``."""
        return self.ell - self.t

    def rho_inv(self, angle: float) -> Array:
        """``rho0 rho^-1`` with the plates along ``angle`` [rad] from +x."""
        return rotated_tensor(1.0 / self.rho_par, 1.0 / self.rho_perp, angle)


def impedance_mismatch(cmap: GroundCloakMap, plates: PlateMedium) -> dict[str, float]:
    """How far the plate medium is from the map's medium (principal-axis ratios).

    ``rho_ratio``: plate density / required density (equal on both axes when the
    anisotropy matches), ``kappa_ratio``: plate / required bulk modulus,
    ``impedance_ratio = sqrt(rho_ratio kappa_ratio)`` and
    ``speed_ratio = sqrt(kappa_ratio / rho_ratio)`` (plate / required).
    """
    _, light, heavy = cmap.principal()
    rho_ratio = plates.rho_par / light
    rho_ratio_perp = plates.rho_perp / heavy
    kappa_ratio = plates.kappa / cmap.c
    return dict(rho_ratio=rho_ratio, rho_ratio_perp=rho_ratio_perp, kappa_ratio=kappa_ratio,
                impedance_ratio=float(np.sqrt(rho_ratio * kappa_ratio)),
                speed_ratio=float(np.sqrt(kappa_ratio / rho_ratio)))
