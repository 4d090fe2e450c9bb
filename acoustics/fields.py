"""Analytic background fields: plane waves, a Gaussian beam, and their images in a rigid ground.

Every field is an exact solution of the Helmholtz equation ``lap p + k^2 p = 0``
in the whole plane (time convention ``exp(-i omega t)``, so ``exp(i k . x)``
travels along ``k``).  That matters: the FEM solves for the scattered field
over this background, and a background that is not a Helmholtz solution (such
as the paraxial Gaussian beam, or a plane wave multiplied by a Gaussian) would
inject a spurious volume source into the "flat ground" scene.

The Gaussian beam is a superposition of propagating plane waves (angular
spectrum, e.g. Goodman, *Introduction to Fourier Optics*, 3rd ed., Sec. 3.10):

    p(r) = int_{-k}^{k} A(q) exp(i [q t.(r - r0) + sqrt(k^2 - q^2) e.(r - r0)]) dq,
    A(q) = w0 / (2 sqrt(pi)) exp(-q^2 w0^2 / 4),

which on the focal line ``e.(r - r0) = 0`` is ``exp(-tau^2 / w0^2)`` (up to the
evanescent tail |q| > k that is left out).  The image of any field ``p(x, y)``
in a rigid plane ``y = y0`` is ``p(x, 2 y0 - y)`` (reflection coefficient +1),
so ``p + image`` has zero normal derivative on the ground exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from origami_core.cases import check_range

__all__ = ["PlaneWave", "GaussianBeam", "WithImage", "Field"]

CArray = NDArray[np.complex128]
_CHUNK = 16384  # points per block when summing plane waves (bounds the temporary arrays)


class Field:
    """An analytic field; ``evaluate(x, y, k)`` returns ``(p, dp/dx, dp/dy)``."""

    def evaluate(self, x: ArrayLike, y: ArrayLike, k: float) -> tuple[CArray, CArray, CArray]:
        raise NotImplementedError

    def __call__(self, x: ArrayLike, y: ArrayLike, k: float) -> CArray:
        return self.evaluate(x, y, k)[0]


@dataclass(frozen=True)
class PlaneWave(Field):
    """Unit-amplitude plane wave ``exp(i k (cos(angle) x + sin(angle) y))``.

    ``angle`` [rad] is the direction of travel measured from +x (0: along +x).
    """

    angle: float = 0.0

    def evaluate(self, x, y, k):
        x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        kx, ky = k * np.cos(self.angle), k * np.sin(self.angle)
        p = np.exp(1j * (kx * x + ky * y))
        return p, 1j * kx * p, 1j * ky * p


@dataclass(frozen=True)
class GaussianBeam(Field):
    """Gaussian beam of waist radius ``waist`` [m] focused at ``focus`` [m].

    ``incidence`` [rad] is measured from the downward vertical: the beam travels
    along ``e = (sin(incidence), -cos(incidence))``, i.e. it comes down from the
    upper left onto the ground for incidence > 0.  ``n_waves`` Gauss-Legendre
    nodes sample the angular spectrum.  The amplitude on the focal line is
    ``exp(-tau^2 / waist^2)`` (1 at the focus).
    """

    incidence: float = np.deg2rad(45.0)
    waist: float = 1.5
    focus: tuple[float, float] = (0.0, 0.0)
    n_waves: int = 64

    def __post_init__(self) -> None:
        check_range("incidence", np.rad2deg(self.incidence), -90.0, 90.0, lo_open=True,
                    hi_open=True, unit="deg")
        check_range("waist", self.waist, 0.0, lo_open=True, unit="m")
        check_range("n_waves", self.n_waves, 8)

    def spectrum(self, k: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Transverse wavenumbers q [rad/m] and quadrature weights times A(q).

        Gauss-Legendre nodes on ``|q| <= min(k, 10 / waist)`` (``A < exp(-25)``
        beyond); ``n_waves = 64`` agrees with a 256-node rule to 1e-6 at 150 Hz
        and 1e-11 at 300 to 500 Hz over a 9 m x 4 m box for a 1.5 m waist
        (below ``k = 10 / waist`` the square-root end point slows convergence).
        """
        qmax = min(k, 10.0 / self.waist)
        t, w = np.polynomial.legendre.leggauss(self.n_waves)
        q = qmax * t
        amp = self.waist / (2.0 * np.sqrt(np.pi)) * np.exp(-(q * self.waist) ** 2 / 4.0)
        return q, qmax * w * amp

    def evaluate(self, x, y, k):
        x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        shape = x.shape
        xr, yr = x.ravel() - self.focus[0], y.ravel() - self.focus[1]
        s, c = np.sin(self.incidence), np.cos(self.incidence)
        e = np.array([s, -c])  # direction of travel
        t = np.array([c, s])  # transverse direction
        q, wq = self.spectrum(k)
        kp = np.sqrt(np.maximum(k * k - q * q, 0.0))
        kx = q * t[0] + kp * e[0]  # wavevector of each plane wave
        ky = q * t[1] + kp * e[1]
        p = np.empty(xr.size, complex)
        px = np.empty(xr.size, complex)
        py = np.empty(xr.size, complex)
        for lo in range(0, xr.size, _CHUNK):  # blocks of points, vectorised over waves
            sl = slice(lo, lo + _CHUNK)
            ph = np.exp(1j * (np.outer(xr[sl], kx) + np.outer(yr[sl], ky))) * wq
            p[sl] = ph.sum(axis=1)
            px[sl] = 1j * ph @ kx
            py[sl] = 1j * ph @ ky
        return p.reshape(shape), px.reshape(shape), py.reshape(shape)


@dataclass(frozen=True)
class WithImage(Field):
    """``field`` plus its image in the rigid plane ``y = ground`` (the flat-ground solution)."""

    field: Field
    ground: float = 0.0

    def evaluate(self, x, y, k):
        x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        p, px, py = self.field.evaluate(x, y, k)
        q, qx, qy = self.field.evaluate(x, 2.0 * self.ground - y, k)
        return p + q, px + qx, py - qy
