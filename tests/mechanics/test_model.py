"""Model: internal force = energy gradient, tangent = force Jacobian, rigid modes, materials."""

import numpy as np
import pytest

from origami_core import Link, MiuraCell
from origami_core.mechanics import MYLAR, PAPERBOARD, Material, mesh_stack
from origami_core.mechanics.materials import bend_stiffness, fold_stiffness, triangle_bar_stiffness
from origami_core.stack import Stack

CELL = MiuraCell(0.04, 0.04, np.deg2rad(60))


@pytest.fixture(scope="module")
def mesh():
    return mesh_stack(Stack.basic_assembly(CELL, Link(np.deg2rad(60), 0.02)), np.deg2rad(30))


def test_force_is_energy_gradient_and_tangent_is_its_jacobian(mesh):
    m = mesh.model
    rng = np.random.default_rng(1)
    x = m.X0 + 1e-3 * rng.normal(size=m.X0.shape)  # a stressed, deformed state
    free = np.ones(m.n_dof, bool)
    f, K = m.force_and_tangent(x, free)
    eps = 1e-7
    idx = rng.choice(m.n_dof, 12, replace=False)
    for q in idx:
        xp, xm = x.copy().ravel(), x.copy().ravel()
        xp[q] += eps
        xm[q] -= eps
        dE = (m.energy(xp.reshape(-1, 3)) - m.energy(xm.reshape(-1, 3))) / (2 * eps)
        assert np.isclose(dE, f[q], rtol=1e-5, atol=1e-9 * np.abs(f).max())
        fp, fm = m.internal_force(xp.reshape(-1, 3)), m.internal_force(xm.reshape(-1, 3))
        col = (fp - fm) / (2 * eps)
        Kq = K[:, q].toarray().ravel()
        assert np.allclose(Kq, col, rtol=1e-4, atol=1e-6 * np.abs(K).max())
    assert abs(K - K.T).max() < 1e-9 * abs(K).max()


def test_stress_free_reference_has_exactly_six_zero_modes(mesh):
    K = mesh.model.stiffness(np.ones(mesh.model.n_dof, bool)).toarray()
    w = np.linalg.eigvalsh(K)
    assert np.sum(np.abs(w) < 1e-9 * w.max()) == 6
    assert w[6] > 1e-7 * w.max()


def test_stiffness_parameters_by_hand():
    """Eqs. FBStiffness and BarArea for the paper's paperboard, computed by hand."""
    D = 1.5e9 * 0.8e-3**3 / (12 * (1 - 0.09))
    assert np.isclose(PAPERBOARD.D, D)
    assert np.isclose(fold_stiffness(0.04, PAPERBOARD), 0.04 / (600 * 0.8e-3) * D)
    assert np.isclose(bend_stiffness(0.05, PAPERBOARD), (0.05 / 0.8e-3) ** (1 / 3) * D)
    # equilateral triangle of side s: S = sqrt(3)/4 s^2, C = 3 s, h = sqrt(3)/2 s
    s = 0.04
    p = np.array([[[0, 0, 0], [s, 0, 0], [s / 2, np.sqrt(3) / 2 * s, 0]]])
    A = 0.36 * (np.sqrt(3) / 4 * s**2) * 0.6e-3 / (3 * s * 0.7) * (np.sqrt(3) / 2) ** (1 / 3)
    assert np.allclose(triangle_bar_stiffness(p, MYLAR.E, MYLAR.nu, MYLAR.t), 4e9 * A / s)


@pytest.mark.parametrize("kw", [dict(E=-1.0, nu=0.3, t=1e-3), dict(E=1e9, nu=0.3, t=0.0),
                                dict(E=1e9, nu=0.6, t=1e-3)])
def test_bad_material_raises(kw):
    with pytest.raises(ValueError, match="outside the allowed range"):
        Material(**kw)
