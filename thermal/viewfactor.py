"""View factor between two identical parallel plates a gap apart (finite-plate model).

Two closed forms and one numerical reference:

* :func:`disc_view_factor`: coaxial parallel discs of equal radius r at
  separation s (Incropera & DeWitt, Table 13.2; Howell's catalogue C-41):
  F = (S - sqrt(S^2 - 4)) / 2 with S = 2 + (s / r)^2, written as
  2 / (S + sqrt(S^2 - 4)) to avoid cancellation.  A triangular layer is
  replaced by the disc of equal area (stated approximation: it keeps the area
  but not the perimeter, so it underestimates the rim loss of a triangle,
  whose perimeter is 1.29 times the equal-area disc's).
* :func:`edge_view_factor`: the small-gap expansion F = 1 - P s / (2 A) for any
  plate of area A and perimeter P.  Each unit length of straight rim loses
  int_0^inf (1 - x / sqrt(x^2 + s^2)) / 2 dx = s / 2 of the diffuse emission
  of the strip beside it; corners add O((s / sqrt(A))^2).  For discs it is
  the first term of the exact formula above (1 - F = s / r + O((s / r)^2)).
* :func:`view_factor_mc`: Monte Carlo ray count between two identical parallel
  polygons (cosine-weighted rays from uniform points), used only to verify the
  two closed forms.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from origami_core.cases import CaseError
from origami_core.validation import check_range

__all__ = ["disc_view_factor", "edge_view_factor", "view_factor_mc", "polygon_area_perimeter"]

Array = NDArray[np.float64]


def disc_view_factor(radius: ArrayLike, gap: ArrayLike) -> Array:
    """View factor between two coaxial parallel discs of equal ``radius`` [m], ``gap`` [m] apart.

    >>> round(float(disc_view_factor(1.0, 1.0)), 6)  # Incropera Table 13.2: S = 3
    0.381966
    """
    r = np.asarray(radius, dtype=float)
    s = np.asarray(gap, dtype=float)
    check_range("radius", r, 0.0, lo_open=True, unit="m")
    check_range("gap", s, 0.0, unit="m")
    S = 2.0 + (s / r) ** 2
    return 2.0 / (S + np.sqrt(S * S - 4.0))


def edge_view_factor(area: ArrayLike, perimeter: ArrayLike, gap: ArrayLike) -> Array:
    """Small-gap view factor 1 - P s / (2 A) of two identical parallel plates [-].

    Raises ValueError where the rim loss P s / (2 A) exceeds 0.5: the expansion
    is meaningless there (use :func:`disc_view_factor`).
    """
    A = np.asarray(area, dtype=float)
    P = np.asarray(perimeter, dtype=float)
    s = np.asarray(gap, dtype=float)
    check_range("area", A, 0.0, lo_open=True, unit="m^2")
    check_range("perimeter", P, 0.0, lo_open=True, unit="m")
    check_range("gap", s, 0.0, unit="m")
    loss = P * s / (2.0 * A)
    if np.any(loss > 0.5):
        raise CaseError(f"gap = {np.max(s):g} m is too wide for the small-gap view factor "
                        f"(rim loss P s / 2A = {np.max(loss):.3g}); allowed range [0, 0.5]")
    return 1.0 - loss


def polygon_area_perimeter(xy: ArrayLike) -> tuple[float, float]:
    """Area [m^2] and perimeter [m] of a simple polygon given by its (k, 2) vertices."""
    p = np.asarray(xy, dtype=float)
    q = np.roll(p, -1, axis=0)
    area = 0.5 * abs(np.sum(p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]))
    return float(area), float(np.sum(np.linalg.norm(q - p, axis=1)))


def _in_cells(pts: Array, cells: Array) -> NDArray[np.bool_]:
    """Whether each point lies in any of the convex cells (m, k, 2) (counter-clockwise)."""
    a = cells[None, :, :, :]  # (1, m, k, 2)
    b = np.roll(cells, -1, axis=1)[None]
    p = pts[:, None, None, :]
    cross = (b[..., 0] - a[..., 0]) * (p[..., 1] - a[..., 1]) - \
        (b[..., 1] - a[..., 1]) * (p[..., 0] - a[..., 0])
    return np.any(np.all(cross >= 0.0, axis=2), axis=1)


def _ccw(cells: Array) -> Array:
    """Orient every convex cell counter-clockwise."""
    x, y = cells[..., 0], cells[..., 1]
    signed = np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1)
    return np.where((signed < 0)[:, None, None], cells[:, ::-1], cells)


def view_factor_mc(cells: ArrayLike, gap: float, n_rays: int = 200_000,
                   seed: int = 0) -> tuple[float, float]:
    """Monte Carlo view factor between a plate and its copy ``gap`` [m] above it.

    The plate is the union of non-overlapping convex ``cells`` (an (m, k, 2)
    array, or one (k, 2) convex polygon), e.g. the panels of a layer.
    Returns ``(F, standard_error)``.  Points are uniform on the plate (fan
    triangulation of each cell); directions are cosine-weighted (Malley's
    method), which samples diffuse emission; a ray counts if it lands on any
    cell of the copy.
    """
    c = np.asarray(cells, dtype=float)
    if c.ndim == 2:
        c = c[None]
    if c.ndim != 3 or c.shape[-1] != 2 or c.shape[1] < 3:
        raise CaseError(f"cells must have shape (m, k >= 3, 2), got {c.shape}")
    if n_rays < 1000:
        raise CaseError(f"n_rays = {n_rays} is too few; allowed range [1000, inf)")
    check_range("gap", gap, 0.0, lo_open=True, unit="m")
    c = _ccw(c)
    rng = np.random.default_rng(seed)
    k = c.shape[1]
    tri = np.concatenate([np.stack([c[:, 0], c[:, i], c[:, i + 1]], axis=1)
                          for i in range(1, k - 1)], axis=0)
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    w = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    pick = rng.choice(len(tri), size=n_rays, p=w / w.sum())
    u, v = rng.random(n_rays), rng.random(n_rays)
    flip = u + v > 1.0
    u, v = np.where(flip, 1 - u, u), np.where(flip, 1 - v, v)
    start = tri[pick, 0] + u[:, None] * e1[pick] + v[:, None] * e2[pick]
    # cosine-weighted direction: uniform point on the unit disc, lifted to the hemisphere
    rho, phi = np.sqrt(rng.random(n_rays)), 2 * np.pi * rng.random(n_rays)
    dz = np.sqrt(np.maximum(1.0 - rho**2, 1e-300))
    hit = start + (gap * rho / dz)[:, None] * np.stack([np.cos(phi), np.sin(phi)], axis=1)
    inside = np.zeros(n_rays, dtype=bool)
    chunk = max(1000, 2_000_000 // (c.shape[0] * k))  # bounds the (rays x cells x k) array
    for lo in range(0, n_rays, chunk):
        inside[lo:lo + chunk] = _in_cells(hit[lo:lo + chunk], c)
    F = float(inside.mean())
    return F, float(np.sqrt(max(F * (1 - F), 1e-300) / n_rays))
