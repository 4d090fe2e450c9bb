"""Background fields: exact Helmholtz solutions, Gaussian focal profile, rigid-ground image."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from acoustics.constants import wavenumber
from acoustics.fields import GaussianBeam, PlaneWave, WithImage


def _laplacian_residual(field, x, y, k, h=1e-3):
    p = field(x, y, k)
    lap = (field(x + h, y, k) + field(x - h, y, k) + field(x, y + h, k) + field(x, y - h, k)
           - 4 * p) / h**2
    return np.abs(lap + k * k * p).max() / (k * k * np.abs(p).max())


@settings(max_examples=10, deadline=None)
@given(inc=st.floats(-60, 60), waist=st.floats(0.8, 3.0), f=st.floats(150, 500))
def test_beam_is_a_helmholtz_solution(inc, waist, f):
    k = wavenumber(f)
    x, y = np.meshgrid(np.linspace(-3, 3, 7), np.linspace(0.2, 3, 5))
    beam = WithImage(GaussianBeam(np.deg2rad(inc), waist))
    # second-order finite differences: residual O((k h)^2 / 12) ~ 1e-6
    assert _laplacian_residual(beam, x.ravel(), y.ravel(), k) < 1e-4


def test_gradient_matches_finite_differences():
    k = wavenumber(300.0)
    beam = WithImage(GaussianBeam(np.deg2rad(40), 1.2))
    x, y = np.array([0.3, -1.2, 2.0]), np.array([0.4, 1.5, 0.1])
    p, px, py = beam.evaluate(x, y, k)
    h = 1e-5
    np.testing.assert_allclose(px, (beam(x + h, y, k) - beam(x - h, y, k)) / (2 * h), rtol=1e-6)
    np.testing.assert_allclose(py, (beam(x, y + h, k) - beam(x, y - h, k)) / (2 * h), rtol=1e-6)


def test_focal_profile_is_gaussian():
    # on the focal line the angular spectrum integrates to exp(-tau^2 / w0^2)
    k = wavenumber(400.0)
    b = GaussianBeam(np.deg2rad(45), 1.5)
    tau = np.linspace(-3, 3, 13)
    x, y = tau * np.cos(np.pi / 4), tau * np.sin(np.pi / 4)
    np.testing.assert_allclose(np.abs(b(x, y, k)), np.exp(-(tau**2) / 1.5**2), atol=1e-6)


def test_image_has_zero_normal_velocity_on_the_ground():
    k = wavenumber(300.0)
    g = WithImage(GaussianBeam(np.deg2rad(30), 1.5))
    x = np.linspace(-4, 4, 41)
    _, _, py = g.evaluate(x, np.zeros_like(x), k)
    assert np.abs(py).max() < 1e-12
    pw = PlaneWave(0.5)
    _, _, py = WithImage(pw).evaluate(x, np.zeros_like(x), k)
    assert np.abs(py).max() < 1e-12


def test_quadrature_converged():
    k = wavenumber(300.0)
    x, y = np.meshgrid(np.linspace(-4.5, 4.5, 40), np.linspace(0, 4, 20))
    ref = GaussianBeam(np.deg2rad(60), 1.5, n_waves=256)(x, y, k)
    assert np.abs(GaussianBeam(np.deg2rad(60), 1.5)(x, y, k) - ref).max() < 1e-9


def test_quadrature_converged_above_the_spectrum_cut():
    # above k = 12 / waist the nodes cover |q| <= 12 / waist only (A < exp(-36) beyond)
    x, y = np.meshgrid(np.linspace(-4.5, 4.5, 30), np.linspace(-1, 4, 12))
    for f in (400.0, 600.0, 1500.0):
        k = wavenumber(f)
        ref = GaussianBeam(np.deg2rad(45), 1.5, n_waves=512)(x, y, k)
        assert np.abs(GaussianBeam(np.deg2rad(45), 1.5)(x, y, k) - ref).max() < 1e-12
