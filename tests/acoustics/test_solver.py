"""FEM solver against closed forms: rigid cylinder series, 1-D perforated-screen transmission.

Reference values come from independent routes (the Bessel/Hankel series, the
transfer-matrix transmission of a mass screen), never from the solver itself.
"""

import warnings

import numpy as np
import pytest

from acoustics import scenes as sc
from acoustics.analytic import rigid_cylinder_scattered
from acoustics.constants import wavelength, wavenumber
from acoustics.fields import PlaneWave
from acoustics.mesh import MeshSizes, build_mesh
from acoustics.metrics import l2_error
from acoustics.solve import (
    CoarseMeshWarning,
    HelmholtzSystem,
    SolverOptions,
    mesh_for,
    solve_frequency,
)
from tests.duct import duct_scene, series_error

F = 300.0
A = 0.5  # cylinder radius [m]: k a = 2.75


def _error(**opts):
    k = wavenumber(F)
    o = SolverOptions(**opts)
    system = HelmholtzSystem(mesh_for(sc.rigid_cylinder(A), F, o), o, k)
    sol = system.solve(k)
    return l2_error(system, sol.u[:, 0], lambda x, y: rigid_cylinder_scattered(x, y, k, A)), sol


def test_solve_frequency_dataset_and_default_accuracy():
    ds = solve_frequency(sc.rigid_cylinder(A), F)
    for name in ("p_total", "p_incident", "p_scattered"):
        assert np.iscomplexobj(ds[name].values)
        assert ds[name].dims == ("y", "x")
    X, Y = np.meshgrid(ds.x.values, ds.y.values)
    inside = np.hypot(X, Y) < A
    # NaN only inside the obstacle
    assert np.all(np.isnan(ds.p_total.values[inside]))
    assert np.all(np.isfinite(ds.p_total.values[~inside]))
    np.testing.assert_allclose(ds.p_scattered.values[~inside],
                               (ds.p_total - ds.p_incident).values[~inside])
    for key in ("solver", "n_dof", "wall_time_s", "time_convention", "residual"):
        assert key in ds.attrs
    assert ds.attrs["time_convention"] == "exp(-i omega t)"
    assert ds.attrs["residual"] < 1e-10
    # issue target: about 0.25 % relative L2 error at 10 points per wavelength (P2, curved, PML)
    ex = rigid_cylinder_scattered(X, Y, wavenumber(F), A)
    m = ~inside
    err = np.linalg.norm(ds.p_scattered.values[m] - ex[m]) / np.linalg.norm(ex[m])
    assert err < 2.5e-3


def test_p2_curved_error_quadrature():
    err, _ = _error(ppw=10)
    assert err < 2.5e-3


@pytest.mark.parametrize("order,curved,expected,lo,hi", [
    (1, False, 2.0, 1.7, 2.4),   # P1: h^2
    (2, False, 2.0, 1.7, 2.5),   # P2 on a polygonal circle: the geometry error O(h^2) wins
    (2, True, 3.0, 2.7, 3.6),    # isoparametric P2: h^3
])
def test_convergence_order(order, curved, expected, lo, hi):
    e1, _ = _error(ppw=8, order=order, curved=curved)
    e2, _ = _error(ppw=16, order=order, curved=curved)
    rate = np.log2(e1 / e2)
    assert lo < rate < hi, f"measured order {rate:.2f}, expected about {expected}"


def test_pml_beats_first_order_abc():
    e_pml, _ = _error(ppw=12)
    e_abc, _ = _error(ppw=12, boundary="abc")
    assert e_abc > 10 * e_pml
    assert e_abc > 0.02  # a box-shaped first-order ABC reflects several per cent


def test_bad_input():
    with pytest.raises(ValueError, match="frequency"):
        solve_frequency(sc.rigid_cylinder(A), 0.0)
    with pytest.raises(ValueError, match="frequency"):
        solve_frequency(sc.rigid_cylinder(A), -10.0)
    with pytest.raises(ValueError, match="radius"):
        sc.rigid_cylinder(-1.0)
    with pytest.raises(ValueError, match="order"):
        SolverOptions(order=5)
    with pytest.warns(CoarseMeshWarning, match=r"5\.00 points per wavelength"):
        solve_frequency(sc.rigid_cylinder(A), F, ppw=5.0)
    with pytest.warns(UserWarning, match="pml_wavelengths"):
        solve_frequency(sc.rigid_cylinder(A), F, pml_wavelengths=0.1)
    with pytest.raises(ValueError, match="plate 'p' intersects"):
        sc.Scene("x", (-2, 2, -2, 2), obstacles=(sc.Circle((0, 0), 0.5),),
                 plates=(sc.Plate(((-1.0, 0.0), (1.0, 0.0)), name="p"),))


def test_rigid_plate_parallel_to_a_plane_wave_does_not_scatter():
    # a zero-thickness rigid plate along the direction of travel sees d p_inc / dn = 0
    plate = sc.Plate(((-0.6, 0.1), (0.7, 0.1)), None, name="p")
    scene = sc.Scene("plate", (-1.5, 1.5, -1.5, 1.5), incident=PlaneWave(0.0), plates=(plate,))
    ds = solve_frequency(scene, F, ppw=10)
    assert np.nanmax(np.abs(ds.p_relative.values)) < 1e-10
    tilted = sc.Scene("plate", (-1.5, 1.5, -1.5, 1.5), incident=PlaneWave(0.3), plates=(plate,))
    ds = solve_frequency(tilted, F, ppw=10)
    assert np.nanmax(np.abs(ds.p_relative.values)) > 0.05  # the same plate at 17 deg does


@pytest.mark.parametrize("ell", [0.05, 0.4])
def test_transfer_impedance_screen_transmission(ell):
    """A perforated screen across a duct, plane wave at normal incidence.

    Screen with acoustic mass M = rho0 ell: p- - p+ = -i omega M v, v continuous, so
    T = 1 / (1 - i k ell / 2) and R = 1 - T (transfer matrix of a series mass).
    """
    k = wavenumber(F)
    lam = wavelength(F)
    o = SolverOptions(ppw=16, pml_wavelengths=1.0)
    scene, pml = duct_scene(F, o.pml_wavelengths, ell)
    sm = build_mesh(scene, MeshSizes(lam / o.ppw, h_plate=lam / o.ppw), pml)
    assert len(sm.plate_pairs) == 1
    system = HelmholtzSystem(sm, o, k)
    # the jump form is complex symmetric (J = J^T; stretched inside the PML)
    J = system.J
    assert abs(J - J.T).max() < 1e-12 * abs(J).max()
    sol = system.solve(k)
    err = series_error(system, sol.u[:, 0], k, 1.0 / (1.0 - 0.5j * k * ell))
    assert err < 2e-3  # relative to the scattered field (|R| = 0.14 .. 0.74)


def test_no_nan_and_residual_reported_on_every_solve():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _, sol = _error(ppw=8)
    assert np.all(np.isfinite(sol.u))
    assert sol.residual.max() < 1e-10
