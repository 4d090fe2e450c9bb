"""Ground-cloak map, plate effective medium, end corrections vs unit-cell FEM."""

import numpy as np
import pytest

from acoustics.design import (
    GroundCloakMap,
    PlateMedium,
    design_triangle,
    equivalent_slit_width,
    family_member,
    hole_end_correction,
    hole_inertance,
    impedance_mismatch,
    slit_inertance,
)
from acoustics.unitcell import plate_cell

TILT = np.deg2rad(23.1)  # Tu & Filipov, Sec. "Meter-scale acoustic cloak"


def test_map_medium_is_the_transformation_of_air():
    m = GroundCloakMap(2.0, 0.75, 1.25)
    A = m.jacobian()
    # numerical Jacobian of the forward map inside the right half
    x, y, h = 0.7, 0.2, 1e-6
    J = np.array([[(m.forward(x + h, y)[i] - m.forward(x - h, y)[i]) / (2 * h),
                   (m.forward(x, y + h)[i] - m.forward(x, y - h)[i]) / (2 * h)] for i in (0, 1)])
    np.testing.assert_allclose(J, A, atol=1e-8)
    # vertices of the virtual triangle land on the object / outer surfaces
    np.testing.assert_allclose(m.forward(0.0, 0.0)[1], m.H1)
    np.testing.assert_allclose(m.forward(0.0, m.H2)[1], m.H2)
    np.testing.assert_allclose(m.forward(2.0, 0.0)[1], 0.0)
    np.testing.assert_allclose(np.linalg.det(m.rho_inv()) * m.c**2, np.linalg.det(A @ A.T))
    # the left half is the mirror image
    np.testing.assert_allclose(m.rho_inv(-1), np.diag([1, -1]) @ m.rho_inv() @ np.diag([1, -1]))


def test_family_member_has_the_tilt():
    for c in (0.3, 0.5, 0.7):
        a = family_member(TILT, c)
        ang, _, _ = GroundCloakMap(1.0, a, a / (1 - c)).principal()
        assert np.rad2deg(ang) == pytest.approx(-23.1, abs=1e-9)


def test_anisotropy_rises_as_the_cloak_flattens():
    ani = [GroundCloakMap(1.0, family_member(TILT, c), family_member(TILT, c) / (1 - c)
                          ).anisotropy for c in (0.3, 0.4, 0.5, 0.6)]
    assert np.all(np.diff(ani) < 0)


def test_design_triangle_matches_anisotropy_and_tilt():
    alpha, c = design_triangle(TILT, 8.0)
    m = GroundCloakMap(1.0, alpha, alpha / (1 - c))
    assert m.anisotropy == pytest.approx(8.0, rel=1e-10)
    assert np.rad2deg(m.principal()[0]) == pytest.approx(-23.1, abs=1e-9)
    # PAPER_NOTES: the map asks for a bulk modulus of about 0.4 kappa0
    assert 0.3 < c < 0.5


def test_hole_inertance_unit_cell_vs_fok():
    # Fok's interaction formula is an independent route (Allard & Atalla, Eq. 9.28)
    cell = plate_cell("hole", 0.05, 3e-3, 8e-3, 0.05)
    assert cell.ell == pytest.approx(hole_inertance(3e-3, 8e-3, 0.05), rel=0.02)
    # Fok's formula as printed (Allard & Atalla Eq. 9.28): 0.85 r (1 - 1.47 sqrt(phi) + 0.47
    # phi^1.5); at phi = 0.0201 the bracket is 0.79293; the printed two-decimal
    # coefficients make that arithmetic exact, so only round-off is allowed
    bracket = 1 - 1.47 * 0.0201**0.5 + 0.47 * 0.0201**1.5
    assert bracket == pytest.approx(0.79293, abs=5e-6)
    assert hole_end_correction(4e-3, 0.0201) == pytest.approx(0.85 * 4e-3 * bracket, rel=1e-12)


@pytest.mark.parametrize("t,s,rel", [(0.0, 8e-3, 0.01), (3e-3, 0.52e-3, 0.01),
                                     (3e-3, 8e-3, 0.04)])
def test_slit_inertance_unit_cell_vs_conformal_map(t, s, rel):
    # thin-screen conformal-map end correction; in a 3 mm plate an 8 mm slit's ends
    # interact with the plate thickness (2.8 % apart), the narrow slit does not
    cell = plate_cell("slit", 0.05, t, s, 0.05)
    assert cell.ell == pytest.approx(slit_inertance(t, s, 0.05), rel=rel)


def test_hole_is_not_a_slit():
    # PAPER_NOTES: 8 mm circular holes have several times the inertance of 8 mm slits
    ratio = hole_inertance(3e-3, 8e-3, 0.05) / slit_inertance(3e-3, 8e-3, 0.05)
    assert 5.0 < ratio < 8.0
    w = equivalent_slit_width(hole_inertance(3e-3, 8e-3, 0.05), 3e-3, 0.05)
    assert slit_inertance(3e-3, w, 0.05) == pytest.approx(hole_inertance(3e-3, 8e-3, 0.05))
    assert w < 1e-3


def test_plate_medium_and_mismatch():
    cell = plate_cell("hole", 0.05, 3e-3, 8e-3, 0.05)
    pm = PlateMedium(0.05, 3e-3, cell.ell, cell.porosity)
    assert pm.rho_perp == pytest.approx(cell.rho_perp, rel=1e-12)
    assert pm.rho_par == pytest.approx(0.05 / 0.047)
    assert pm.kappa > 1.0  # rigid plates can only stiffen the air
    alpha, c = design_triangle(TILT, pm.anisotropy)
    mm = impedance_mismatch(GroundCloakMap(1.0, alpha, alpha / (1 - c)), pm)
    # the anisotropy is matched: one density ratio on both axes
    assert mm["rho_ratio"] == pytest.approx(mm["rho_ratio_perp"], rel=1e-9)
    assert mm["kappa_ratio"] == pytest.approx(pm.kappa / c)
    assert mm["impedance_ratio"] > 2.0  # impedance-mismatched (PAPER_NOTES)


def test_bad_input_names_the_parameter():
    with pytest.raises(ValueError, match="H2"):
        GroundCloakMap(1.0, 0.5, 0.4)
    with pytest.raises(ValueError, match="diameter"):
        hole_inertance(3e-3, 0.06, 0.05)
    with pytest.raises(ValueError, match="kind"):
        plate_cell("square", 0.05, 3e-3, 8e-3, 0.05)
    with pytest.raises(ValueError, match="anisotropy"):
        design_triangle(TILT, 0.5)
