"""The paper-2D reading (``opening = "slit"``): slit plates, the slit-matched triangle.

The closed forms here are derived independently of :func:`acoustics.design.design_triangle`
(which solves for the member numerically with two nested root finds): for
``A = [[1, 0], [-alpha, c]]``, ``A A^T = [[1, -alpha], [-alpha, alpha^2 + c^2]]`` has
trace ``T = 1 + alpha^2 + c^2`` and determinant ``c^2``.  Its eigenvector of the larger
eigenvalue ``lam`` (the light axis of ``rho0 rho'^-1 = A A^T / c``) is
``(alpha, 1 - lam)``; a light axis sloping down at ``tau`` below the ground means
``(1 - lam) / alpha = -tan tau``, i.e. ``lam = 1 + alpha tan tau =: L``.  With the
anisotropy ``An = lam / lam_min`` and ``lam lam_min = c^2``: ``c = L / sqrt(An)``, and
the trace condition ``L + L / An = 1 + alpha^2 + L^2 / An`` with
``alpha = (L - 1) / tan tau`` is a quadratic in ``L`` with roots 1 (the degenerate
alpha = 0) and ``L = An sec^2 tau / (An + tan^2 tau)``.
"""

import numpy as np
import pytest

from acoustics.cloak import CloakSpec, SceneLayout, cloak_scene, derive_design

TILT = np.deg2rad(23.1)  # Tu & Filipov, Sec. "Meter-scale acoustic cloak"
D, T, S, P = 0.05, 3e-3, 8e-3, 0.05  # spacing, thickness (assumed), slit width, pitch [m]


def _triangle_closed_form(anisotropy: float, tau: float) -> tuple[float, float]:
    tn2 = np.tan(tau) ** 2
    L = anisotropy * (1.0 + tn2) / (anisotropy + tn2)
    return (L - 1.0) / np.tan(tau), L / np.sqrt(anisotropy)


def _slit_anisotropy(t: float, s: float, p: float, d: float) -> float:
    """rho_perp / rho_par of plates with slits, written out from the conformal-map end
    correction (Morse & Ingard 1968, Sec. 9.1): delta = (s / pi) ln(1 / sin(pi phi / 2))."""
    phi = s / p
    delta = s / np.pi * np.log(1.0 / np.sin(np.pi * phi / 2.0))
    ell = (t + 2.0 * delta) / phi
    return ((d - t + ell) / d) / (d / (d - t))


@pytest.mark.parametrize("cell_model", ["formula", "fem"])
def test_slit_matched_triangle_closed_form(cell_model):
    des = derive_design(opening="slit", cell_model=cell_model, build_stack=False)
    an = des.plates.anisotropy
    alpha, c = _triangle_closed_form(an, TILT)
    assert des.info["alpha"] == pytest.approx(alpha, rel=1e-9)
    assert des.info["c"] == pytest.approx(c, rel=1e-9)
    # scale: the half triangle is n_plates * d thick across the plates; its extreme
    # projections on the plate normal are the vertices (0, H1) and (0, H2) (alpha < tan tau)
    assert alpha < np.tan(TILT)
    w = 9 * D * (1.0 - c) / (alpha * c * np.cos(TILT))
    assert des.info["w"] == pytest.approx(w, rel=1e-9)
    assert des.info["H1"] == pytest.approx(alpha * w, rel=1e-9)
    assert des.info["H2"] == pytest.approx(alpha * w / (1.0 - c), rel=1e-9)
    # det(rho'/rho0) = 1: the light axis asks for rho0 c / L, so rigid plates are
    # sqrt(An) rho_par / rho0 too dense on both axes, with kappa / (c kappa0) too stiff
    rho_ratio = np.sqrt(an) * D / (D - T)
    kappa = D / (D - T * (1.0 - S / P))
    assert des.info["rho_ratio"] == pytest.approx(rho_ratio, rel=1e-9)
    assert des.info["impedance_ratio"] == pytest.approx(np.sqrt(rho_ratio * kappa / c), rel=1e-9)


def test_slit_anisotropy_from_the_slit_inertance_formula():
    des = derive_design(opening="slit", cell_model="formula", build_stack=False)
    assert des.plates.porosity == pytest.approx(S / P, rel=1e-12)
    assert des.plates.anisotropy == pytest.approx(_slit_anisotropy(T, S, P, D), rel=1e-12)
    # the unit-cell FEM of the 8 mm slit differs from the thin-screen end correction
    # by up to 4 % in ell (tests/acoustics/test_design.py); in A = rho_perp/rho_par less
    fem = derive_design(opening="slit", build_stack=False)
    assert fem.ell_fem == pytest.approx(fem.ell_formula, rel=0.04)
    assert fem.plates.anisotropy == pytest.approx(des.plates.anisotropy, rel=0.04)
    # a slit of the hole's size is far lighter than the hole: a much less anisotropic,
    # much taller-per-width triangle than the hole design's
    hole = derive_design(build_stack=False)
    assert hole.plates.anisotropy > 3.0 * fem.plates.anisotropy
    assert fem.info["c"] > hole.info["c"]


def test_opening_is_validated():
    with pytest.raises(ValueError, match="opening"):
        CloakSpec(opening="square")


def test_slit_design_scene_models():
    des = derive_design(opening="slit", cell_model="formula", a=0.0125)
    lay = SceneLayout()
    with pytest.raises(ValueError, match="impedance_slit"):
        cloak_scene(des, lay, "impedance_slit")
    # "impedance": the crack carries the slit plates' own inertance (minus the plate
    # thickness, which the volume correction carries)
    imp = cloak_scene(des, lay, "impedance")
    ell = (T + 2.0 * S / np.pi * np.log(1.0 / np.sin(np.pi * S / P / 2.0))) / (S / P)
    np.testing.assert_allclose([p.ell for p in imp.plates], ell - T, rtol=1e-12)
    # "literal_slit": the design's openings resolved: every hole centre opens a gap of
    # width s, so the plate pieces' total length is the plates' minus the open parts
    lit = cloak_scene(des, lay, "literal_slit")
    full = sum(np.linalg.norm(np.diff(np.array(p.points), axis=0), axis=1).sum()
               for p in imp.plates)
    pieces = sum(np.linalg.norm(np.diff(np.array(p.points), axis=0), axis=1).sum()
                 for p in lit.plates)
    from acoustics.cloak import plate_polylines

    n_holes = sum(len(h) for h in plate_polylines(des)[1])
    assert pieces == pytest.approx(full - n_holes * S, rel=1e-9)


@pytest.mark.slow
def test_reading2d_literal_slits_match_their_transfer_impedance():
    """The reading's resolved 8 mm slits (zero-thickness plates, READING_2D) against
    cracks with the zero-thickness slit inertance: the same check as the hole design's
    (tests/acoustics/test_cloak.py), on the slit-matched triangle and chevron plates."""
    from acoustics.cloak import READING_2D
    from acoustics.design import slit_inertance
    from acoustics.evaluate import solve_point
    from acoustics.solve import SolverOptions

    des = derive_design(**READING_2D, cell_model="formula")
    lay = SceneLayout()
    opts = SolverOptions(ppw=10, h_plate=0.004)  # 2 elements across a slit
    s_lit = solve_point(cloak_scene(des, lay, "literal_slit"), 300.0, opts, 0.05)["s"]
    twin = cloak_scene(des, lay, "impedance", plate_volume=False, ell=slit_inertance(0.0, S, P))
    s_imp = solve_point(twin, 300.0, opts, 0.05)["s"]
    assert s_lit == pytest.approx(s_imp, rel=0.03)
