"""Error norms and the cloaking metric (stage five).

* :func:`l2_error`: relative L2 error of a FEM field against a closed form,
  integrated with the FEM quadrature over the physical (non-PML) elements
  (in a PML the stretched field is not the physical one: never measure there).
* :func:`cloak_metric`: ``s = ||p_scene - p_ground|| / ||p_ground - p_incident||``
  over an observation region; with the scattered-field formulation
  ``p_scene - p_ground`` is the FEM unknown and ``p_ground - p_incident`` the
  analytic image (reflected) field, so ``s = 0`` is perfect cloaking and
  ``s ~ 1`` means the object scatters as strongly as the ground reflects.

Scores a detector would see (docs/acoustics.md, "Detector scores"):

* :func:`sector_masks` / :func:`sector_metric`: the observation region split
  at the ground normal through the object into the specular side (where the
  ground's reflected beam goes) and the back-scatter side (towards the
  source); each sector's s is normalised by the whole region's reflection, so
  ``s_specular^2 + s_backscatter^2 = s^2``.
* :func:`circle_points` / :func:`far_field` / :func:`pattern`: the far-field
  pattern of the scattered field ``u = p_scene - p_ground`` from its values on
  a circle around every scatterer (cylindrical-harmonic expansion; over a rigid
  ground the even image extension makes the upper half circle enough).
* :func:`echo_reduction_db`: the monostatic echo reduction
  ``20 log10 |F_object| / |F_cloak|`` in the direction back to the source.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from origami_core.validation import check_range

from .analytic import series_terms
from .mesh import REGION_PML

__all__ = ["l2_error", "cloak_metric", "observation_points", "SECTORS", "sector_masks",
           "sector_metric", "circle_points", "pattern_radius", "far_field", "pattern",
           "echo_reduction_db"]

SECTORS = ("specular", "backscatter")
"""The two sectors of the observation region (:func:`sector_masks`)."""


def l2_error(system, u: NDArray[np.complex128],
             exact: Callable[[NDArray, NDArray], NDArray[np.complex128]],
             intorder: int = 8) -> float:
    """``||u_h - u|| / ||u||`` over the elements outside the PML (FEM quadrature)."""
    from skfem import Basis

    sm = system.sm
    phys = np.flatnonzero(sm.region != REGION_PML)
    b = Basis(sm.mesh, system.elem, elements=phys, intorder=intorder)
    uh = np.asarray(b.interpolate(u))
    x = np.asarray(b.global_coordinates())
    ex = exact(x[0], x[1])
    num = np.sum(np.abs(uh - ex) ** 2 * b.dx)
    den = np.sum(np.abs(ex) ** 2 * b.dx)
    return float(np.sqrt(num / den))


def observation_points(region: tuple[float, float, float, float], step: float
                       ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Regular grid of spacing ~``step`` [m] filling ``region = (x0, x1, y0, y1)``, raveled."""
    x0, x1, y0, y1 = region
    if not (x1 > x0 and y1 > y0):
        raise ValueError(f"observation region {region} must have x1 > x0 and y1 > y0")
    nx = max(int(np.ceil((x1 - x0) / step)) + 1, 2)
    ny = max(int(np.ceil((y1 - y0) / step)) + 1, 2)
    X, Y = np.meshgrid(np.linspace(x0, x1, nx), np.linspace(y0, y1, ny))
    return X.ravel(), Y.ravel()


def cloak_metric(p_relative: NDArray[np.complex128], p_reflected: NDArray[np.complex128]
                 ) -> float:
    """``s = ||p_scene - p_ground|| / ||p_ground - p_incident||`` on equal-weight points.

    Raises ValueError on non-finite input or a vanishing reference reflection
    (the observation region misses the reflected beam).
    """
    a = np.asarray(p_relative)
    b = np.asarray(p_reflected)
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise ValueError("cloak_metric: non-finite field values in the observation region")
    den = np.linalg.norm(b)
    if den == 0.0:
        raise ValueError("cloak_metric: the ground reflection vanishes in the observation region")
    return float(np.linalg.norm(a) / den)


def sector_masks(x: NDArray[np.float64], y: NDArray[np.float64], incidence: float,
                 centre_x: float = 0.0) -> dict[str, NDArray[np.bool_]]:
    """Split observation points into the :data:`SECTORS` (boolean masks, a partition).

    ``incidence`` [rad] is the beam's (from the downward vertical, > 0: it comes
    from the upper left, :class:`acoustics.fields.GaussianBeam`).  The split is
    the ground normal through ``centre_x`` [m] (the object's axis): the source's
    side is ``"backscatter"``, the mirror side, where the ground's specular
    reflection goes, ``"specular"``; a point on the normal counts as specular.
    ``y`` only fixes the shape.  Normal incidence has no sides: ValueError.
    """
    if incidence == 0.0 or not np.isfinite(incidence):
        raise ValueError(f"incidence = {incidence!r} rad: the sectors need an oblique beam "
                         "(0 < |incidence| < 90 deg)")
    x = np.asarray(x, float)
    np.broadcast_shapes(x.shape, np.shape(y))
    side = np.sign(incidence) * (x - centre_x)
    return {"specular": side >= 0.0, "backscatter": side < 0.0}


def sector_metric(p_relative: NDArray[np.complex128], p_reflected: NDArray[np.complex128],
                  masks: dict[str, NDArray[np.bool_]]) -> dict[str, float]:
    """s restricted to each sector: ``||p_scene - p_ground||_sector / ||p_ground - p_inc||``.

    The reference is the reflection over the whole region (the back-scatter
    side holds little of it), so the squares of the sectors' s add up to s^2
    when ``masks`` partition the points.
    """
    a = np.asarray(p_relative)
    cloak_metric(a, p_reflected)  # validates both (finite, non-vanishing reference)
    ref = float(np.linalg.norm(p_reflected))
    return {name: float(np.linalg.norm(a[m]) / ref) for name, m in masks.items()}


def pattern_radius(box: tuple[float, float, float, float], r_scatter: float,
                   fraction: float = 0.5) -> float:
    """Radius [m] of the pattern circle about the origin: ``fraction`` of the way from
    the scatterers' circumscribed radius ``r_scatter`` [m] to the nearest edge of the
    physical ``box`` (its sides and top; the ground is the bottom edge ``y = 0``)."""
    x0, x1, y0, y1 = box
    edge = min(-x0, x1, y1 if y0 == 0.0 else min(-y0, y1))
    check_range("r_scatter", r_scatter, 0.0, edge, lo_open=True, hi_open=True, unit="m")
    check_range("fraction", fraction, 0.0, 1.0, lo_open=True, hi_open=True)
    return float(r_scatter + fraction * (edge - r_scatter))


def circle_points(radius: float, n: int, ground: bool = True
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``n`` midpoint samples ``(x, y, phi)`` on the circle of ``radius`` [m] about the origin.

    ``phi`` [rad] from +x, counter-clockwise.  ``ground``: the upper half circle
    only, ``phi_j = (j + 1/2) pi / n`` (the nodes of :func:`far_field`'s cosine
    transform); otherwise the whole circle, ``phi_j = 2 pi j / n``.
    """
    check_range("radius", radius, 0.0, lo_open=True, unit="m")
    check_range("n", n, 2)
    j = np.arange(n)
    phi = (j + 0.5) * np.pi / n if ground else 2.0 * np.pi * j / n
    return radius * np.cos(phi), radius * np.sin(phi), phi


def far_field(u: NDArray[np.complex128], k: float, radius: float, ground: bool = True,
              n_modes: int | None = None, r_scatter: float | None = None
              ) -> NDArray[np.complex128]:
    """Cylindrical-harmonic coefficients ``a_n`` of the far field from samples on a circle.

    ``u``: the radiating field at :func:`circle_points` ``(radius, len(u), ground)``
    (a circle enclosing every scatterer; ``k`` [rad/m]).  There
    ``u = sum_n a_n H_n(k r) e^{i n phi}`` exactly, and for ``k r -> inf``
    ``u ~ sqrt(2 / (pi k r)) e^{i (k r - pi/4)} F(phi)`` with
    ``F(phi) = sum_n a_n (-i)^n e^{i n phi}`` (:func:`pattern`).  Over a rigid
    ground (``ground``) the field is even about ``y = 0`` (its image extension
    radiates in the whole plane), so the expansion is a cosine series,
    ``n = 0..N``; else ``n = -N..N``.  ``N = n_modes`` (default
    :func:`acoustics.analytic.series_terms` of ``k r_scatter``, or of ``k radius``);
    it must stay below the samples' Nyquist limit.  Only values are used (no
    normal derivative, which the FEM has one order less accurately), and
    dividing by ``H_n(k radius)`` damps the modes the circle sees evanescently.
    Returns ``a_n`` for ``n = 0..N`` (ground) or ``-N..N``.
    """
    from scipy.special import hankel1

    u = np.asarray(u, complex)
    if u.ndim != 1 or not np.all(np.isfinite(u)):
        raise ValueError("far_field: u must be a finite 1-D array of circle samples")
    check_range("k", k, 0.0, lo_open=True, unit="rad/m")
    n = u.size
    N = n_modes if n_modes is not None else series_terms(k * (r_scatter or radius), k * radius)
    limit = n - 1 if ground else (n - 1) // 2
    check_range("n_modes", N, 0, limit)
    _, _, phi = circle_points(radius, n, ground)
    if ground:
        m = np.arange(N + 1)
        eps = np.where(m == 0, 1.0, 2.0)
        c = eps / n * (np.cos(np.outer(m, phi)) @ u)  # DCT-II: exact for m < n
    else:
        m = np.arange(-N, N + 1)
        c = np.exp(-1j * np.outer(m, phi)) @ u / n
    return c / hankel1(m, k * radius)


def pattern(coeffs: NDArray[np.complex128], phi: NDArray[np.float64], ground: bool = True
            ) -> NDArray[np.complex128]:
    """Far-field pattern ``F(phi)`` [Pa per unit incident amplitude] of :func:`far_field`'s
    coefficients at angles ``phi`` [rad] (``|u| ~ |F| sqrt(2 / (pi k r))``)."""
    c = np.asarray(coeffs, complex)
    phi = np.asarray(phi, float)
    if ground:
        m = np.arange(c.size)
        basis = np.cos(np.outer(m, phi.ravel()))
    else:
        m = np.arange(c.size) - (c.size - 1) // 2
        basis = np.exp(1j * np.outer(m, phi.ravel()))
    return ((c * (-1j) ** m) @ basis).reshape(phi.shape)


def echo_reduction_db(echo_object: complex, echo_cloak: complex) -> float:
    """Monostatic echo reduction ``20 log10(|F_object| / |F_cloak|)`` [dB] (> 0: quieter).

    Raises ValueError where an echo is zero or not finite (no finite reduction).
    """
    a, b = abs(complex(echo_object)), abs(complex(echo_cloak))
    if not (np.isfinite(a) and np.isfinite(b) and a > 0.0 and b > 0.0):
        raise ValueError(f"echo_reduction_db: echoes must be finite and non-zero, got "
                         f"|F_object| = {a:g}, |F_cloak| = {b:g}")
    return float(20.0 * np.log10(a / b))
