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

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from origami_core.validation import check_range

__all__ = ["PlaneWave", "GaussianBeam", "WithImage", "Field", "PlaneWaves",
           "evaluate_plane_waves", "sample_fields"]

CArray = NDArray[np.complex128]
_CHUNK = 16384  # points per block when summing plane waves (bounds the temporary arrays)
_RESTART = 64  # recurrence steps before sample_fields recomputes the exponentials


class PlaneWaves(NamedTuple):
    """A field as a finite sum of plane waves: ``p = sum_j amp_j exp(i (kx_j x + ky_j y))``."""

    kx: NDArray[np.float64]
    ky: NDArray[np.float64]
    amp: CArray


def evaluate_plane_waves(x: ArrayLike, y: ArrayLike, waves: PlaneWaves
                         ) -> tuple[CArray, CArray, CArray]:
    """``(p, dp/dx, dp/dy)`` of a plane-wave sum at points ``x, y`` [m] (any common shape).

    Blocks of points, vectorised over the waves: one phase matrix, one complex
    exponential and one (points x waves) @ (waves x 3) product per block.
    """
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    shape = x.shape
    xr, yr = x.ravel(), y.ravel()
    kx, ky = np.asarray(waves.kx, float), np.asarray(waves.ky, float)
    amp = np.asarray(waves.amp, complex)
    W = np.stack([amp, 1j * kx * amp, 1j * ky * amp], axis=1)  # (n_waves, 3)
    out = np.empty((xr.size, 3), complex)
    step = max(1, _CHUNK * 64 // max(kx.size, 1))
    for lo in range(0, xr.size, step):  # blocks of points, vectorised over waves
        sl = slice(lo, lo + step)
        out[sl] = np.exp(1j * (np.outer(xr[sl], kx) + np.outer(yr[sl], ky))) @ W
    return out[:, 0].reshape(shape), out[:, 1].reshape(shape), out[:, 2].reshape(shape)


class Field:
    """An analytic field; ``evaluate(x, y, k)`` returns ``(p, dp/dx, dp/dy)``.

    Fields that are finite sums of plane waves also give :meth:`plane_waves`,
    which :func:`sample_fields` uses to evaluate many fields at many
    wavenumbers at once.
    """

    def evaluate(self, x: ArrayLike, y: ArrayLike, k: float) -> tuple[CArray, CArray, CArray]:
        waves = self.plane_waves(k)
        if waves is None:
            raise NotImplementedError(f"{type(self).__name__} defines neither evaluate nor "
                                      "plane_waves")
        return evaluate_plane_waves(x, y, waves)

    def plane_waves(self, k: float) -> PlaneWaves | None:
        """The field as a plane-wave sum at wavenumber ``k`` [rad/m], or None if it is not one."""
        return None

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

    def plane_waves(self, k):
        return PlaneWaves(np.array([k * np.cos(self.angle)]), np.array([k * np.sin(self.angle)]),
                          np.ones(1, complex))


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

        Gauss-Legendre nodes on ``|q| <= min(k, 12 / waist)`` (``A < exp(-36)``
        beyond).  For ``k <= 12 / waist`` the nodes are ``q = k t_j``: the
        plane-wave directions do not change with the frequency, which
        :func:`sample_fields` exploits in a sweep.  Against a 512-node rule,
        ``n_waves = 64`` is within 5e-8 at 200 Hz, 1e-11 at 300 Hz and 2e-14 from
        400 Hz to 2 kHz over a 9 m x 5 m box for a 1.5 m waist (below
        ``k = 12 / waist`` the square-root end point slows convergence).
        """
        qmax = min(k, 12.0 / self.waist)
        t, w = _leggauss(self.n_waves)
        q = qmax * t
        amp = self.waist / (2.0 * np.sqrt(np.pi)) * np.exp(-(q * self.waist) ** 2 / 4.0)
        return q, qmax * w * amp

    def plane_waves(self, k):
        s, c = np.sin(self.incidence), np.cos(self.incidence)
        q, wq = self.spectrum(k)
        kp = np.sqrt(np.maximum(k * k - q * q, 0.0))
        kx = q * c + kp * s  # q along t = (cos, sin), kp along e = (sin, -cos)
        ky = q * s - kp * c
        # the phase is referred to the focus: exp(i k_j . (r - focus))
        amp = wq * np.exp(-1j * (kx * self.focus[0] + ky * self.focus[1]))
        return PlaneWaves(kx, ky, amp)


@dataclass(frozen=True)
class WithImage(Field):
    """``field`` plus its image in the rigid plane ``y = ground`` (the flat-ground solution)."""

    field: Field
    ground: float = 0.0

    def evaluate(self, x, y, k):
        waves = self.plane_waves(k)
        if waves is not None:
            return evaluate_plane_waves(x, y, waves)
        x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        p, px, py = self.field.evaluate(x, y, k)
        q, qx, qy = self.field.evaluate(x, 2.0 * self.ground - y, k)
        return p + q, px + qx, py - qy

    def plane_waves(self, k):
        w = self.field.plane_waves(k)
        if w is None:
            return None
        # exp(i (kx x + ky (2 g - y))) = exp(2 i ky g) exp(i (kx x - ky y))
        return PlaneWaves(np.concatenate([w.kx, w.kx]), np.concatenate([w.ky, -w.ky]),
                          np.concatenate([w.amp, w.amp * np.exp(2j * w.ky * self.ground)]))


@lru_cache(maxsize=16)
def _leggauss(n: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    t, w = np.polynomial.legendre.leggauss(n)
    t.setflags(write=False)
    w.setflags(write=False)
    return t, w


def _same(a: NDArray[np.float64], b: NDArray[np.float64]) -> bool:
    return a.shape == b.shape and bool(np.all(np.abs(a - b) <= 1e-13 * (1.0 + np.abs(b))))


def sample_fields(x: ArrayLike, y: ArrayLike, ks: ArrayLike, fields: Sequence[Field],
                  gradient: bool = False) -> tuple[CArray, CArray | None, CArray | None]:
    """Values (and gradients) of several fields at fixed points for several wavenumbers.

    Returns ``p`` of shape (n_k, n_points, n_fields) and, with ``gradient``,
    ``dp/dx`` and ``dp/dy`` of the same shape (else None).  For plane-wave
    fields (:meth:`Field.plane_waves`) the evaluation is vectorised over
    points, waves, fields and wavenumbers: when consecutive wavenumbers keep
    the wave directions (``k_j = k d_j``, as for :class:`GaussianBeam` below
    ``k = 12 / waist``), ``exp(i k_{n+1} d . x) = exp(i k_n d . x) exp(i dk d . x)``
    replaces the complex exponential by one multiplication, with the step
    factor reused while the step ``dk`` stays the same (a uniform sweep
    computes one exponential per point and wave in all).  The recurrence is
    restarted every 64 steps (its relative rounding error grows like
    ``n * 1e-16``).  Other fields fall back to :meth:`Field.evaluate`.
    """
    x = np.ravel(np.asarray(x, float))
    y = np.ravel(np.asarray(y, float))
    ks = np.atleast_1d(np.asarray(ks, float))
    nf = len(fields)
    p = np.zeros((ks.size, x.size, nf), complex)
    px = np.zeros_like(p) if gradient else None
    py = np.zeros_like(p) if gradient else None
    waves = [[f.plane_waves(k) for k in ks] for f in fields]
    for j, f in enumerate(fields):
        if any(w is None for w in waves[j]):  # not a plane-wave sum: evaluate per wavenumber
            for i, k in enumerate(ks):
                a, b, c = f.evaluate(x, y, k)
                p[i, :, j] = a
                if gradient:
                    px[i, :, j], py[i, :, j] = b, c
            continue
        # consecutive wavenumbers with the same wave directions continue the recurrence
        w0 = waves[j]
        dirs = [(w.kx / k, w.ky / k) for w, k in zip(w0, ks, strict=True)]
        cont = np.array([i > 0 and _same(dirs[i][0], dirs[i - 1][0])
                         and _same(dirs[i][1], dirs[i - 1][1]) for i in range(ks.size)])
        amps = [np.stack([w.amp, 1j * w.kx * w.amp, 1j * w.ky * w.amp], axis=1)
                if gradient else w.amp for w in w0]
        nw = dirs[0][0].size
        step = max(8, _CHUNK * 2 // max(nw, 1))  # a block's phases stay in cache
        for lo in range(0, x.size, step):
            sl = slice(lo, lo + step)
            E = D = phase = None
            dk_prev, since = None, 0
            for i, k in enumerate(ks):
                if not cont[i] or since >= _RESTART:
                    phase = np.outer(x[sl], dirs[i][0]) + np.outer(y[sl], dirs[i][1])
                    E = np.exp(1j * k * phase)
                    dk_prev, since = None, 0
                else:
                    dk = k - ks[i - 1]
                    if dk_prev is None or abs(dk - dk_prev) > 1e-13 * abs(dk):
                        D = np.exp(1j * dk * phase)
                        dk_prev = dk
                    np.multiply(E, D, out=E)
                    since += 1
                if gradient:
                    r = E @ amps[i]
                    p[i, sl, j], px[i, sl, j], py[i, sl, j] = r[:, 0], r[:, 1], r[:, 2]
                else:
                    p[i, sl, j] = E @ amps[i]
    return p, px, py
