"""s of a scene over a small band of frequencies and incidence angles, on one mesh.

Used by the design study (robustness of its best design) and the design
search (its robust objective): one mesh for the highest frequency, the
frequency-independent matrices assembled once, one factorisation per
frequency for every angle (:func:`acoustics.sweep.sweep`, ``method="direct"``),
the metric :func:`acoustics.metrics.cloak_metric` on the observation points.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from .cloak import CloakDesign, SceneLayout, cloak_scene, object_scene
from .constants import wavenumber
from .fields import GaussianBeam, WithImage, sample_fields
from .metrics import cloak_metric, observation_points
from .sampling import probe_matrix
from .scenes import Scene
from .solve import HelmholtzSystem, SolverOptions, mesh_for
from .sweep import sweep

__all__ = ["band_s", "band_ratio"]

Array = NDArray[np.float64]


def band_s(scene: Scene, freqs: Sequence[float], angles: Sequence[float],
           opts: SolverOptions, obs_step: float, waist: float) -> tuple[Array, dict]:
    """s of ``scene`` at every (frequency [Hz], incidence [rad]): array (n_f, n_a).

    The beam of each angle replaces the scene's own (same waist, image in the
    ground).  Returns ``(s, stats)``: DOF, the largest sweep residual, wall time.
    """
    t0 = time.perf_counter()
    freqs = np.asarray(freqs, float)
    angles = np.asarray(angles, float)
    if freqs.ndim != 1 or angles.ndim != 1 or freqs.size == 0 or angles.size == 0:
        raise ValueError(f"freqs and angles must be non-empty 1-D, got shapes {freqs.shape}, "
                         f"{angles.shape}")
    ks = wavenumber(freqs)
    bgs = [WithImage(GaussianBeam(float(a), waist)) for a in angles]
    system = HelmholtzSystem(mesh_for(scene, float(freqs.max()), opts), opts, float(ks.min()))
    x, y = observation_points(scene.observation, obs_step)
    P, valid = probe_matrix(system, x, y)
    if not valid.all():
        raise ValueError(f"scene {scene.name}: observation region leaves the fluid domain")
    r = sweep(system, ks, bgs, P, method="direct")
    refl = sample_fields(x, 2.0 * bgs[0].ground - y, ks, [b.field for b in bgs])[0]
    s = np.array([[cloak_metric(r.values[i, j], refl[i, :, j]) for j in range(angles.size)]
                  for i in range(freqs.size)])
    return s, dict(n_dof=system.ndof, residual=float(r.residual.max()),
                   wall=time.perf_counter() - t0)


def band_ratio(design: CloakDesign, layout: SceneLayout, model: str, freqs: Sequence[float],
               angles: Sequence[float], opts: SolverOptions, obs_step: float,
               cache: dict | None = None) -> dict:
    """s_object, s_cloak and their ratio over the band (arrays (n_f, n_a)).

    ``cache`` maps a triangle (and the band and options) to its object band,
    so designs on the same triangle solve the object once.
    """
    cm = design.cmap
    key = (round(cm.w, 12), round(cm.H1, 12), round(cm.H2, 12), tuple(np.round(freqs, 9)),
           tuple(np.round(angles, 12)), opts, obs_step, layout)
    obj = cache.get(key) if cache is not None else None
    if obj is None:
        obj = band_s(object_scene(design, layout), freqs, angles, opts, obs_step, layout.waist)
        if cache is not None:
            cache[key] = obj
    clk = band_s(cloak_scene(design, layout, model), freqs, angles, opts, obs_step,
                 layout.waist)
    return dict(s_object=obj[0], s_cloak=clk[0], ratio=clk[0] / obj[0],
                n_dof=clk[1]["n_dof"], residual=max(obj[1]["residual"], clk[1]["residual"]),
                wall=obj[1]["wall"] + clk[1]["wall"])
