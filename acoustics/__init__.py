"""Acoustic ground cloak from the deployed origami stack: 2-D Helmholtz FEM (scikit-fem).

Public entry points::

    acoustics.scenes.rigid_cylinder(radius)            # verification scene
    acoustics.solve_frequency(scene, frequency, **options) -> xarray.Dataset

Stages: design/geometry (``design``, ``unitcell``, ``cloak``, ``fields``, ``scenes``) ->
``mesh`` -> ``forms`` -> ``solve`` / ``sweep`` -> ``metrics`` -> ``figures``; pipelines in
``pipelines``, paper claims in ``claims``, the optional k-Wave check in ``kwave_check``.
"""

from . import scenes
from .solve import SolverOptions, solve_frequency

__all__ = ["scenes", "solve_frequency", "SolverOptions"]
