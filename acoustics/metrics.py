"""Error norms and the cloaking metric (stage five).

* :func:`l2_error`: relative L2 error of a FEM field against a closed form,
  integrated with the FEM quadrature over the physical (non-PML) elements
  (in a PML the stretched field is not the physical one: never measure there).
* :func:`cloak_metric`: ``s = ||p_scene - p_ground|| / ||p_ground - p_incident||``
  over an observation region; with the scattered-field formulation
  ``p_scene - p_ground`` is the FEM unknown and ``p_ground - p_incident`` the
  analytic image (reflected) field, so ``s = 0`` is perfect cloaking and
  ``s ~ 1`` means the object scatters as strongly as the ground reflects.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from .mesh import REGION_PML

__all__ = ["l2_error", "cloak_metric", "observation_points"]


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
