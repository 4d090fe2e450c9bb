"""The solve chain of a cloak scene, written once: mesh -> system -> probes -> solve -> metric.

Every acoustics pipeline and study scores a scene through this module:

- :func:`solve_point`: one frequency, one incidence (the scene's own beam);
  the metric s and, on request, the sampled grid fields;
- :func:`solve_band`: many frequencies x incidences on one mesh (resolving
  the highest frequency, PML tuned to the lowest), the frequency-independent
  matrices assembled once (:func:`acoustics.sweep.sweep`);
- :class:`ObjectCache`: the bare object depends only on the triangle (and the
  frequencies, angles and options), so designs on one triangle solve it once;
- :func:`point_ratio` / :func:`band_ratio`: s_object, s_cloak and their ratio;
- :class:`Detector` / :func:`detector_scores`: what a detector would see, from
  the same solves (``solve_point(..., detector=...)`` keeps the observed and
  circle samples): s per sector, the far-field pattern, the monostatic echo;
- :func:`band_summary`: band mean and worst case of a ratio array.

The metric is :func:`acoustics.metrics.cloak_metric` of the scattered field
against the ground's specular reflection ``p_ground - p_incident``.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .cloak import CloakDesign, SceneLayout, cloak_scene, object_scene
from .constants import wavenumber
from .fields import GaussianBeam, WithImage, sample_fields
from .metrics import (
    SECTORS,
    circle_points,
    cloak_metric,
    echo_reduction_db,
    far_field,
    observation_points,
    pattern,
    sector_masks,
    sector_metric,
)
from .sampling import probe_matrix
from .scenes import Scene
from .solve import HelmholtzSystem, SolverOptions, mesh_for, sample_grid
from .sweep import sweep

__all__ = ["solve_point", "solve_band", "ObjectCache", "point_ratio", "band_ratio", "Detector",
           "detector_scores", "band_summary"]

Array = NDArray[np.float64]


def _probes(system: HelmholtzSystem, scene: Scene, obs_step: float):
    """Observation points of ``scene`` and the matrix sampling the solution there."""
    x, y = observation_points(scene.observation, obs_step)
    P, valid = probe_matrix(system, x, y)
    if not valid.all():
        raise ValueError(f"scene {scene.name}: observation region leaves the fluid domain")
    return x, y, P


@dataclass(frozen=True)
class Detector:
    """Where the detector scores are taken (SI units, radians).

    ``radius``: the pattern circle about the origin [m], enclosing every
    scatterer (``r_scatter`` [m]: their circumscribed radius, which sets the
    number of modes) and inside the physical box
    (:func:`acoustics.metrics.pattern_radius`); ``n_circle`` samples on its
    upper half (a rigid ground).  ``incidence``: the beam's, for the sectors and
    the echo direction.  ``n_pattern``: angles of the reported pattern over
    0..180 deg.
    """

    radius: float
    r_scatter: float
    incidence: float
    n_circle: int = 256
    n_pattern: int = 181

    def __post_init__(self) -> None:
        if not 0.0 < self.r_scatter < self.radius:
            raise ValueError(f"r_scatter = {self.r_scatter:g} m must lie in (0, radius = "
                             f"{self.radius:g} m): the circle must enclose every scatterer")
        sector_masks(np.zeros(1), np.zeros(1), self.incidence)  # rejects normal incidence

    @property
    def echo_angle(self) -> float:
        """Direction back to the source [rad from +x]: the beam's reversed direction."""
        return float(np.pi / 2 + self.incidence)

    @property
    def specular_angle(self) -> float:
        """Direction of the ground's specular reflection [rad from +x]."""
        return float(np.pi / 2 - self.incidence)

    @property
    def pattern_angles(self) -> NDArray[np.float64]:
        """Angles of the reported pattern [rad from +x], 0..pi."""
        return np.linspace(0.0, np.pi, self.n_pattern)


def solve_point(scene: Scene, frequency: float, opts: SolverOptions, obs_step: float,
                grid_step: float | None = None, mesh_frequency: float | None = None,
                k_ref: float | None = None, detector: Detector | None = None
                ) -> dict[str, Any]:
    """Mesh, assemble and solve one scene at ``frequency`` [Hz]; its metric s.

    ``mesh_frequency`` [Hz] / ``k_ref`` [rad/m]: mesh and PML strength of another
    frequency (a sweep's), default ``frequency``.  ``grid_step`` [m]: also sample
    the fields on a grid (for figures).  ``detector``: also keep what
    :func:`detector_scores` needs from this solve (key ``"detector"``: the
    observed ``u`` and reflection, the points, and ``u`` on the pattern circle).
    Returns s, n_dof, wall [s], residual, factor [s], grid and the LU memory [bytes].
    """
    t0 = time.perf_counter()
    k = wavenumber(frequency)
    system = HelmholtzSystem(mesh_for(scene, mesh_frequency or frequency, opts), opts,
                             k_ref or k)
    sol = system.solve(k)
    x, y, P = _probes(system, scene, obs_step)
    u_obs = P @ sol.u[:, 0]
    refl = scene.background(x, y, k) - scene.incident(x, y, k)
    s = cloak_metric(u_obs, refl)
    grid = sample_grid(sol, grid_step) if grid_step else None
    out = dict(s=s, n_dof=system.ndof, wall=time.perf_counter() - t0,
               residual=float(sol.residual.max()), factor=sol.factor_time, grid=grid,
               memory=sol.stats["lu_memory_bytes"])
    if detector is not None:
        cx, cy, _ = circle_points(detector.radius, detector.n_circle, ground=True)
        Pc, valid = probe_matrix(system, cx, cy)
        if not valid.all():
            raise ValueError(f"scene {scene.name}: the pattern circle r = {detector.radius:g} m "
                             "leaves the fluid domain")
        out["detector"] = dict(x=x, y=y, u=u_obs, reflected=refl, circle_u=Pc @ sol.u[:, 0],
                               k=k)
    return out


def solve_band(scene: Scene, freqs: Sequence[float], angles: Sequence[float],
               opts: SolverOptions, obs_step: float, waist: float, *, method: str = "direct",
               rtol: float | None = None, workers: int | None = None) -> tuple[Array, dict]:
    """s of ``scene`` at every (frequency [Hz], incidence [rad]): array (n_f, n_a).

    The Gaussian beam (``waist`` [m], image in the ground) of each angle
    replaces the scene's own.  One mesh for the highest frequency, PML strong
    enough at the lowest.  Returns ``(s, stats)``: DOF, set-up / sweep / metric
    times [s], the sweep's residual, factorisations, iterations and basis size.
    """
    freqs = np.asarray(freqs, float)
    angles = np.asarray(angles, float)
    if freqs.ndim != 1 or angles.ndim != 1 or freqs.size == 0 or angles.size == 0:
        raise ValueError(f"freqs and angles must be non-empty 1-D, got shapes {freqs.shape}, "
                         f"{angles.shape}")
    t = time.perf_counter()
    ks = wavenumber(freqs)
    backgrounds = [WithImage(GaussianBeam(float(a), waist)) for a in angles]
    system = HelmholtzSystem(mesh_for(scene, float(freqs.max()), opts), opts, float(ks.min()))
    x, y, P = _probes(system, scene, obs_step)
    setup = time.perf_counter() - t
    kw = {k: v for k, v in dict(rtol=rtol, workers=workers).items() if v is not None}
    r = sweep(system, ks, backgrounds, P, method=method, **kw)
    t = time.perf_counter()
    # p_ground - p_incident: the incident beams' images, every frequency at once
    refl = sample_fields(x, 2.0 * backgrounds[0].ground - y, ks,
                         [b.field for b in backgrounds])[0]
    s = np.array([[cloak_metric(r.values[i, j], refl[i, :, j]) for j in range(angles.size)]
                  for i in range(freqs.size)])
    metric = time.perf_counter() - t
    return s, dict(n_dof=system.ndof, setup_s=setup, sweep_s=r.wall_time, metric_s=metric,
                   rhs_s=r.rhs_time, factor_s=r.factor_time, solve_s=r.solve_time,
                   projection_s=r.projection_time, residual_max=float(r.residual.max()),
                   n_factorisations=r.n_factorisations, method=r.method,
                   iterations_max=int(r.iterations.max()),
                   iterations_total=int(r.iterations.sum()), basis_size=r.basis_size,
                   wall=setup + r.wall_time + metric)


class ObjectCache:
    """Solves of the bare object, keyed by its triangle (w, H1, H2) and the solve settings.

    The object scene depends on the design only through the triangle, so
    every design on one triangle reuses one solve.
    """

    def __init__(self) -> None:
        self._store: dict[Hashable, Any] = {}

    @staticmethod
    def key(design: CloakDesign, *settings: Hashable) -> tuple:
        cm = design.cmap
        return (round(cm.w, 12), round(cm.H1, 12), round(cm.H2, 12), *settings)

    def get(self, key: Hashable, solve: Callable[[], Any]) -> Any:
        """The cached result for ``key``, computing it with ``solve()`` the first time."""
        if key not in self._store:
            self._store[key] = solve()
        return self._store[key]

    def __len__(self) -> int:
        return len(self._store)


def point_ratio(design: CloakDesign, layout: SceneLayout, model: str, frequency: float,
                opts: SolverOptions, obs_step: float, cache: ObjectCache | None = None,
                grid_step: float | None = None) -> dict[str, Any]:
    """s_object, s_cloak and s_cloak / s_object of one design at ``frequency`` [Hz].

    The object solve comes from ``cache`` unless grid fields are asked for.
    """
    def obj_solve():
        return solve_point(object_scene(design, layout), frequency, opts, obs_step,
                           grid_step=grid_step)

    if cache is None or grid_step is not None:
        obj = obj_solve()
    else:
        obj = cache.get(ObjectCache.key(design, frequency, opts, obs_step, layout), obj_solve)
    clk = solve_point(cloak_scene(design, layout, model), frequency, opts, obs_step,
                      grid_step=grid_step)
    return dict(s_object=obj["s"], s_cloak=clk["s"], ratio=clk["s"] / obj["s"],
                n_dof=clk["n_dof"], residual=max(obj["residual"], clk["residual"]),
                wall=obj["wall"] + clk["wall"], grids=(obj["grid"], clk["grid"]))


def band_ratio(design: CloakDesign, layout: SceneLayout, model: str, freqs: Sequence[float],
               angles: Sequence[float], opts: SolverOptions, obs_step: float,
               cache: ObjectCache | None = None) -> dict[str, Any]:
    """s_object, s_cloak and their ratio over the band (arrays (n_f, n_a))."""
    def obj_solve():
        return solve_band(object_scene(design, layout), freqs, angles, opts, obs_step,
                          layout.waist)

    if cache is None:
        obj = obj_solve()
    else:
        key = ObjectCache.key(design, tuple(np.round(freqs, 9)), tuple(np.round(angles, 12)),
                              opts, obs_step, layout)
        obj = cache.get(key, obj_solve)
    clk = solve_band(cloak_scene(design, layout, model), freqs, angles, opts, obs_step,
                     layout.waist)
    return dict(s_object=obj[0], s_cloak=clk[0], ratio=clk[0] / obj[0],
                n_dof=clk[1]["n_dof"],
                residual=max(obj[1]["residual_max"], clk[1]["residual_max"]),
                wall=obj[1]["wall"] + clk[1]["wall"])


def detector_scores(scenes: dict[str, dict[str, Any]], detector: Detector,
                    reference: str = "object") -> dict[str, Any]:
    """Sector s, far-field pattern and echo of solved scenes, and their ratios to ``reference``.

    ``scenes``: name -> :func:`solve_point` result with ``detector``.  For each
    scene: ``s_<sector>`` (:func:`acoustics.metrics.sector_metric`), ``pattern``
    (complex ``F`` at ``detector.pattern_angles``), ``echo`` (``|F|`` back to the
    source), ``specular_lobe`` (``|F|`` in the specular direction) and
    ``backscatter_power`` (``sum |F|^2`` over the pattern directions on the
    source's side); for every other scene also ``<sector>_ratio`` = its sector s
    over the reference's, ``echo_reduction_dB``
    (:func:`acoustics.metrics.echo_reduction_db`) and ``backscatter_reduction_dB``
    (``10 log10`` of the reference's back-scattered far-field power over its own:
    the echo averaged over the back-scatter directions).
    """
    out: dict[str, Any] = {}
    phi = detector.pattern_angles
    for name, res in scenes.items():
        d = res["detector"]
        masks = sector_masks(d["x"], d["y"], detector.incidence)
        sec = sector_metric(d["u"], d["reflected"], masks)
        a = far_field(d["circle_u"], d["k"], detector.radius, ground=True,
                      r_scatter=detector.r_scatter)
        row = {f"s_{k}": v for k, v in sec.items()}
        F = pattern(a, phi)
        back = sector_masks(np.cos(phi), np.sin(phi), detector.incidence)["backscatter"]
        row.update(pattern=F, backscatter_power=float(np.sum(np.abs(F) ** 2 * back)),
                   echo=float(abs(pattern(a, np.array([detector.echo_angle]))[0])),
                   specular_lobe=float(abs(pattern(a, np.array([detector.specular_angle]))[0])),
                   n_points={k: int(m.sum()) for k, m in masks.items()})
        out[name] = row
    ref = out[reference]
    for name, row in out.items():
        if name == reference:
            continue
        row.update({f"{k}_ratio": row[f"s_{k}"] / ref[f"s_{k}"] for k in SECTORS})
        row["echo_reduction_dB"] = echo_reduction_db(ref["echo"], row["echo"])
        row["backscatter_reduction_dB"] = float(10.0 * np.log10(ref["backscatter_power"]
                                                                 / row["backscatter_power"]))
    return out


def band_summary(ratio: NDArray[np.float64]) -> dict[str, float]:
    """Band mean and worst case (largest) of a ratio array over (frequency, incidence)."""
    r = np.asarray(ratio, float)
    if r.size == 0 or not np.all(np.isfinite(r)):
        raise ValueError(f"band_summary: the band's ratios must be finite and non-empty, got {r}")
    return dict(mean=float(r.mean()), worst=float(r.max()), best=float(r.min()))
