"""Scores a detector would see (acoustics.metrics, acoustics.evaluate.detector_scores).

References are independent of the code under test: the rigid-cylinder series
(Morse & Ingard) and its closed-form far field, the identity of a partition, and a
scene compared with itself.
"""

import numpy as np
import pytest
from scipy import special

from acoustics import scenes as sc
from acoustics.analytic import rigid_cylinder_scattered
from acoustics.constants import wavenumber
from acoustics.evaluate import Detector, detector_scores, solve_point
from acoustics.fields import GaussianBeam, WithImage
from acoustics.metrics import (
    circle_points,
    cloak_metric,
    echo_reduction_db,
    far_field,
    observation_points,
    pattern,
    pattern_radius,
    sector_masks,
    sector_metric,
)
from acoustics.sampling import probe_matrix
from acoustics.solve import HelmholtzSystem, SolverOptions, mesh_for

F = 300.0
K = wavenumber(F)
A = 0.5  # cylinder radius [m]: k a = 2.75


def cylinder_far_field(phi, k=K, a=A, n_terms=60):
    """Closed form: p_s ~ sqrt(2 / (pi k r)) e^{i (k r - pi/4)} F(phi) for a unit plane wave
    along +x, F = -sum eps_n J_n'(ka) / H_n'(ka) cos(n phi) (the series' i^n (-i)^n = 1)."""
    n = np.arange(n_terms)[:, None]
    eps = np.where(n == 0, 1.0, 2.0)
    return (-eps * special.jvp(n, k * a) / special.h1vp(n, k * a)
            * np.cos(n * np.asarray(phi)[None])).sum(axis=0)


def _rotated(x, y, ang):
    """Coordinates in the frame turned by ``ang`` (a plane wave along direction ``ang``)."""
    c, s = np.cos(ang), np.sin(ang)
    return c * x + s * y, -s * x + c * y


# ------------------------------------------------------------------------- sectors
@pytest.mark.parametrize("incidence", [np.deg2rad(45.0), np.deg2rad(-30.0)])
def test_sectors_cover_the_region_exactly_once(incidence):
    x, y = observation_points((-3.9, 3.9, 1.4, 3.1), 0.05)
    masks = sector_masks(x, y, incidence)
    count = sum(m.astype(int) for m in masks.values())
    assert np.all(count == 1)
    # the back-scatter side is the source's: upper left for incidence > 0
    src_side = np.sign(incidence) * x < 0
    assert np.array_equal(masks["backscatter"], src_side)
    # a partition: the sectors' s add up in squares to the region's s
    rng = np.random.default_rng(1)
    u = rng.normal(size=x.size) + 1j * rng.normal(size=x.size)
    refl = rng.normal(size=x.size) + 1j * rng.normal(size=x.size)
    s = sector_metric(u, refl, masks)
    assert s["specular"] ** 2 + s["backscatter"] ** 2 == pytest.approx(
        cloak_metric(u, refl) ** 2, rel=1e-12)


def test_sectors_reject_normal_incidence():
    with pytest.raises(ValueError, match="incidence"):
        sector_masks(np.zeros(3), np.ones(3), 0.0)


# ---------------------------------------------------------------------- far field
@pytest.mark.parametrize("radius", [0.7, 1.2, 3.0])
def test_far_field_transform_of_the_cylinder_series(radius):
    """Samples of the exact series on a circle give the closed-form far field (the
    expansion is exact below the Nyquist limit: round-off only)."""
    phi = np.linspace(0.0, 2.0 * np.pi, 361)
    x, y, _ = circle_points(radius, 128, ground=False)
    a = far_field(rigid_cylinder_scattered(x, y, K, A), K, radius, ground=False, r_scatter=A)
    ex = cylinder_far_field(phi)
    assert np.abs(pattern(a, phi, ground=False) - ex).max() < 1e-12 * np.abs(ex).max()
    # over a rigid ground: a cylinder centred on it, lit by a wave at 45 deg and its image
    # (the flat-ground background), seen from the upper half circle only
    psi = np.deg2rad(-45.0)
    x, y, _ = circle_points(radius, 128, ground=True)
    u = (rigid_cylinder_scattered(*_rotated(x, y, psi), K, A)
         + rigid_cylinder_scattered(*_rotated(x, y, -psi), K, A))
    a = far_field(u, K, radius, ground=True, r_scatter=A)
    ph = phi[phi <= np.pi]
    ex = cylinder_far_field(ph - psi) + cylinder_far_field(ph + psi)
    assert np.abs(pattern(a, ph) - ex).max() < 1e-12 * np.abs(ex).max()


def test_far_field_of_the_fem_cylinder_converges_to_the_series():
    """FEM field on a circle between the cylinder and the box -> far field vs the closed
    form: within the FEM's own field accuracy at ppw 10 (2.5e-3, test_solver's bound),
    and closer on a finer mesh."""
    phi = np.linspace(0.0, 2.0 * np.pi, 361)
    ex = cylinder_far_field(phi)
    errs = []
    for ppw in (10.0, 14.0):
        o = SolverOptions(ppw=ppw)
        scene = sc.rigid_cylinder(A)
        system = HelmholtzSystem(mesh_for(scene, F, o), o, K)
        sol = system.solve(K)
        radius = pattern_radius(scene.box, A)
        x, y, _ = circle_points(radius, 128, ground=False)
        P, valid = probe_matrix(system, x, y)
        assert valid.all()
        a = far_field(P @ sol.u[:, 0], K, radius, ground=False, r_scatter=A)
        errs.append(np.abs(pattern(a, phi, ground=False) - ex).max() / np.abs(ex).max())
    assert errs[0] < 2.5e-3
    assert errs[1] < errs[0]


def test_far_field_rejects_too_many_modes():
    x, y, _ = circle_points(1.0, 16, ground=True)
    with pytest.raises(ValueError, match="n_modes"):
        far_field(np.ones(16, complex), K, 1.0, n_modes=40)


# ------------------------------------------------------------- a scene, scored
@pytest.fixture(scope="module")
def bump():
    """A small rigid bump on the ground in a 45-deg Gaussian beam (about 3k DOF)."""
    beam = GaussianBeam(np.deg2rad(45.0), 0.6)
    scene = sc.Scene(name="bump", box=(-1.6, 1.6, 0.0, 1.6), incident=beam,
                     background=WithImage(beam), ground=True,
                     obstacles=(sc.Polygon(((-0.4, 0.0), (0.4, 0.0), (0.0, 0.3))),),
                     observation=(-1.6, 1.6, 0.6, 1.6))
    return scene


def test_echo_reduction_of_a_scene_against_itself_is_zero(bump):
    det = Detector(pattern_radius(bump.box, 0.4), 0.4, np.deg2rad(45.0), n_circle=128)
    r = solve_point(bump, F, SolverOptions(ppw=8), 0.05, detector=det)
    out = detector_scores({"object": r, "same": r}, det)
    assert out["same"]["echo_reduction_dB"] == 0.0
    assert out["same"]["backscatter_reduction_dB"] == 0.0
    assert out["same"]["specular_ratio"] == 1.0 and out["same"]["backscatter_ratio"] == 1.0
    assert out["object"]["s_specular"] ** 2 + out["object"]["s_backscatter"] ** 2 == \
        pytest.approx(r["s"] ** 2, rel=1e-12)
    # the echo is |F| in the direction back to the source (135 deg from +x)
    assert det.echo_angle == pytest.approx(np.deg2rad(135.0))


def test_ground_far_field_does_not_depend_on_the_circle(bump):
    """The even image extension radiates: two circles give one far field (to the
    FEM's accuracy at ppw 10, the 2.5e-3 of the cylinder)."""
    pats = []
    for frac in (0.3, 0.8):
        det = Detector(pattern_radius(bump.box, 0.4, frac), 0.4, np.deg2rad(45.0))
        r = solve_point(bump, F, SolverOptions(ppw=10), 0.05, detector=det)
        pats.append(detector_scores({"object": r}, det)["object"]["pattern"])
    assert np.abs(pats[0] - pats[1]).max() < 2.5e-3 * np.abs(pats[1]).max()


def test_bad_detector_inputs():
    with pytest.raises(ValueError, match="r_scatter"):
        Detector(1.0, 1.2, np.deg2rad(45.0))
    with pytest.raises(ValueError, match="incidence"):
        Detector(2.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="echo"):
        echo_reduction_db(0.0, 1.0)
    with pytest.raises(ValueError, match="r_scatter"):
        pattern_radius((-2.0, 2.0, 0.0, 1.0), 1.5)


@pytest.mark.parametrize("kw,name", [(dict(band_f_min=350.0, band_f_max=250.0), "band_f_max"),
                                     (dict(compare_arrangements=("zigzag",)),
                                      "compare_arrangements"),
                                     (dict(variant_motions=("wobbly",)), "variant_motions"),
                                     (dict(opening="slit"), "opening")])
def test_acoustic_cloak_params_reject_bad_score_options(kw, name):
    from acoustics.pipelines import AcousticCloakParams

    with pytest.raises(ValueError, match=name):
        AcousticCloakParams(**kw)
