"""Bar and dihedral elements: analytic derivatives against central differences."""

import numpy as np
import pytest

from origami_core.mechanics.elements import bar_lengths, dihedral_angles, wrap_to_pi


def _fd(fun, x, eps=1e-6):
    """Central differences of fun (R^n -> R^m) at x (flat)."""
    cols = []
    for q in range(x.size):
        xp, xm = x.copy(), x.copy()
        xp[q] += eps
        xm[q] -= eps
        cols.append((fun(xp) - fun(xm)) / (2 * eps))
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize("seed", range(20))
def test_dihedral_gradient_hessian_match_central_differences(seed):
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(4, 3))
    h = np.array([[0, 1, 2, 3]])
    phi, g, H = dihedral_angles(x, h, 2)

    def angle(v):  # unwrap against phi so that FD across 0 = 2 pi is fine
        return wrap_to_pi(dihedral_angles(v.reshape(4, 3), h)[0] - phi)

    g_fd = _fd(angle, x.ravel())[0]
    H_fd = _fd(lambda v: dihedral_angles(v.reshape(4, 3), h, 1)[1][0], x.ravel())
    scale = np.abs(H).max()
    assert np.allclose(g[0], g_fd, atol=1e-7 * np.abs(g).max())
    assert np.allclose(H[0], H_fd, atol=1e-6 * scale)
    assert np.allclose(H[0], H[0].T, atol=1e-12 * scale)


def test_dihedral_full_range_no_branch_jump_at_pi():
    """Rotate one wing about the hinge axis through a full turn: phi = pi + alpha mod 2 pi,
    continuous through pi (flat), wrapping only at 0 = 2 pi."""
    alpha = np.linspace(-np.pi + 1e-3, np.pi - 1e-3, 2001)
    wing = np.stack([0.3 + 0 * alpha, -np.cos(alpha), np.sin(alpha)], axis=1)
    base = np.array([[0.5, 1.0, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    x = np.concatenate([np.broadcast_to(base, (alpha.size, 3, 3)), wing[:, None]], axis=1)
    x = x.reshape(-1, 3)
    h = (4 * np.arange(alpha.size))[:, None] + np.arange(4)
    phi = dihedral_angles(x, h)[0]
    expect = np.mod(np.pi + np.sign(phi[-1] - np.pi) * alpha, 2 * np.pi)
    assert np.allclose(phi, expect, atol=1e-12)
    assert np.all(np.abs(np.diff(phi)) < 1e-2)  # no jump anywhere, in particular at pi
    assert phi.min() > 0 and phi.max() < 2 * np.pi


def test_dihedral_vectorised_equals_one_by_one():
    rng = np.random.default_rng(5)
    x = rng.normal(size=(30, 3))
    h = np.stack([rng.choice(30, 4, replace=False) for _ in range(25)])
    phi, g, H = dihedral_angles(x, h, 2)
    for n in range(25):
        p1, g1, H1 = dihedral_angles(x, h[n:n + 1], 2)
        assert np.allclose([phi[n], *g[n], *H[n].ravel()], [p1[0], *g1[0], *H1[0].ravel()])


def test_dihedral_degenerate_wing_raises():
    x = np.array([[0.5, 0, 0], [0, 0, 0], [1, 0, 0], [0.5, -1, 0]], float)
    with pytest.raises(ValueError, match="hinge axis"):
        dihedral_angles(x, np.array([[0, 1, 2, 3]]))


@pytest.mark.parametrize("seed", range(5))
def test_bar_gradient_hessian_match_central_differences(seed):
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(2, 3))
    b = np.array([[0, 1]])
    L, g, H = bar_lengths(x, b, 2)
    assert np.isclose(L[0], np.linalg.norm(x[1] - x[0]))
    g_fd = _fd(lambda v: bar_lengths(v.reshape(2, 3), b)[0], x.ravel())[0]
    H_fd = _fd(lambda v: bar_lengths(v.reshape(2, 3), b, 1)[1][0], x.ravel())
    assert np.allclose(g[0], g_fd, atol=1e-8)
    assert np.allclose(H[0], H_fd, atol=1e-6)
