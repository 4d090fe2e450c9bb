"""Time-domain cross-check of the FEM with k-Wave (k-wave-python, Python backend; optional).

k-wave-python 0.6.x downloads its C++ binaries when it is imported and fails
without network.  :func:`import_kwave` imports it with ``urlretrieve`` replaced
by a stub that raises ``TimeoutError``, which k-Wave's installer catches: no
download is attempted, nothing needs the network, and only the pure-Python /
NumPy backend (``backend="python"``) is used.  Install it in its own
environment (``pip install k-wave-python==0.6.2``: it pins numpy, scipy and
matplotlib); tests that need it are marked ``requires_kwave`` and skipped
where it is absent.

k-Wave has no sound-hard boundary: rigid bodies (the object, the ground) are
high-density inclusions (``density_ratio``; 100 is the best compromise: 30
penetrates, 300 and 1000 ring at the sharp density jump, and a dense ground
needs ``cfl = 0.1`` to stay stable).  Cells cut by a boundary get the
inverse-density average of their covered fraction (:func:`_dense`).  The
source is a row (or column) of grid points driven with a Gaussian-modulated
tone burst at f0, each with the amplitude and phase of the wanted incident
field on that line (tapered to zero before the PML); the f0 component of the
pressure is accumulated on the fly at every time step (running DFT), so no
time series is stored.  The FEM solves the same problem
exactly: its incident field is the same line of monopoles,
``sum_j s_j (i/4) H0(k |r - r_j|)`` (:class:`LineSources`).  The unknown
amplitude scale of the k-Wave source is fitted on the free-field run.
"""

from __future__ import annotations

import importlib.util
import logging
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING
from unittest import mock

import numpy as np
from numpy.typing import NDArray
from scipy import fft, special

from origami_core.validation import check_count, check_range

from .constants import C0, RHO0, wavelength, wavenumber
from .fields import Field, GaussianBeam, WithImage

if TYPE_CHECKING:
    from .cloak import CloakDesign, SceneLayout

__all__ = ["available", "import_kwave", "LineSources", "cylinder_check", "object_check",
           "step_time", "slit_cloak_budget"]


def available() -> bool:
    """Whether k-wave-python is importable (without importing it)."""
    return importlib.util.find_spec("kwave") is not None


def import_kwave():
    """Import k-wave-python without letting it download binaries; returns its modules."""
    if not available():
        raise ImportError("k-wave-python is not installed (pip install 'spaced-origami[kwave]')")

    def _no_download(*args, **kwargs):
        raise TimeoutError("k-wave binary download disabled by acoustics.kwave_check")

    logger = logging.getLogger()
    level = logger.level
    with mock.patch("urllib.request.urlretrieve", _no_download):
        logger.setLevel(logging.ERROR)
        try:
            import kwave  # noqa: F401
            from kwave import kgrid, kmedium, ksensor, ksource
            from kwave.solvers import kspace_solver
        finally:
            logger.setLevel(level)
    return dict(kgrid=kgrid, kmedium=kmedium, ksensor=ksensor, ksource=ksource,
                solver=kspace_solver)


@dataclass(frozen=True, eq=False)
class LineSources(Field):
    """Monopole line sources (2-D point sources) at ``points`` (n, 2) [m] with complex
    ``strengths`` (n,): ``p = sum_j s_j (i/4) H0^(1)(k |r - r_j|)`` (exp(-i omega t))."""

    points: NDArray[np.float64]
    strengths: NDArray[np.complex128]

    def evaluate(self, x, y, k):
        x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        shape = x.shape
        xr, yr = x.ravel(), y.ravel()
        p = np.zeros(xr.size, complex)
        px = np.zeros(xr.size, complex)
        py = np.zeros(xr.size, complex)
        for lo in range(0, xr.size, 4096):  # blocks of points, vectorised over sources
            sl = slice(lo, lo + 4096)
            dx = xr[sl, None] - self.points[None, :, 0]
            dy = yr[sl, None] - self.points[None, :, 1]
            r = np.hypot(dx, dy)
            if np.any(r < 1e-9):
                raise ValueError("LineSources evaluated on a source point")
            g = 0.25j * special.hankel1(0, k * r) * self.strengths
            dg = -0.25j * k * special.hankel1(1, k * r) * self.strengths / r
            p[sl] = g.sum(axis=1)
            px[sl] = (dg * dx).sum(axis=1)
            py[sl] = (dg * dy).sum(axis=1)
        return p.reshape(shape), px.reshape(shape), py.reshape(shape)


def _taper(s: NDArray[np.float64], lo: float, hi: float, width: float) -> NDArray[np.float64]:
    """Smooth window: 1 inside [lo + width, hi - width], cos^2 down to 0 at lo, hi."""
    a = np.clip((s - lo) / width, 0, 1)
    b = np.clip((hi - s) / width, 0, 1)
    return np.sin(0.5 * np.pi * a) ** 2 * np.sin(0.5 * np.pi * b) ** 2


def _simulate(kw, c, rho, dx, src_mask, src_amp, f0, t_end, cfl, pml, n_steps=None):
    """Run k-Wave and return the f0 phasor of p on the grid (running DFT, exp(-i w t)).

    ``n_steps`` stops after that many of the ``Nt`` steps (for timing: the phasor is
    then incomplete); ``info['step_s']`` and ``info['step_cpu_s']`` are the mean wall
    and process CPU time of one step [s].
    """
    Nx, Ny = c.shape
    dt = cfl * dx / float(c.max())
    Nt = int(np.ceil(t_end / dt))
    kgrid = kw["kgrid"].kWaveGrid([Nx, Ny], [dx, dx])
    kgrid.setTime(Nt, dt)
    medium = kw["kmedium"].kWaveMedium(sound_speed=c, density=rho)
    w0 = 2 * np.pi * f0
    tau = 1.5 / f0
    t0 = 4 * tau
    t = np.arange(Nt) * dt
    env = np.exp(-(((t - t0) / tau) ** 2))
    order = np.argsort(np.flatnonzero(src_mask.ravel()))  # C order, as k-Wave reads the mask
    amp = src_amp[order]
    source = kw["ksource"].kSource()
    source.p_mask = src_mask.astype(float)
    source.p = np.abs(amp)[:, None] * np.cos(w0 * t[None, :] - np.angle(amp)[:, None]) * env
    source.p_mode = "additive"
    probe = np.zeros_like(c, dtype=bool)
    probe[Nx // 2, Ny // 2] = True
    sensor = kw["ksensor"].kSensor(mask=probe.astype(float), record=["p"])
    sim = kw["solver"].Simulation(kgrid, medium, source, sensor, pml_size=(pml, pml),
                                  pml_alpha=(2.0, 2.0), quiet=True, smooth_p0=False,
                                  dtype=np.float64)
    sim.setup()
    acc = np.zeros(c.shape, complex)
    rot = np.exp(1j * w0 * dt)
    ph = np.exp(1j * w0 * dt)  # phase of step n + 1 (the field after the step)
    n_run = Nt if n_steps is None else min(int(n_steps), Nt)
    t_loop, cpu_loop = time.perf_counter(), time.process_time()
    for _ in range(n_run):
        sim.step()
        acc += np.asarray(sim.p) * ph
        ph *= rot
    step_s = (time.perf_counter() - t_loop) / max(n_run, 1)
    step_cpu_s = (time.process_time() - cpu_loop) / max(n_run, 1)
    if not np.all(np.isfinite(acc)):
        raise FloatingPointError("k-Wave run went unstable (lower cfl or density_ratio)")
    return acc * dt, dict(Nt=Nt, dt=dt, grid=(Nx, Ny), step_s=step_s,
                           step_cpu_s=step_cpu_s, steps_run=n_run)


def _dense(inside, X, Y, dx, ratio, n_sub=4):
    """Density of air with inclusions of ``ratio`` rho0 where ``inside(x, y)``; cells cut
    by the boundary get the inverse-density average of their covered fraction
    (n_sub^2 sub-samples), which removes most of the staircase error."""
    off = (np.arange(n_sub) + 0.5) / n_sub - 0.5
    frac = np.zeros(X.shape)
    for ox in off:
        for oy in off:
            frac += inside(X + ox * dx, Y + oy * dx)
    frac /= n_sub**2
    return RHO0 / ((1.0 - frac) + frac / ratio)


def _grid(box, dx, pad, pml):
    x0, x1, y0, y1 = box
    nx = int(np.ceil((x1 - x0 + 2 * pad) / dx)) + 2 * pml + 1
    ny = int(np.ceil((y1 - y0 + 2 * pad) / dx)) + 2 * pml + 1
    xs = x0 - pad - pml * dx + dx * np.arange(nx)
    ys = y0 - pad - pml * dx + dx * np.arange(ny)
    return np.meshgrid(xs, ys, indexing="ij")


def _ground_grid(box, dx, pml):
    """Grid of a ground scene: the FEM box padded by 0.3 m, 0.6 m of ground below it
    (a dense inclusion in k-Wave), ``pml`` cells of PML around."""
    x0, x1, _, y1 = box
    return _grid((x0, x1, -0.6, y1), dx, 0.3, pml)


def _ground_t_end(X, Y, frequency):
    """Duration of a ground-scene run [s]: the tone burst (8 tau) and two transits of
    the grid's diagonal, after which the f0 content has left through the PML."""
    return 4 * 1.5 / frequency * 2 + 2 * np.hypot(X.max() - X.min(), Y.max() - Y.min()) / C0


def _fem_at(scene, frequency, x, y, ppw=12.0):
    from .sampling import probe_matrix
    from .solve import HelmholtzSystem, SolverOptions, mesh_for

    k = wavenumber(frequency)
    o = SolverOptions(ppw=ppw)
    system = HelmholtzSystem(mesh_for(scene, frequency, o), o, k)
    sol = system.solve(k)
    P, valid = probe_matrix(system, x, y)
    if not valid.all():
        raise ValueError("comparison points outside the FEM domain")
    return P @ sol.u[:, 0]


def cylinder_check(ppw: float = 8.0, radius: float = 0.5, frequency: float = 300.0,
                   density_ratio: float = 100.0, cfl: float = 0.2, pml: int = 20) -> dict:
    """Rigid cylinder, incident field of a line of sources at the left: k-Wave vs FEM.

    Returns the relative L2 difference of the scattered f0 fields on the grid
    points of the FEM box (more than one cell outside the staircased cylinder),
    the wall times and the grid.
    """
    from .scenes import Circle, Scene

    t0 = time.perf_counter()
    kw = import_kwave()
    lam = wavelength(frequency)
    dx = lam / ppw
    h = 2.5 * radius
    box = (-h, h, -h, h)
    X, Y = _grid(box, dx, 0.4, pml)
    src_col = np.argmin(np.abs(X[:, 0] - (-h - 0.25)))
    inner = (Y[0] > Y[0, pml] + 0.3) & (Y[0] < Y[0, -pml - 1] - 0.3)
    mask = np.zeros(X.shape, bool)
    mask[src_col, inner] = True
    w = _taper(Y[src_col, inner], Y[0, pml] + 0.3, Y[0, -pml - 1] - 0.3, 1.0)
    pts = np.stack([X[mask], Y[mask]], axis=1)
    c = np.full(X.shape, C0)
    rho = np.full(X.shape, RHO0)
    t_end = 4 * 1.5 / frequency * 2 + 3 * (X.max() - X.min()) / C0
    free, info = _simulate(kw, c, rho, dx, mask, w.astype(complex), frequency, t_end, cfl, pml)
    rho_obj = _dense(lambda x, y: np.hypot(x, y) < radius, X, Y, dx, density_ratio)
    obj, _ = _simulate(kw, c, rho_obj, dx, mask, w.astype(complex), frequency, t_end, cfl, pml)
    t_kw = time.perf_counter() - t0
    sel = ((np.abs(X) < h - 1e-9) & (np.abs(Y) < h - 1e-9) & (np.hypot(X, Y) > radius + 1.5 * dx))
    x, y = X[sel], Y[sel]
    inc = LineSources(pts, w.astype(complex))
    k = wavenumber(frequency)
    scene = Scene("cylinder_lines", box, incident=inc, obstacles=(Circle((0, 0), radius),))
    ps_fem = _fem_at(scene, frequency, x, y)
    pinc = inc(x, y, k)
    scale = np.vdot(pinc, free[sel]) / np.vdot(pinc, pinc)
    ps_kw = (obj[sel] - free[sel]) / scale
    err = float(np.linalg.norm(ps_kw - ps_fem) / np.linalg.norm(ps_fem))
    inc_err = float(np.linalg.norm(free[sel] / scale - pinc) / np.linalg.norm(pinc))
    return dict(error=err, incident_error=inc_err, wall_s=time.perf_counter() - t0,
                kwave_s=t_kw, grid=info["grid"], Nt=info["Nt"], ppw=ppw,
                density_ratio=density_ratio)


def object_check(ppw: float = 8.0, frequency: float = 300.0, density_ratio: float = 100.0,
                 cfl: float = 0.1, pml: int = 20, design=None, layout=None) -> dict:
    """The object scene (triangle on a rigid ground) in k-Wave and in the FEM.

    The incident field is a row of sources above the physical box driven with
    the Gaussian beam's phasor on that row; the FEM takes the same sources
    (and their image in the ground).  Returns ``s_object`` from both and the
    relative L2 difference of ``p_scene - p_ground`` on the observation region.
    """
    from .cloak import SceneLayout, derive_design
    from .metrics import cloak_metric
    from .scenes import Polygon, Scene, point_in_polygon

    t0 = time.perf_counter()
    kw = import_kwave()
    design = design or derive_design()
    layout = layout or SceneLayout()
    box = layout.box(design)
    obs = layout.observation(design)
    lam = wavelength(frequency)
    dx = lam / ppw
    x0, x1, y0, y1 = box
    X, Y = _ground_grid(box, dx, pml)
    src_row = np.argmin(np.abs(Y[0] - (y1 + 0.2)))
    lo, hi = X[pml, 0] + 0.2, X[-pml - 1, 0] - 0.2
    inner = (X[:, 0] > lo) & (X[:, 0] < hi)
    mask = np.zeros(X.shape, bool)
    mask[inner, src_row] = True
    k = wavenumber(frequency)
    beam = GaussianBeam(layout.incidence, layout.waist)
    amp = beam(X[inner, src_row], Y[inner, src_row], k) * _taper(X[inner, src_row], lo, hi, 1.0)
    pts = np.stack([X[mask], Y[mask]], axis=1)
    c = np.full(X.shape, C0)
    rho_free = np.full(X.shape, RHO0)
    rho_ground = _dense(lambda x, y: y < 0, X, Y, dx, density_ratio)
    poly = design.cmap.object_polygon()
    rho_obj = _dense(lambda x, y: (y < 0) | point_in_polygon(x, y, poly), X, Y, dx,
                     density_ratio)
    t_end = _ground_t_end(X, Y, frequency)
    runs = {}
    for name, rho in (("free", rho_free), ("ground", rho_ground), ("object", rho_obj)):
        runs[name], info = _simulate(kw, c, rho, dx, mask, amp, frequency, t_end, cfl, pml)
    t_kw = time.perf_counter() - t0
    sel = ((X > obs[0]) & (X < obs[1]) & (Y > obs[2]) & (Y < obs[3]))
    x, y = X[sel], Y[sel]
    inc = LineSources(pts, amp)
    pinc = inc(x, y, k)
    scale = np.vdot(pinc, runs["free"][sel]) / np.vdot(pinc, pinc)
    rel_kw = (runs["object"][sel] - runs["ground"][sel]) / scale
    refl_kw = (runs["ground"][sel] - runs["free"][sel]) / scale
    s_kw = cloak_metric(rel_kw, refl_kw)
    scene = Scene("object_lines", box, incident=inc, background=WithImage(inc), ground=True,
                  obstacles=(Polygon(tuple(map(tuple, design.cmap.object_polygon()))),),
                  observation=obs)
    rel_fem = _fem_at(scene, frequency, x, y)
    refl_fem = WithImage(inc)(x, y, k) - pinc
    s_fem = cloak_metric(rel_fem, refl_fem)
    diff = float(np.linalg.norm(rel_kw - rel_fem) / np.linalg.norm(rel_fem))
    return dict(s_object_kwave=s_kw, s_object_fem=s_fem, field_difference=diff,
                reflection_difference=float(np.linalg.norm(refl_kw - refl_fem)
                                            / np.linalg.norm(refl_fem)),
                wall_s=time.perf_counter() - t0, kwave_s=t_kw, grid=info["grid"],
                Nt=info["Nt"], ppw=ppw, density_ratio=density_ratio)


def step_time(shape: tuple[int, int], dx: float = 1e-3, n_steps: int = 20, cfl: float = 0.1,
              density_ratio: float = 100.0, frequency: float = 300.0, pml: int = 20) -> dict:
    """Measured wall time of one k-Wave step on a ``shape`` (nx, ny) grid of spacing
    ``dx`` [m], set up as the ground scenes are (dense ground in the lower third, a
    source row near the top, the running f0 DFT): ``step_s`` [s] and
    ``ns_per_cell_step`` [ns], the mean wall time over ``n_steps`` steps after the
    setup, and the same in process CPU time (``step_cpu_s``, ``cpu_ns_per_cell_step``:
    less dependent on the machine's load; NumPy's FFT runs on one core)."""
    check_count("n_steps", n_steps, 1)
    check_count("len(shape)", len(shape), 2, 2)
    nx, ny = (int(n) for n in check_count("shape", shape, 2 * pml + 8))
    check_range("dx", dx, 0.0, lo_open=True, unit="m")
    kw = import_kwave()
    c = np.full((nx, ny), C0)
    rho = np.full((nx, ny), RHO0)
    rho[:, : ny // 3] = density_ratio * RHO0
    mask = np.zeros((nx, ny), bool)
    mask[pml + 2: nx - pml - 2, ny - pml - 4] = True
    amp = np.ones(int(mask.sum()), complex)
    _, info = _simulate(kw, c, rho, dx, mask, amp, frequency, (n_steps + 0.5) * cfl * dx / C0,
                        cfl, pml, n_steps=n_steps)
    return dict(shape=(nx, ny), cells=nx * ny, n_steps=info["steps_run"], step_s=info["step_s"],
                step_cpu_s=info["step_cpu_s"], ns_per_cell_step=info["step_s"] / (nx * ny) * 1e9,
                cpu_ns_per_cell_step=info["step_cpu_s"] / (nx * ny) * 1e9)


def slit_cloak_budget(dx: float = 1e-3, cfl: float = 0.1, frequency: float = 300.0,
                      pml: int = 20, ns_per_cell_step: float | None = None,
                      design: CloakDesign | None = None,
                      layout: SceneLayout | None = None) -> dict:
    """Grid, time step and step count of a k-Wave run of the paper-2D slit cloak
    (``CloakSpec(opening="slit")``: 8 mm slits in 3 mm plates at 5 cm) in the
    ground-scene set-up of :func:`object_check` (the FEM box padded, ground, PML).

    ``dx`` [m] must resolve the plates and slits: returns the cells across a slit
    and across a plate, the grid ``(nx, ny)``, ``cells``, ``dt`` [s] (``cfl dx / c0``),
    ``t_end`` [s], ``Nt``, the grid padded to FFT-friendly sizes (``fft_grid``,
    ``fft_cells``) and, with a measured ``ns_per_cell_step`` (:func:`step_time` on an
    FFT-friendly grid), ``estimate_s``: the time of one run [s] (a comparison needs
    three: free field, ground, scene).  Builds no k-Wave objects, so it needs no
    k-wave-python.
    """
    from .cloak import CloakSpec, SceneLayout, derive_design

    check_range("dx", dx, 0.0, 0.1, lo_open=True, unit="m")
    check_range("cfl", cfl, 0.0, 1.0, lo_open=True, hi_open=True)
    design = design or derive_design(CloakSpec(opening="slit"), build_stack=False)
    layout = layout or SceneLayout()
    X, Y = _ground_grid(layout.box(design), dx, pml)
    dt = cfl * dx / C0
    t_end = _ground_t_end(X, Y, frequency)
    # a run would pad the grid to FFT-friendly sizes: NumPy's FFT on 3033 x 1917
    # (factors 337, 71) took 1.8x the time per cell of 3072 x 1920
    fft_grid = tuple(fft.next_fast_len(n) for n in X.shape)
    out = dict(dx=dx, cells_per_slit=design.spec.hole_diameter / dx,
               cells_per_plate=design.spec.t / dx, grid=X.shape, cells=X.size,
               fft_grid=fft_grid, fft_cells=int(np.prod(fft_grid)), dt=dt, t_end=t_end,
               Nt=int(np.ceil(t_end / dt)))
    if ns_per_cell_step is not None:
        check_range("ns_per_cell_step", ns_per_cell_step, 0.0, lo_open=True)
        out["estimate_s"] = out["Nt"] * out["fft_cells"] * ns_per_cell_step * 1e-9
    return out
