"""Assemble once, solve per frequency: the scattered-field Helmholtz FEM (stage four).

:class:`HelmholtzSystem` builds the basis on a :class:`~acoustics.mesh.SceneMesh`
and assembles the frequency-independent matrices (stiffness ``K`` with the
media and PML tensors, mass ``M``, plate jumps ``J``, outer boundary mass
``B``) once; :meth:`HelmholtzSystem.solve` then factorises
``K - k^2 M + J (- i k B)`` and solves for any number of right-hand sides
(incidence angles) at one frequency.  :func:`solve_frequency` is the one-call
entry point: mesh, assemble, solve and sample on a regular grid.

Sparse direct solver: SuperLU (``scipy.sparse.linalg.splu``) with the column
ordering ``permc_spec`` (default ``"MMD_AT_PLUS_A"``: minimum degree on
``A^T + A``, the right ordering for a structurally symmetric FEM matrix) in
``SymmetricMode`` with diagonal threshold pivoting.  SuperLU's default
(partial pivoting) picks off-diagonal pivots on these indefinite complex
symmetric matrices and the fill explodes; the benchmark
``benchmarks/bench_acoustics.py`` compares the settings.
"""

from __future__ import annotations

import contextvars
import math
import time
import warnings
from dataclasses import dataclass, field

import numpy as np
import xarray as xr
from numpy.typing import NDArray
from scipy import sparse
from scipy.sparse.linalg import splu

from origami_core.threads import single_threaded_blas
from origami_core.validation import check_range

from . import forms
from .constants import C0, TIME_CONVENTION, wavelength, wavenumber
from .fields import sample_fields
from .mesh import GEOMETRY_ORDERS, MeshSizes, SceneMesh, build_mesh
from .plates import JumpCoefficient
from .sampling import probe_matrix
from .scenes import Scene

__all__ = ["SolverOptions", "HelmholtzSystem", "Solution", "solve_frequency", "mesh_for",
           "estimate_mesh", "limit_meshes", "MeshTooLargeError", "MAX_DOF",
           "CoarseMeshWarning", "ORDERS", "options_for_accuracy", "min_ppw"]

CArray = NDArray[np.complex128]
#: Element degrees of :class:`SolverOptions` (P1..P4).
ORDERS = (1, 2, 3, 4)


class CoarseMeshWarning(UserWarning):
    """The mesh resolves fewer than ~6 points per wavelength somewhere."""


@dataclass(frozen=True)
class SolverOptions:
    """Discretisation and solver settings (all keyword options of :func:`solve_frequency`).

    ppw : mesh points (vertices) per wavelength in air, ``lambda / h``.
    h : element size in air [m]; overrides ``ppw``.
    order : element degree 1..4 (P1..P4, scikit-fem ``ElementTriP1`` .. ``ElementTriP4``),
        or ``"auto"``: the order and ``ppw`` that reach ``rtol`` fastest by the
        measured error model (:func:`options_for_accuracy`, docs/acoustics_order.md).
    rtol : requested relative L2 error of the scattered field; with an integer
        ``order`` it picks ``ppw`` for that order, with ``"auto"`` also the order
        (then ``ppw`` must be left at its default).  ``None``: use ``ppw``.
    curved : isoparametric geometry on curved obstacle boundaries (degree
        ``geometry_order``).
    geometry_order : degree of the element map on curved boundaries, 1..4 (default:
        ``order``, i.e. isoparametric; 2 with P3/P4 is the subparametric comparison).
    boundary : ``"pml"`` or ``"abc"`` (first-order absorbing, ``du/dn = i k u``).
    pml_wavelengths : PML thickness in wavelengths (at the reference frequency).
    pml_reflection : design reflection ``R`` of the layer at normal incidence,
        ``beta0 = 3 ln(1/R) / (2 k L)``.
    h_plate : element size along plates [m] (default: ``min(h, plate spacing / 2)``
        set by the scene builder; here ``None`` means ``h / 4``).
    h_obstacle : element size on obstacles [m] (default ``h``).
    media_ppw_factor : media get ``h / slowness``: the same points per local wavelength.
    permc_spec : SuperLU column ordering.
    symmetric_mode, diag_pivot_thresh : SuperLU's ``SymmetricMode`` and threshold
        pivoting (prefer the diagonal unless it is below ``thresh`` times the
        column maximum).  Without them the MMD_AT_PLUS_A ordering is destroyed
        by off-diagonal pivots on these indefinite systems: 60 s instead of
        0.1 s for 19k DOF (benchmarks/results/acoustics.md).
    grid_step : spacing of the output grid [m] (default ``lambda / 10``).
    """

    ppw: float = 10.0
    h: float | None = None
    order: int | str = 2
    rtol: float | None = None
    curved: bool = True
    geometry_order: int | None = None
    boundary: str = "pml"
    pml_wavelengths: float = 0.5
    pml_reflection: float = 1e-6
    h_plate: float | None = None
    h_obstacle: float | None = None
    permc_spec: str = "MMD_AT_PLUS_A"
    symmetric_mode: bool = True
    diag_pivot_thresh: float = 0.1
    grid_step: float | None = None
    intorder: int | None = None

    def __post_init__(self) -> None:
        check_range("ppw", self.ppw, 0.0, lo_open=True)
        if self.order not in ORDERS and self.order != "auto":
            raise ValueError(f"order = {self.order!r} is not one of {ORDERS} or 'auto'")
        if self.geometry_order is not None and self.geometry_order not in GEOMETRY_ORDERS:
            raise ValueError(f"geometry_order = {self.geometry_order!r} is not one of "
                             f"{GEOMETRY_ORDERS}")
        if self.order == "auto" and self.rtol is None:
            raise ValueError("order = 'auto' needs rtol (the requested relative error)")
        if self.rtol is not None:
            check_range("rtol", self.rtol, MIN_RTOL, 0.5)
            choice = options_for_accuracy(self.rtol, None if self.order == "auto"
                                          else self.order)
            # (the chosen ppw itself is accepted: dataclasses.replace re-runs this)
            if self.ppw not in (SolverOptions.ppw, choice["ppw"]) or self.h is not None:
                raise ValueError(f"rtol = {self.rtol!r} chooses ppw: do not also pass ppw "
                                 f"= {self.ppw!r} or h = {self.h!r}")
            object.__setattr__(self, "order", choice["order"])
            object.__setattr__(self, "ppw", choice["ppw"])
        if self.boundary not in ("pml", "abc"):
            raise ValueError(f"boundary = {self.boundary!r} is not one of 'pml', 'abc'")
        check_range("pml_wavelengths", self.pml_wavelengths, 0.0, lo_open=True)
        check_range("diag_pivot_thresh", self.diag_pivot_thresh, 0.0, 1.0)
        check_range("pml_reflection", self.pml_reflection, 0.0, 1.0, lo_open=True, hi_open=True)
        for name in ("h", "h_plate", "h_obstacle", "grid_step"):
            if getattr(self, name) is not None:
                check_range(name, getattr(self, name), 0.0, lo_open=True, unit="m")
        if self.permc_spec not in ("MMD_AT_PLUS_A", "MMD_ATA", "COLAMD", "NATURAL"):
            raise ValueError(f"permc_spec = {self.permc_spec!r} is not one of "
                             "'MMD_AT_PLUS_A', 'MMD_ATA', 'COLAMD', 'NATURAL'")


def element(order: int):
    """The scikit-fem Lagrange triangle of degree ``order`` (1..4)."""
    from skfem import ElementTriP1, ElementTriP2, ElementTriP3, ElementTriP4

    if order not in ORDERS:
        raise ValueError(f"order = {order!r} is not one of {ORDERS}")
    return (ElementTriP1, ElementTriP2, ElementTriP3, ElementTriP4)[order - 1]()


def min_ppw(order: int) -> float:
    """Fewest mesh points per wavelength before :class:`CoarseMeshWarning`: 6 for P1/P2
    (as before), otherwise 12 nodes per wavelength (``12 / order``: 4 for P3, 3 for P4)."""
    return 6.0 if order <= 2 else 12.0 / order


#: Error model of the rigid cylinder (k a = 2.75, box 2.5 m = 4.4 wavelengths at 300 Hz,
#: PML lambda/2 with R = 1e-6, isoparametric geometry): relative L2 error of the scattered
#: field ``err <= C ppw^-rate`` per element degree, ``C`` the largest ``err ppw^rate`` of the
#: measured table (docs/acoustics_order.md: P1 ppw 20-28, P2 10-20, P3 5-16, P4 4-10; P4 with
#: the rate 4.5 it shows there), and the wall time per DOF of one solve (mesh to solution,
#: benchmarks/results/acoustics-order.md at load 2-4; P1 and P2 pay more per DOF for gmsh's
#: vertices) that ranks the degrees.
ERROR_MODEL: dict[int, dict[str, float]] = {
    1: dict(C=6.5, rate=2.0, s_per_dof=1.1e-4),
    2: dict(C=1.35, rate=3.0, s_per_dof=5.0e-5),
    3: dict(C=0.70, rate=4.0, s_per_dof=2.0e-5),
    4: dict(C=0.21, rate=4.5, s_per_dof=2.3e-5),
}
#: Smallest error the model is asked for: the PML's own reflection (R = 1e-6) leaves about
#: 1.4e-6 whatever the mesh (measured: R = 1e-3 gives 1.4e-3).
MIN_RTOL = 1e-5


def options_for_accuracy(rel_error: float, order: int | None = None) -> dict:
    """``{"order", "ppw"}`` expected to reach the relative L2 error ``rel_error`` fastest.

    From :data:`ERROR_MODEL` (measured on the rigid cylinder at k a = 2.75): for each
    degree the smallest ppw with ``C_p ppw^-rate_p <= rel_error`` (not below the
    degree's :func:`min_ppw`), then the degree with the fewest predicted seconds
    (DOF ~ p^2 ppw^2); ``order`` fixes the degree.  The model is for a scene of a
    few wavelengths: the pollution error grows with the size in wavelengths, so a
    far larger scene should be checked by refinement.
    """
    check_range("rel_error", rel_error, MIN_RTOL, 0.5)
    orders = ORDERS if order is None else (order,)
    if order is not None and order not in ORDERS:
        raise ValueError(f"order = {order!r} is not one of {ORDERS}")
    best = None
    for p in orders:
        mdl = ERROR_MODEL[p]
        ppw = max(min_ppw(p), (mdl["C"] / rel_error) ** (1.0 / mdl["rate"]))
        ppw = math.ceil(ppw * 4.0) / 4.0  # quarter steps: reproducible meshes
        cost = mdl["s_per_dof"] * (p * ppw) ** 2
        if best is None or cost < best[0]:
            best = (cost, dict(order=p, ppw=float(ppw)))
    return best[1]


def _check_frequency(frequency: float) -> None:
    check_range("frequency", frequency, 0.0, np.inf, lo_open=True, hi_open=True, unit="Hz")


#: Largest mesh built unless allowed (``--yes``): DOF and the LU's memory [bytes].
MAX_DOF = 2_000_000
MAX_MEMORY_BYTES = 4e9
#: matrix + SuperLU factors per DOF [bytes] by element degree; P2: 1,900-2,200 B measured
#: at 20-45k DOF; P3 / P4: see docs/acoustics_order.md (rows couple more DOFs)
_BYTES_PER_DOF = {1: 2500.0, 2: 2500.0, 3: 3000.0, 4: 3500.0}
_LIMIT_MESHES: contextvars.ContextVar[bool] = contextvars.ContextVar("limit_meshes",
                                                                      default=True)


def limit_meshes(on: bool) -> None:
    """Turn the mesh-size guard of :func:`estimate_mesh` on or off for this context
    (a pipeline calls it with ``not ctx.yes``)."""
    _LIMIT_MESHES.set(bool(on))


def estimate_mesh(scene: Scene, h: float, pml: float, order: int = 2) -> tuple[float, float]:
    """Estimated (DOF, memory [bytes]) of the mesh of ``scene`` with air element size ``h``
    [m] and a PML of ``pml`` [m]; raises :class:`MeshTooLargeError` above
    :data:`MAX_DOF` or :data:`MAX_MEMORY_BYTES` while the guard is on (the default).

    The count is the padded box's area over the area of an equilateral triangle of
    side ``h`` (half as many vertices).  A triangulation has about three edges and two
    triangles per vertex, so P``p`` has ``1 + 3 (p - 1) + (p - 1)(p - 2) = p^2`` DOF
    per vertex (P2: 4, P3: 9, P4: 16); it is known before gmsh is called.
    """
    if order not in ORDERS:
        raise ValueError(f"order = {order!r} is not one of {ORDERS}")
    x0, x1, y0, y1 = scene.box
    area = (x1 - x0 + 2 * pml) * (y1 - y0 + 2 * pml)
    vertices = area / (np.sqrt(3.0) / 4.0 * h * h) / 2.0
    dof = float(vertices * order * order)
    memory = dof * _BYTES_PER_DOF[order]
    if _LIMIT_MESHES.get() and (not np.isfinite(dof) or dof > MAX_DOF
                                or memory > MAX_MEMORY_BYTES):
        raise MeshTooLargeError(
            f"scene {scene.name}: the mesh would have about {dof:.3g} DOF and need about "
            f"{memory / 1e9:.3g} GB (h = {h:.3g} m over a {x1 - x0:.3g} m x {y1 - y0:.3g} m box); "
            f"the limit is {MAX_DOF:.3g} DOF / {MAX_MEMORY_BYTES / 1e9:.3g} GB: lower the "
            "frequency or ppw, or pass --yes")
    return dof, memory


class MeshTooLargeError(ValueError):
    """The estimated mesh exceeds the size guard (one line for the CLI, exit 2)."""


def mesh_for(scene: Scene, frequency: float, opts: SolverOptions) -> SceneMesh:
    """Mesh ``scene`` for ``frequency`` [Hz] (the highest frequency of a sweep).

    Warns (:class:`CoarseMeshWarning`, with the number) below 6 points per
    wavelength in air or in any medium; warns when the PML is thinner than a
    quarter wavelength.
    """
    _check_frequency(frequency)
    lam = wavelength(frequency)
    h = opts.h if opts.h is not None else lam / opts.ppw
    ppw_air = lam / h
    need = min_ppw(opts.order)
    if ppw_air < need:
        warnings.warn(f"mesh too coarse for {frequency:g} Hz: {ppw_air:.2f} points per "
                      f"wavelength in air (h = {h:.4g} m, order {opts.order}); need >= "
                      f"{need:g}", CoarseMeshWarning, stacklevel=3)
    h_media = tuple(h / max(m.slowness, 1.0) for m in scene.media)
    h_plate = opts.h_plate if opts.h_plate is not None else h / 4
    if scene.plates:
        # along the plates the field varies on the scale of the plate spacing
        ppw_plate = lam / h_plate
        if ppw_plate < need:
            warnings.warn(f"h_plate = {h_plate:.4g} m gives {ppw_plate:.2f} points per "
                          f"wavelength along the plates; need >= {need:g}", CoarseMeshWarning,
                          stacklevel=3)
    pml = opts.pml_wavelengths * lam
    if opts.boundary == "pml" and opts.pml_wavelengths < 0.25:
        warnings.warn(f"pml_wavelengths = {opts.pml_wavelengths:g}: a PML thinner than a "
                      "quarter wavelength reflects; use >= 0.25", UserWarning, stacklevel=3)
    sizes = MeshSizes(h=h, h_media=h_media, h_plate=h_plate,
                      h_obstacle=opts.h_obstacle if opts.h_obstacle is not None else h)
    estimate_mesh(scene, h, pml if opts.boundary == "pml" else 0.0, opts.order)
    return build_mesh(scene, sizes, pml if opts.boundary == "pml" else 0.0,
                      curved=opts.curved, order=opts.order, geometry_order=opts.geometry_order)


@dataclass
class Solution:
    """FEM solution(s) at one frequency: ``u`` (ndof, n_rhs) and solver statistics."""

    system: HelmholtzSystem
    k: float
    u: CArray
    residual: NDArray[np.float64]
    factor_time: float
    solve_time: float
    rhs_time: float
    stats: dict = field(default_factory=dict)


class HelmholtzSystem:
    """Frequency-independent matrices of one meshed scene (assembled once).

    ``k_ref`` [rad/m] sets the PML strength ``beta0`` (use the lowest
    wavenumber of a sweep: the absorption then only grows with frequency).
    """

    def __init__(self, sm: SceneMesh, opts: SolverOptions, k_ref: float):
        from skfem import Basis, FacetBasis

        t0 = time.perf_counter()
        self.sm, self.opts, self.k_ref = sm, opts, k_ref
        self.elem = element(opts.order)
        io = opts.intorder or (2 * opts.order + 1)
        self.intorder = io
        mesh = sm.mesh
        self.basis = Basis(mesh, self.elem, intorder=io)
        L = sm.pml_thickness
        self.beta0 = (3.0 * math.log(1.0 / opts.pml_reflection) / (2.0 * k_ref * L)
                      if L > 0 else 0.0)
        xq = np.asarray(self.basis.global_coordinates())
        c = forms.coefficients(sm, xq, self.beta0)
        self.K, self.M = forms.assemble_stiffness_mass(self.basis, **c)
        n = self.basis.N
        self.J = sparse.csr_matrix((n, n), dtype=complex)
        # plates with a panel resonance: unit jump matrices, one per distinct coefficient g(k)
        self.J_dynamic: dict[JumpCoefficient, sparse.csr_matrix] = {}
        for (fp, fm), plate in zip(sm.plate_pairs, sm.scene.plates, strict=True):
            if not plate.coupled:
                continue
            bp = FacetBasis(mesh, self.elem, facets=fp, intorder=io)
            bm = FacetBasis(mesh, self.elem, facets=fm, intorder=io)
            dyn = plate.dynamics
            if dyn is None:  # holes only: today's frequency-independent coupling
                self.J = self.J + forms.jump_matrix(bp, bm, 1.0 / plate.ell, sm, self.beta0)
            elif not dyn.frequency_dependent:  # limp: constant weight (k drops out)
                self.J = self.J + forms.jump_matrix(bp, bm, plate.jump_weight(1.0), sm,
                                                    self.beta0)
            else:
                key = JumpCoefficient(plate.ell, dyn)
                Ju = forms.jump_matrix(bp, bm, 1.0, sm, self.beta0)
                self.J_dynamic[key] = self.J_dynamic[key] + Ju if key in self.J_dynamic else Ju
        self.B = None
        if opts.boundary == "abc":
            ob = FacetBasis(mesh, self.elem, facets=sm.outer_facets, intorder=io)
            ones = np.ones(np.asarray(ob.global_coordinates()).shape[1:])
            self.B = forms.mass.assemble(ob, m=ones)
        # right-hand-side bases: only where the background has a source
        self.rigid_basis = (FacetBasis(mesh, self.elem, facets=sm.rigid_facets, intorder=io + 1)
                            if sm.rigid_facets.size else None)
        if self.rigid_basis is not None:
            xq = np.asarray(self.rigid_basis.global_coordinates())
            scale = max(1e-12, float(np.abs(xq).max()))
            key = np.round(xq.reshape(2, -1).T / (1e-9 * scale)).astype(np.int64)
            _, first, inv = np.unique(key, axis=0, return_index=True, return_inverse=True)
            self.rigid_points = xq.reshape(2, -1)[:, first]
            self.rigid_inverse = inv.reshape(xq.shape[1:])
            sx, sy = forms.stretches(sm, xq, self.beta0)
            self.rigid_tensor = dict(dx=sy / sx, dy=sx / sy)
            # the rigid load as a sparse map from the background gradient at those points
            self.rigid_operator = forms.rigid_rhs_operator(
                self.rigid_basis, self.rigid_inverse, self.rigid_points.shape[1],
                self.rigid_tensor["dx"], self.rigid_tensor["dy"])
        med = np.flatnonzero(sm.region >= 0)
        self.media_dofs = np.zeros(0, np.int64)
        self.K_media = self.M_media = None
        if med.size:  # frequency-independent medium contrasts (R - I) and (m - 1)
            mb = Basis(mesh, self.elem, elements=med, intorder=io)
            xm = np.asarray(mb.global_coordinates())
            cm = forms.coefficients(sm, xm, self.beta0, elements=med)
            cm = dict(a11=cm["a11"] - 1.0, a12=cm["a12"], a22=cm["a22"] - 1.0, m=cm["m"] - 1.0)
            self.K_media, self.M_media = forms.assemble_stiffness_mass(mb, **cm)
            self.media_dofs = np.unique(mb.element_dofs)
            # only the media columns act on the background: (ndof, n_media) blocks
            self._K_media_cols = self.K_media.tocsc()[:, self.media_dofs].tocsr()
            self._M_media_cols = self.M_media.tocsc()[:, self.media_dofs].tocsr()
        self.assembly_time = time.perf_counter() - t0

    @property
    def ndof(self) -> int:
        return int(self.basis.N)

    def matrix_terms(self) -> dict[int | JumpCoefficient, sparse.csr_matrix]:
        """``A(k) = sum_key g_key(k) C_key``: the frequency-independent matrices ``{key: C}``.

        Integer keys ``p`` have ``g = k^p``: ``C_0 = K + J`` (media, PML tensors and
        the plate jumps of holes and limp plates: the PML stretch does not depend on
        the frequency), ``C_2 = -M`` and, with the absorbing boundary, ``C_1 = -i B``.
        A :class:`~acoustics.plates.JumpCoefficient` key (plates with a panel
        resonance) has ``g = key(k)`` and the unit jump matrix of its plates
        (:func:`acoustics.plates.term_coefficient` evaluates any key).
        """
        terms: dict[int | JumpCoefficient, sparse.csr_matrix] = {
            0: (self.K + self.J).tocsr(), 2: (-self.M).tocsr()}
        if self.B is not None:
            terms[1] = (-1j * self.B).tocsr()
        terms.update(self.J_dynamic)
        return terms

    def matrix(self, k: float) -> sparse.csc_matrix:
        A = self.K - (k * k) * self.M + self.J
        if self.B is not None:
            A = A - 1j * k * self.B
        for g, Jd in self.J_dynamic.items():  # plates with a panel resonance
            A = A + g(k) * Jd
        return A.tocsc()

    @property
    def media_points(self) -> NDArray[np.float64]:
        """(2, n) coordinates of the nodes where the media term samples the background [m]."""
        return self.basis.doflocs[:, self.media_dofs]

    def rhs_from_samples(self, k: float, gx: CArray | None, gy: CArray | None,
                         p_media: CArray | None, n: int) -> CArray:
        """Load vectors (ndof, n) from sampled backgrounds at wavenumber ``k`` [rad/m].

        ``gx, gy`` (n_rigid_points, n): background gradient at :attr:`rigid_points`;
        ``p_media`` (n_media, n): background at :attr:`media_points`.  Sparse
        products only (the forms were turned into operators at assembly); ``n``
        backgrounds.
        """
        b = np.zeros((self.ndof, n), complex)
        if self.rigid_basis is not None:
            Sx, Sy = self.rigid_operator
            b += Sx @ gx + Sy @ gy
        if self.media_dofs.size:
            # the background interpolated at the P1/P2 nodes of the media
            # (exact at the nodes, O(h^(p+1)) between them)
            b -= self._K_media_cols @ p_media - (k * k) * (self._M_media_cols @ p_media)
        return b

    def sample_backgrounds(self, ks, backgrounds: list, pmap=None
                           ) -> tuple[CArray | None, CArray | None, CArray | None]:
        """Background samples for :meth:`rhs_from_samples` at every wavenumber of ``ks``.

        Returns ``gx, gy`` (n_k, n_rigid_points, n) and ``p_media`` (n_k, n_media, n)
        (None where the scene has no rigid facets / no media), vectorised over
        points, plane waves, backgrounds and wavenumbers by
        :func:`acoustics.fields.sample_fields`.  ``pmap(f, blocks)``: optional
        parallel map (e.g. a thread pool's) over two blocks of points.
        """
        pmap = pmap or (lambda f, xs: [f(x) for x in xs])
        gx = gy = pm = None

        def blocks(pts, gradient):
            cuts = np.array_split(np.arange(pts.shape[1]), 2)
            out = pmap(lambda c: sample_fields(pts[0, c], pts[1, c], ks, backgrounds,
                                               gradient=gradient), cuts)
            return [None if o[0] is None else np.concatenate(o, axis=1)
                    for o in zip(*out, strict=True)]

        if self.rigid_basis is not None:
            _, gx, gy = blocks(self.rigid_points, True)
        if self.media_dofs.size:
            pm = blocks(self.media_points, False)[0]
        return gx, gy, pm

    def rhs(self, k: float, backgrounds: list) -> CArray:
        """Right-hand sides (ndof, n) for a list of background fields at wavenumber k."""
        gx, gy, pm = self.sample_backgrounds([k], backgrounds)
        return self.rhs_from_samples(k, None if gx is None else gx[0],
                                     None if gy is None else gy[0],
                                     None if pm is None else pm[0], len(backgrounds))

    def solve(self, k: float, backgrounds: list | None = None) -> Solution:
        """Factorise at wavenumber ``k`` and solve for each background (default: the scene's)."""
        backgrounds = backgrounds or [self.sm.scene.background]
        t0 = time.perf_counter()
        b = self.rhs(k, backgrounds)
        t1 = time.perf_counter()
        A = self.matrix(k)
        o = self.opts
        with single_threaded_blas():
            lu = splu(A, permc_spec=o.permc_spec, diag_pivot_thresh=o.diag_pivot_thresh,
                      options=dict(SymmetricMode=o.symmetric_mode))
            t2 = time.perf_counter()
            u = lu.solve(b) if np.any(b) else np.zeros_like(b)
        t3 = time.perf_counter()
        if not np.all(np.isfinite(u)):
            raise FloatingPointError("the FEM solution has non-finite values (singular system?)")
        bn = np.linalg.norm(b, axis=0)
        res = np.linalg.norm(A @ u - b, axis=0) / np.where(bn > 0, bn, 1.0)
        if np.any(res > 1e-6):
            warnings.warn(f"large relative residual {res.max():.2e} of the direct solve",
                          RuntimeWarning, stacklevel=2)
        # lu.nnz: SuperLU's stored entries (lu.L / lu.U would copy the factors: 0.09 s and
        # 90 MB at 30k DOF); 16-byte values and 4-byte indices
        stats = dict(nnz_LU=int(lu.nnz), lu_memory_bytes=int((lu.nnz + A.nnz) * 20))
        return Solution(self, k, u, res, t2 - t1, t3 - t2, t1 - t0, stats)


def solve_frequency(scene: Scene, frequency: float, **options) -> xr.Dataset:
    """Solve ``scene`` at ``frequency`` [Hz] and sample the fields on a regular grid.

    Returns a Dataset with complex ``p_total``, ``p_incident``, ``p_scattered``
    (``= p_total - p_incident``), ``p_background`` (incident plus its image in a
    rigid ground, if any) and ``p_relative`` (``= p_total - p_background``, the
    FEM unknown) on coordinates ``x``, ``y`` [m] covering the physical box; NaN
    only inside obstacles.  Attrs: solver, DOF count, wall times, residual,
    time convention.  Keyword options: see :class:`SolverOptions`.
    """
    _check_frequency(frequency)
    t0 = time.perf_counter()
    opts = SolverOptions(**options)
    sm = mesh_for(scene, frequency, opts)
    k = wavenumber(frequency)
    system = HelmholtzSystem(sm, opts, k)
    sol = system.solve(k)
    step = opts.grid_step or wavelength(frequency) / 10.0
    ds = sample_grid(sol, step)
    ds.attrs.update(solution_attrs(sol, frequency))
    ds.attrs["wall_time_s"] = time.perf_counter() - t0
    return ds


def solution_attrs(sol: Solution, frequency: float) -> dict:
    """Solver statistics for Dataset attrs."""
    s = sol.system
    return dict(
        solver=f"scikit-fem P{s.opts.order} Helmholtz, scattered field, SuperLU "
        f"(permc_spec={s.opts.permc_spec}, SymmetricMode={s.opts.symmetric_mode})",
        boundary=s.opts.boundary, curved=int(s.sm.curved), order=s.opts.order,
        geometry_order=int(s.sm.geometry_order),
        n_dof=s.ndof, n_elements=s.sm.n_elements, frequency_hz=float(frequency),
        wavenumber=float(sol.k), c0=C0, time_convention=TIME_CONVENTION,
        pml_thickness_m=float(s.sm.pml_thickness), pml_beta0=float(s.beta0),
        mesh_time_s=float(s.sm.wall_time), assembly_time_s=float(s.assembly_time),
        factor_time_s=float(sol.factor_time), solve_time_s=float(sol.solve_time),
        residual=float(np.max(sol.residual)), iterations=1, **sol.stats)


def sample_grid(sol: Solution, step: float, column: int = 0) -> xr.Dataset:
    """Fields of one solution column on a regular grid over the physical box."""
    sm = sol.system.sm
    x0, x1, y0, y1 = sm.scene.box
    nx = int(round((x1 - x0) / step)) + 1
    ny = int(round((y1 - y0) / step)) + 1
    xs = np.linspace(x0, x1, nx)
    ys = np.linspace(y0, y1, ny)
    X, Y = np.meshgrid(xs, ys)
    P, valid = probe_matrix(sol.system, X.ravel(), Y.ravel())
    u = np.full(X.size, np.nan + 1j * np.nan)
    u[valid] = P @ sol.u[:, column]
    scene = sm.scene
    pinc = np.full(X.size, np.nan + 1j * np.nan)
    pbg = np.full(X.size, np.nan + 1j * np.nan)
    pinc[valid] = scene.incident(X.ravel()[valid], Y.ravel()[valid], sol.k)
    pbg[valid] = scene.background(X.ravel()[valid], Y.ravel()[valid], sol.k)
    shape = X.shape
    tot = pbg + u

    def var(a, name):
        return (("y", "x"), a.reshape(shape), dict(units="Pa", long_name=name))

    ds = xr.Dataset(
        dict(p_total=var(tot, "total pressure (unit incident amplitude)"),
             p_incident=var(pinc, "incident pressure"),
             p_scattered=var(tot - pinc, "p_total - p_incident"),
             p_background=var(pbg, "background: incident plus image in the rigid ground"),
             p_relative=var(u, "p_total - p_background (FEM unknown)")),
        coords=dict(x=("x", xs, dict(units="m")), y=("y", ys, dict(units="m"))))
    return ds
