"""Scene descriptions: geometry, media, plates and the analytic background (no mesh, no frequency).

A :class:`Scene` is everything the FEM needs that does not depend on the
frequency or the discretisation: the physical box (where fields are physical
and sampled), whether its bottom edge is a rigid ground, sound-hard obstacles
(removed from the mesh), media with other density / bulk modulus (the cloak),
thin plates (interior cracks with an optional transfer impedance), the
incident field and the background (incident plus its image in the ground).
The perfectly matched layer, mesh sizes and element order are solver options
(:func:`acoustics.solve.solve_frequency`).

Material parameters are relative to air: a medium carries the dimensionless
inverse-density tensor ``rho0 rho^-1`` (2 x 2, symmetric) and ``kappa0 / kappa``;
a plate carries its transfer inertance as an effective length
``ell = M / rho0`` [m] (M: acoustic mass per unit plate area [kg/m^2]),
``None`` for a rigid (hole-free) plate.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from origami_core.validation import check_range

from .fields import Field, PlaneWave
from .plates import PlateDynamics

__all__ = ["Circle", "Polygon", "Medium", "Plate", "Scene", "rigid_cylinder", "point_in_polygon"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Circle:
    """Sound-hard disk of radius ``radius`` [m] centred at ``centre`` [m] (a curved boundary)."""

    centre: tuple[float, float]
    radius: float

    def __post_init__(self) -> None:
        check_range("radius", self.radius, 0.0, lo_open=True, unit="m")

    def contains(self, x: Array, y: Array) -> NDArray[np.bool_]:
        return np.hypot(x - self.centre[0], y - self.centre[1]) < self.radius


def point_in_polygon(x: Array, y: Array, vertices: Array) -> NDArray[np.bool_]:
    """Even-odd rule, vectorised over points (``vertices`` (n, 2), any orientation)."""
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    v = np.asarray(vertices, float)
    inside = np.zeros(x.shape, bool)
    for (x1, y1), (x2, y2) in zip(v, np.roll(v, -1, axis=0), strict=True):  # loop over edges
        cond = (y1 > y) != (y2 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
        inside ^= cond & (x < xc)
    return inside


@dataclass(frozen=True)
class Polygon:
    """Sound-hard polygon (vertices (n, 2) [m], counter-clockwise or not)."""

    vertices: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        v = np.asarray(self.vertices, float)
        if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3:
            raise ValueError(f"Polygon vertices must be (n >= 3, 2), got {v.shape}")

    @property
    def array(self) -> Array:
        return np.asarray(self.vertices, float)

    def contains(self, x: Array, y: Array) -> NDArray[np.bool_]:
        return point_in_polygon(x, y, self.array)


@dataclass(frozen=True)
class Medium:
    """A region (polygon) filled with a fluid of other density / bulk modulus.

    ``rho_inv``: ``rho0 rho^-1`` as ((a11, a12), (a12, a22)), symmetric positive
    definite; ``kappa_inv``: ``kappa0 / kappa`` > 0.
    """

    polygon: Polygon
    rho_inv: tuple[tuple[float, float], tuple[float, float]]
    kappa_inv: float
    name: str = "medium"

    def __post_init__(self) -> None:
        r = np.asarray(self.rho_inv, float)
        if r.shape != (2, 2) or not np.allclose(r, r.T):
            raise ValueError(f"Medium {self.name}: rho_inv must be a symmetric 2x2, got {r}")
        check_range(f"Medium {self.name} eigenvalues of rho_inv", np.linalg.eigvalsh(r), 0.0,
                    lo_open=True)
        check_range(f"Medium {self.name} kappa_inv", self.kappa_inv, 0.0, lo_open=True)

    @property
    def slowness(self) -> float:
        """Largest ``c0 / c`` over directions: ``sqrt(kappa_inv / min eig(rho_inv))``."""
        return float(np.sqrt(self.kappa_inv / np.linalg.eigvalsh(np.asarray(self.rho_inv)).min()))


@dataclass(frozen=True)
class Plate:
    """A thin sound-hard plate along a polyline ((k, 2) [m]), meshed as an interior crack.

    ``ell``: transfer inertance ``M / rho0`` [m] of its perforation (pressure
    jump ``p- - p+ = -i omega M u``), ``None`` for a hole-free plate.  The plate has
    zero thickness in the mesh; its real thickness enters through ``ell`` and
    the effective-medium formulas.  ``dynamics``: the plate itself moves, in
    parallel with the holes (:class:`acoustics.plates.PlateDynamics`: the crack
    carries ``1 / (ell_eff - crack_offset)``, frequency-dependent with a panel
    resonance); ``None``: the plate is rigid (no coupling at all without holes).
    """

    points: tuple[tuple[float, float], ...]
    ell: float | None = None
    name: str = "plate"
    dynamics: PlateDynamics | None = None

    def __post_init__(self) -> None:
        v = np.asarray(self.points, float)
        if v.ndim != 2 or v.shape[1] != 2 or len(v) < 2:
            raise ValueError(f"Plate {self.name}: points must be (k >= 2, 2), got {v.shape}")
        if self.ell is not None:
            check_range(f"Plate {self.name} ell", self.ell, 0.0, lo_open=True, unit="m")
        if self.dynamics is not None and not isinstance(self.dynamics, PlateDynamics):
            raise ValueError(f"Plate {self.name}: dynamics must be a PlateDynamics or None, "
                             f"got {type(self.dynamics).__name__}")

    @property
    def coupled(self) -> bool:
        """Whether the two faces are coupled (holes or a moving plate)."""
        return self.ell is not None or self.dynamics is not None

    def jump_weight(self, k: float) -> complex:
        """Crack coupling ``1 / ell`` [1/m] at wavenumber ``k`` [rad/m] (holes and, with
        :attr:`dynamics`, the moving plate beside them); 0 for a rigid hole-free plate."""
        if self.dynamics is None:
            return 0.0 if self.ell is None else 1.0 / self.ell
        return self.dynamics.jump_weight(self.ell, k)

    @property
    def array(self) -> Array:
        return np.asarray(self.points, float)

    @property
    def length(self) -> float:
        return float(np.linalg.norm(np.diff(self.array, axis=0), axis=1).sum())


@dataclass(frozen=True)
class Scene:
    """Geometry and background of one 2-D scattering problem (see the module docstring).

    ``box = (x0, x1, y0, y1)`` [m] is the physical domain; with ``ground`` the
    edge ``y = y0`` is rigid and the PML wraps the other three sides.
    ``observation = (x0, x1, y0, y1)`` is the region of the cloaking metric.
    """

    name: str
    box: tuple[float, float, float, float]
    incident: Field = field(default_factory=PlaneWave)
    background: Field | None = None
    ground: bool = False
    obstacles: tuple[Circle | Polygon, ...] = ()
    media: tuple[Medium, ...] = ()
    plates: tuple[Plate, ...] = ()
    observation: tuple[float, float, float, float] | None = None

    def __post_init__(self) -> None:
        x0, x1, y0, y1 = self.box
        if not (x1 > x0 and y1 > y0):
            raise ValueError(f"Scene {self.name}: box = {self.box} must have x1 > x0, y1 > y0")
        if self.background is None:
            object.__setattr__(self, "background", self.incident)
        for ob in self.obstacles:
            pts = (np.array([[ob.centre[0] - ob.radius, ob.centre[1] - ob.radius],
                             [ob.centre[0] + ob.radius, ob.centre[1] + ob.radius]])
                   if isinstance(ob, Circle) else ob.array)
            lo_y = y0 if self.ground else y0 + 1e-12
            if (pts[:, 0].min() <= x0 or pts[:, 0].max() >= x1 or pts[:, 1].min() < lo_y - 1e-12
                    or pts[:, 1].max() >= y1):
                raise ValueError(f"Scene {self.name}: obstacle {ob} leaves the box {self.box}")
        self.check_plates()

    def check_plates(self) -> None:
        """Plates must not cut an obstacle (ValueError naming the plate)."""
        for pl in self.plates:
            pts = pl.array
            # sample each segment densely: a plate entering an obstacle is a geometry error
            s = np.linspace(0.0, 1.0, 33)[:, None, None]
            seg = pts[:-1][None] * (1 - s) + pts[1:][None] * s
            x, y = seg[..., 0].ravel(), seg[..., 1].ravel()
            for ob in self.obstacles:
                if ob.contains(x, y).any():
                    raise ValueError(f"Scene {self.name}: plate '{pl.name}' intersects the "
                                     f"obstacle {type(ob).__name__}; shorten or move the plate")

    def in_obstacle(self, x: Array, y: Array) -> NDArray[np.bool_]:
        out = np.zeros(np.shape(x), bool)
        for ob in self.obstacles:
            out |= ob.contains(x, y)
        return out

    def medium_index(self, x: Array, y: Array) -> NDArray[np.int64]:
        """Index of the medium containing each point, -1 for air."""
        idx = np.full(np.shape(x), -1, dtype=np.int64)
        for i, m in enumerate(self.media):
            idx[m.polygon.contains(x, y)] = i
        return idx


def rigid_cylinder(radius: float, half_width: float | None = None) -> Scene:
    """Sound-hard cylinder of ``radius`` [m] at the origin in free field.

    Unit-amplitude plane wave travelling along +x; physical box
    ``[-h, h]^2`` with ``h = half_width`` (default ``2.5 radius``).  The
    analytic scattered field is :func:`acoustics.analytic.rigid_cylinder_scattered`.
    """
    check_range("radius", radius, 0.0, lo_open=True, unit="m")
    h = 2.5 * radius if half_width is None else float(half_width)
    check_range("half_width", h, radius, lo_open=True, unit="m")
    return Scene(name="rigid_cylinder", box=(-h, h, -h, h), incident=PlaneWave(0.0),
                 obstacles=(Circle((0.0, 0.0), float(radius)),))
