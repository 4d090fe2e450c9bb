"""Higher-order elements (P3, P4) against closed forms: the rigid-cylinder series, the
transfer-matrix transmission of a perforated screen, the ideal transformation medium.

Orders are slopes of log(error) against log(ppw) on gmsh meshes that are not nested
refinements of each other, so a slope scatters by a few tenths around the asymptotic
p + 1 (the tables in docs/acoustics_order.md: 3.6-4.6 for P3, 4.0-5.0 for P4 between
neighbouring sizes); the tolerance is p + 1 +- 0.5.  P4 is measured with a thicker,
less reflecting PML (R = 1e-10, one wavelength): at the default R = 1e-6 the layer's
own reflection leaves about 1.4e-6, which flattens the P4 curve below 1e-5.
"""

import warnings

import numpy as np
import pytest

from acoustics import scenes as sc
from acoustics.analytic import rigid_cylinder_scattered
from acoustics.constants import wavelength, wavenumber
from acoustics.mesh import MeshTri3, MeshTri4
from acoustics.metrics import l2_error
from acoustics.sampling import probe_matrix
from acoustics.solve import (
    CoarseMeshWarning,
    HelmholtzSystem,
    SolverOptions,
    estimate_mesh,
    mesh_for,
    options_for_accuracy,
)
from tests.duct import duct_scene, series_error

F = 300.0
A = 0.5  # k a = 2.75
LOW_R = dict(pml_reflection=1e-10, pml_wavelengths=1.0)


def _solve(**opts):
    k = wavenumber(F)
    o = SolverOptions(**opts)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CoarseMeshWarning)
        system = HelmholtzSystem(mesh_for(sc.rigid_cylinder(A), F, o), o, k)
    sol = system.solve(k)
    err = l2_error(system, sol.u[:, 0], lambda x, y: rigid_cylinder_scattered(x, y, k, A))
    return err, system, sol


def _slope(order, ppws, **kw):
    errs = [_solve(ppw=p, order=order, **kw)[0] for p in ppws]
    return -np.polyfit(np.log(ppws), np.log(errs), 1)[0], errs


@pytest.mark.parametrize("order,ppws,kw", [
    (3, (5.0, 8.0), {}),        # measured 4.02
    (4, (5.0, 8.0), LOW_R),     # measured 4.57
])
def test_p3_p4_convergence_order(order, ppws, kw):
    rate, errs = _slope(order, ppws, **kw)
    assert abs(rate - (order + 1)) < 0.5, f"P{order}: order {rate:.2f}, errors {errs}"


@pytest.mark.slow
@pytest.mark.parametrize("order,ppws,kw", [
    (3, (5.0, 6.0, 8.0, 12.0, 16.0), {}),
    (4, (5.0, 6.0, 8.0, 10.0, 14.0), LOW_R),
])
def test_p3_p4_convergence_order_fine(order, ppws, kw):
    rate, errs = _slope(order, ppws, **kw)
    assert abs(rate - (order + 1)) < 0.5, f"P{order}: order {rate:.2f}, errors {errs}"


def test_isoparametric_geometry_beats_quadratic_for_p4():
    """P4 on a quadratic (MeshTri2) boundary vs the quartic one: the geometry error shows."""
    e2, _, _ = _solve(ppw=6.0, order=4, geometry_order=2)
    e4, s4, _ = _solve(ppw=6.0, order=4)
    assert isinstance(s4.sm.mesh, MeshTri4) and s4.sm.geometry_order == 4
    assert e4 < 0.75 * e2, (e2, e4)  # measured 8.2e-5 vs 4.6e-5


def test_p3_space_is_conforming_and_mesh_sorted():
    """scikit-fem orders edge DOFs by vertex index: P3/P4 meshes must have sorted triangles."""
    _, s, _ = _solve(ppw=5.0, order=3)
    t = s.sm.mesh.t
    assert isinstance(s.sm.mesh, MeshTri3)
    assert np.all(np.diff(t, axis=0) > 0)


def test_probes_match_the_series_at_p4():
    err, system, sol = _solve(ppw=5.0, order=4)
    k = wavenumber(F)
    r = np.linspace(0.52, 1.2, 40)
    th = np.linspace(0.0, 2 * np.pi, 40)
    x, y = r * np.cos(th), r * np.sin(th)
    P, valid = probe_matrix(system, x, y)
    assert valid.all()
    ex = rigid_cylinder_scattered(x, y, k, A)
    pointwise = np.abs(P @ sol.u[:, 0] - ex).max() / np.abs(ex).max()
    assert err < 2e-4 and pointwise < 1e-3  # L2 1.1e-4: points within a few times that


@pytest.mark.parametrize("order", [3, 4])
def test_pml_beats_first_order_abc_at_high_order(order):
    e_pml, _, _ = _solve(ppw=5.0, order=order)
    e_abc, _, _ = _solve(ppw=5.0, order=order, boundary="abc")
    assert e_abc > 0.02 and e_abc > 10 * e_pml


@pytest.mark.parametrize("order,ell", [(3, 0.4), (4, 0.05)])
def test_transfer_impedance_screen_at_high_order(order, ell):
    """Plate with a jump through the PML: T = 1 / (1 - i k ell / 2) (series mass)."""
    k = wavenumber(F)
    lam = wavelength(F)
    o = SolverOptions(ppw=5.0, order=order, pml_wavelengths=1.0, h_plate=lam / 5)
    scene, _ = duct_scene(F, o.pml_wavelengths, ell)
    system = HelmholtzSystem(mesh_for(scene, F, o), o, k)
    J = system.J
    assert abs(J - J.T).max() < 1e-12 * abs(J).max()
    sol = system.solve(k)
    T = 1.0 / (1.0 - 0.5j * k * ell)
    assert series_error(system, sol.u[:, 0], k, T) < 2e-3  # P2 ppw 16 gives 2e-4


@pytest.mark.slow
@pytest.mark.parametrize("order,ppw", [(3, 5.0), (4, 4.0)])
def test_ideal_medium_cancels_the_scattering_at_high_order(order, ppw):
    from acoustics.cloak import SceneLayout, cloak_scene, derive_design, object_scene
    from acoustics.metrics import cloak_metric, observation_points

    design, lay = derive_design(), SceneLayout()
    k = wavenumber(F)
    out = []
    for scene in (object_scene(design, lay), cloak_scene(design, lay, "ideal")):
        o = SolverOptions(ppw=ppw, order=order, h_plate=0.025)
        system = HelmholtzSystem(mesh_for(scene, F, o), o, k)
        sol = system.solve(k)
        x, y = observation_points(scene.observation, 0.05)
        P, valid = probe_matrix(system, x, y)
        assert valid.all()
        out.append(cloak_metric(P @ sol.u[:, 0],
                                scene.background(x, y, k) - scene.incident(x, y, k)))
    s_obj, s_ideal = out
    assert s_obj > 1.0 and s_ideal < 0.01 * s_obj


@pytest.mark.parametrize("rtol", [1e-3, 1e-4])
def test_auto_order_reaches_the_requested_accuracy(rtol):
    o = SolverOptions(order="auto", rtol=rtol)
    assert o.order in (3, 4) and o.ppw < 10
    err, _, _ = _solve(order="auto", rtol=rtol)
    assert err <= rtol, (o.order, o.ppw, err)


def test_default_is_unchanged_and_bad_input():
    o = SolverOptions()
    assert (o.order, o.ppw, o.rtol) == (2, 10.0, None)
    assert options_for_accuracy(1e-2, order=2) == dict(order=2, ppw=6.0)
    with pytest.raises(ValueError, match="order"):
        SolverOptions(order=5)
    with pytest.raises(ValueError, match="rtol"):
        SolverOptions(order="auto")
    with pytest.raises(ValueError, match="rtol"):
        SolverOptions(rtol=1e-3, ppw=12.0)
    with pytest.raises(ValueError, match="rtol"):
        SolverOptions(rtol=0.0)
    with pytest.raises(ValueError, match="geometry_order"):
        SolverOptions(order=3, geometry_order=7)
    with pytest.raises(ValueError, match="rel_error"):
        options_for_accuracy(1e-9)


@pytest.mark.parametrize("order", [3, 4])
def test_mesh_estimate_per_order(order):
    """DOF estimate p^2 per vertex within 40 % of the mesh built; LU memory below the guard's."""
    _, system, sol = _solve(ppw=6.0, order=order)
    scene = sc.rigid_cylinder(A)
    lam = wavelength(F)
    dof, memory = estimate_mesh(scene, lam / 6.0, 0.5 * lam, order)
    assert 0.6 < system.ndof / dof < 1.4
    assert sol.stats["lu_memory_bytes"] < memory
