"""Plates that move (acoustics.plates): closed forms computed here, FEM against the mass law.

Every reference is an independent route: Newton's law of a mass-spring panel
written out in the test, the flux balance of holes and panel, a finite-difference
eigenvalue of the simply supported panel, the 1-D transmission of a mass screen,
and direct single-frequency solves for the sweep.
"""

import math

import numpy as np
import pytest
from scipy import sparse
from scipy.sparse.linalg import eigsh
from skfem import FacetBasis

from acoustics import forms
from acoustics import plates as pl
from acoustics import scenes as sc
from acoustics.constants import C0, RHO0, wavelength, wavenumber
from acoustics.evaluate import solve_band, solve_point
from acoustics.fields import GaussianBeam, WithImage
from acoustics.mesh import MeshSizes, build_mesh
from acoustics.solve import HelmholtzSystem, SolverOptions, mesh_for
from acoustics.sweep import METHODS, MatrixFamily
from tests.duct import duct_scene, series_error

F = 300.0


def test_limp_and_flexural_impedance_from_newtons_law():
    """Delta p / (-i omega u) of the panel from m_s w'' + K_s w = Delta p (exp(-i omega t))."""
    m_s, omega_r, phi = 3.57, 2 * math.pi * 180.0, 0.02
    for f in (90.0, 300.0, 1200.0):
        w = 2 * math.pi * f
        u = 0.7 - 0.2j  # any normal velocity
        disp = u / (-1j * w)  # u = dw/dt = -i omega w
        dp = (-w**2 * m_s + m_s * omega_r**2) * disp  # m_s w'' + K_s w
        z_over = dp / (-1j * w * u)  # mass per area the pressure sees [kg/m^2]
        dyn = pl.PlateDynamics(m_s, omega_r, porosity=phi)
        assert dyn.plate_inertance(w) * RHO0 * (1 - phi) == pytest.approx(z_over, rel=1e-13)
        limp = pl.PlateDynamics(m_s, 0.0, porosity=phi)
        assert limp.plate_inertance(w) * RHO0 * (1 - phi) == pytest.approx(m_s, rel=1e-14)


def test_parallel_holes_and_panel_by_flux_balance():
    """<u> = phi u_hole + (1 - phi) u_panel at one Delta p gives ell_eff; the crack offset
    (plate volume in the medium) removes t from it."""
    ell_h, m_s, omega_r, phi, t = 0.413, 3.57, 2 * math.pi * 1900.0, 0.0201, 3e-3
    w = 2 * math.pi * F
    dp = 1.0
    flux_holes = dp / (-1j * w * RHO0 * ell_h)  # the unit cell's definition of ell
    u_panel = dp / (-1j * w * m_s * (1 - omega_r**2 / w**2))
    ell_eff = dp / (-1j * w * RHO0 * (flux_holes + (1 - phi) * u_panel))
    dyn = pl.PlateDynamics(m_s, omega_r, porosity=phi, crack_offset=t)
    assert pl.effective_inertance(ell_h, dyn, F) == pytest.approx(ell_eff, rel=1e-13)
    k = wavenumber(F)
    assert dyn.jump_weight(ell_h - t, k) == pytest.approx(1 / (ell_eff - t), rel=1e-12)
    assert pl.effective_inertance(ell_h, None, F) == ell_h


def test_issue_numbers_limp_acrylic():
    """3 mm acrylic: 3.57 kg/m^2, limp reactance ~7x the holes', ell 0.413 -> 0.363 m
    (the issue's 0.362 omits the panel's 1 - phi)."""
    acr = pl.plate_material("acrylic")
    m_s = acr.mass_per_area(3e-3)
    assert m_s == pytest.approx(1190 * 3e-3)
    phi = math.pi * 0.008**2 / (4 * 0.05**2)
    limp = pl.plate_dynamics("acrylic", "limp", 3e-3, 0.05, 0.05, porosity=phi)
    assert limp.plate_inertance(1.0) / 0.413 == pytest.approx(7.3, abs=0.05)
    ell = pl.effective_inertance(0.413, limp, F).real
    assert ell == pytest.approx(1 / (1 / 0.413 + RHO0 * (1 - phi) / m_s), rel=1e-12)
    assert 0.362 <= ell <= 0.364


@pytest.mark.parametrize("name", list(pl.PLATE_MATERIALS))
def test_panel_resonance_against_finite_differences(name):
    """Simply supported plate: w and Laplacian w vanish on the edges, so its modes are the
    Dirichlet Laplacian's and omega = lambda sqrt(D / m_s); lambda by 5-point finite
    differences (error O(h^2): 0.02 % at 80 x 80)."""
    mat = pl.plate_material(name)
    t, a, b, n = 3e-3, 0.05, 0.04, 80
    hx, hy = a / (n + 1), b / (n + 1)
    Dx = sparse.diags([1.0, -2.0, 1.0], [-1, 0, 1], (n, n)) / hx**2
    Dy = sparse.diags([1.0, -2.0, 1.0], [-1, 0, 1], (n, n)) / hy**2
    lap = -(sparse.kron(sparse.eye(n), Dx) + sparse.kron(Dy, sparse.eye(n)))
    lam = eigsh(lap.tocsc(), k=1, sigma=0, which="LM")[0][0]
    D = mat.E * t**3 / (12 * (1 - mat.nu**2))
    omega = lam * math.sqrt(D / (mat.density * t))
    assert pl.panel_resonance(mat, t, a, b) == pytest.approx(omega, rel=5e-4)


def _duct(dynamics, ppw=16.0):
    """A hole-free moving plate across a duct (through the PML), normal incidence."""
    lam = wavelength(F)
    o = SolverOptions(ppw=ppw, pml_wavelengths=1.0)
    scene, pml = duct_scene(F, o.pml_wavelengths, None, dynamics, name="panel")
    sm = build_mesh(scene, MeshSizes(lam / o.ppw, h_plate=lam / o.ppw), pml)
    return HelmholtzSystem(sm, o, wavenumber(F))


@pytest.mark.parametrize("m_s, f_r", [(1.19, 0.0), (1.19, 150.0), (0.3, 600.0)])
def test_duct_transmission_mass_law(m_s, f_r):
    """FEM against T = 1 / (1 - i omega m_s (1 - f_r^2/f^2) / (2 rho0 c0)), R = 1 - T (exp(-i
    omega t); continuity of u and Delta p = -i omega m u).  Tolerance 2e-3 relative to the
    scattered field: the bound of the perforated-screen test (test_solver.py), the same
    mesh, PML and jump form with another weight (measured there 2e-4)."""
    dyn = pl.PlateDynamics(m_s, 2 * math.pi * f_r)
    system = _duct(dyn)
    assert bool(system.J_dynamic) == (f_r > 0)  # a stiffness term takes the frequency path
    k = wavenumber(F)
    w = 2 * math.pi * F
    T = 1.0 / (1.0 - 1j * w * m_s * (1 - (f_r / F) ** 2) / (2 * RHO0 * C0))
    assert 0.15 < abs(T) < 0.9  # the plate matters
    sol = system.solve(k)
    assert series_error(system, sol.u[:, 0], k, T) < 2e-3


def test_small_resonance_equals_limp_and_family_is_exact():
    limp = _duct(pl.PlateDynamics(1.19))
    near = _duct(pl.PlateDynamics(1.19, omega_r=1e-3))
    k = wavenumber(F)
    A0, A1 = limp.matrix(k), near.matrix(k)
    assert abs(A0 - A1).max() <= 1e-12 * abs(A0).max()
    fam = MatrixFamily(near.matrix_terms(), near.opts)
    assert any(not isinstance(key, int) for key in fam.terms)
    for kk in (0.8 * k, k, 1.3 * k):
        A = near.matrix(kk)
        assert abs(fam.matrix(kk) - A).max() <= 1e-13 * abs(A).max()


def test_rigid_plates_bit_identical_to_holes_only_assembly():
    """dynamics=None: the matrix is K - k^2 M + J with J assembled as before (weights 1/ell)."""
    beam = GaussianBeam(0.5, 0.8)
    plates = (sc.Plate(((-0.9, 0.3), (-0.3, 0.6)), 0.4, name="a"),
              sc.Plate(((0.3, 0.6), (0.9, 0.3)), None, name="b"))
    scene = sc.Scene("rigid", (-1.5, 1.5, 0.0, 1.4), incident=beam, background=WithImage(beam),
                     ground=True, plates=plates)
    o = SolverOptions(ppw=6.0, h_plate=0.1)
    system = HelmholtzSystem(mesh_for(scene, F, o), o, wavenumber(F))
    assert system.J_dynamic == {}
    sm, io = system.sm, system.intorder
    fp, fm = sm.plate_pairs[0]
    J = sparse.csr_matrix((system.ndof,) * 2, dtype=complex)
    J = J + forms.jump_matrix(FacetBasis(sm.mesh, system.elem, facets=fp, intorder=io),
                              FacetBasis(sm.mesh, system.elem, facets=fm, intorder=io),
                              1.0 / 0.4, sm, system.beta0)
    k = wavenumber(F)
    ref = (system.K - (k * k) * system.M + J).tocsc()
    A = system.matrix(k)
    assert (A != ref).nnz == 0
    assert set(system.matrix_terms()) == {0, 2}


def _flexural_scene():
    """Ground, a rigid triangle, two perforated flexural plates (f_r 400 Hz) and a limp one."""
    tri = sc.Polygon(((-0.45, 0.0), (0.45, 0.0), (0.0, 0.3)))
    flex = pl.PlateDynamics(2.0, 2 * math.pi * 400.0, porosity=0.02, crack_offset=2e-3)
    plates = (sc.Plate(((-0.9, 0.25), (-0.35, 0.5)), 0.4, name="p1", dynamics=flex),
              sc.Plate(((0.35, 0.5), (0.9, 0.25)), 0.4, name="p2", dynamics=flex),
              sc.Plate(((-0.3, 0.6), (0.3, 0.6)), None, name="p3",
                       dynamics=pl.PlateDynamics(1.0)))
    beam = GaussianBeam(np.deg2rad(40.0), 0.8)
    return sc.Scene("flexural", (-1.6, 1.6, 0.0, 1.5), incident=beam, background=WithImage(beam),
                    ground=True, obstacles=(tri,), plates=plates,
                    observation=(-1.2, 1.2, 0.95, 1.35))


@pytest.fixture(scope="module")
def flexural_direct():
    scene = _flexural_scene()
    freqs = np.array([250.0, 300.0, 350.0])
    o = SolverOptions(ppw=7.0, h_plate=0.08)
    k_ref = wavenumber(freqs.min())
    s = np.array([solve_point(scene, f, o, 0.1, mesh_frequency=freqs.max(), k_ref=k_ref)["s"]
                  for f in freqs])
    return scene, freqs, o, s


@pytest.mark.parametrize("method", METHODS)
def test_sweep_with_flexural_plates_equals_direct_solves(flexural_direct, method):
    """Three frequencies through every sweep method against solve_point (own factorisation and
    load at each frequency) to 1e-8: exact matrices; the recycled method at rtol 1e-12."""
    scene, freqs, o, s_ref = flexural_direct
    s, st = solve_band(scene, freqs, [np.deg2rad(40.0)], o, 0.1, 0.8, method=method,
                       rtol=1e-12)
    np.testing.assert_allclose(s[:, 0], s_ref, rtol=1e-8)
    assert np.ptp(s_ref) > 1e-3  # the frequencies differ


def test_invalid_material_and_motion():
    with pytest.raises(ValueError, match="plate_material.*acrylic"):
        pl.plate_material("steel")
    with pytest.raises(ValueError, match="plate_motion.*limp"):
        pl.plate_dynamics("acrylic", "wobbly", 3e-3, 0.05, 0.05)
    assert pl.plate_dynamics("aluminium", "rigid", 3e-3, 0.05, 0.05) is None
    with pytest.raises(ValueError, match="mass"):
        pl.PlateDynamics(0.0)
    with pytest.raises(ValueError, match="resonance"):
        pl.PlateDynamics(1.0, omega_r=C0 * 2.0).plate_admittance(2.0)


def test_cloak_spec_fields_validated_and_attached():
    from acoustics.cloak import CloakSpec, SceneLayout, cloak_scene, derive_design

    with pytest.raises(ValueError, match="plate_material = 'steel'.*'paperboard'"):
        CloakSpec(plate_material="steel")
    with pytest.raises(ValueError, match="plate_motion = 'wobbly'.*'flexural'"):
        CloakSpec(plate_motion="wobbly")
    spec = CloakSpec(cell_model="formula", plate_material="aluminium", plate_motion="flexural")
    design = derive_design(spec)
    lay = SceneLayout()
    scene = cloak_scene(design, lay, "impedance")
    dyn = {p.dynamics for p in scene.plates}
    assert len(dyn) == 1
    (d,) = dyn
    assert d.mass == pytest.approx(2700 * spec.t)
    assert d.porosity == pytest.approx(spec.porosity)
    assert d.crack_offset == spec.t  # plate volume in the medium at theta = 0
    assert d.resonance_hz == pytest.approx(
        pl.panel_resonance(pl.plate_material("aluminium"), spec.t, spec.a, spec.b) / 2 / math.pi)
    assert all(p.dynamics is None for p in cloak_scene(design, lay, "rigid").plates)
    slits = cloak_scene(design, lay, "literal_slit").plates
    assert all(p.dynamics is not None and p.dynamics.porosity == 0.0 for p in slits)
    rigid = derive_design(CloakSpec(cell_model="formula"))
    assert all(p.dynamics is None for p in cloak_scene(rigid, lay, "impedance").plates)


@pytest.mark.slow
@pytest.mark.parametrize("motion", ["limp", "flexural"])
def test_cloak_dynamics_equal_the_crack_inertance_they_imply(motion):
    """The cloak through cloak_scene's plate dynamics (the limp constant weight, the flexural
    J_dynamic term) equals the rigid-path cloak with the crack inertance
    1 / (1/ell + 1/ell_plate(300 Hz)) - t given as an override (plain 1/ell weights)."""
    from acoustics.cloak import CloakSpec, SceneLayout, cloak_scene, derive_design

    spec = CloakSpec(cell_model="formula", plate_motion=motion)
    design = derive_design(spec)
    lay = SceneLayout()
    o = SolverOptions(ppw=6.0, h_plate=0.05)
    moving = solve_point(cloak_scene(design, lay, "impedance"), F, o, 0.1)["s"]
    dyn = pl.plate_dynamics("acrylic", motion, spec.t, spec.a, spec.b, spec.porosity)
    ell = pl.effective_inertance(design.plates.ell, dyn, F).real - spec.t
    rigid = derive_design(CloakSpec(cell_model="formula"))  # the same triangle and plates
    assert rigid.cmap == design.cmap
    fixed = solve_point(cloak_scene(rigid, lay, "impedance", ell=ell), F, o, 0.1)["s"]
    assert moving == pytest.approx(fixed, rel=1e-9)
