"""Independent numerical route for the compatibility condition (Tu & Filipov Eq. Final_Eq).

Two links of the same eta sit on mirror-image panels on either side of the
symmetry axis.  Each link is built from the vertex coordinates of its own panel
(hinge rotated from the a-edge towards the b-edge by eta; link vector rotated
about the hinge by beta), and the closure "both links move the upper sheet by
the same vector" is solved by bisection in 40-digit arithmetic (mpmath).
Nothing here uses the paper's constants c1..c6 or the package's panel_frame.
"""

import mpmath
import numpy as np
from hypothesis import given, settings

from origami_core import Link, MiuraCell, contact_margin, locking_angle, sway_angle, top_offset

from .strategies import etas, gammas, lengths, thetas

# the two-link closure is ill-conditioned as theta -> pi/2 (both hinges tend to the
# same line, their angle ~ cos(theta)), so it is solved with 40 significant digits
M = mpmath.mpf


def _dot(u, v):
    return sum(x * y for x, y in zip(u, v, strict=True))


def _cross(u, v):
    return [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]


def _comb(p, u, q, v):
    return [p * x + q * y for x, y in zip(u, v, strict=True)]


def _unit(u):
    n = mpmath.sqrt(_dot(u, u))
    return [x / n for x in u]


def _reference_vertices(a, b, gamma, theta):
    """Vertices (i, j) of a 2 x 2-panel Miura cell in 40-digit arithmetic, built here
    from the Miura relations (Schenk & Guest 2013) rather than by the package."""
    a, b, gamma, theta = (M(v) for v in (a, b, gamma, theta))
    root = mpmath.sqrt(1 + (mpmath.tan(gamma) * mpmath.cos(theta)) ** 2)
    H = a * mpmath.sin(gamma) * mpmath.sin(theta)
    S = b * mpmath.tan(gamma) * mpmath.cos(theta) / root
    L = a * mpmath.sqrt(1 - (mpmath.sin(gamma) * mpmath.sin(theta)) ** 2)
    V = b / root
    return {(i, j): [i * S, j * L + V * (i % 2), H * (j % 2)] for i in range(3) for j in range(3)}


def _link_frame(corner, a_end, b_end, eta):
    """Hinge, beta = 0 direction and upper normal of a link on this panel corner."""
    ea = _unit(_comb(1, a_end, -1, corner))
    eb = _comb(1, b_end, -1, corner)
    t = _unit(_comb(1, eb, -_dot(eb, ea), ea))  # in-panel normal to the a-edge, towards b
    n = _cross(ea, t)
    n = n if n[2] > 0 else [-x for x in n]  # the side the upper sheet is on
    # eta within 1e-12 of 90 deg means exactly 90 deg (the package snaps it on purpose:
    # near theta = 0 beta is infinitely sensitive to eta there)
    eta = mpmath.pi / 2 if abs(eta - np.pi / 2) < 1e-12 else M(eta)
    hinge = _comb(mpmath.cos(eta), ea, mpmath.sin(eta), t)
    e = _comb(mpmath.sin(eta), ea, -mpmath.cos(eta), t)  # in-panel, normal to the hinge
    return hinge, e, n


def _bisect(f, lo, hi, iters=160):
    flo = f(lo)
    if flo == 0:
        return lo
    for _ in range(iters):
        mid = (lo + hi) / 2
        fm = f(mid)
        if fm == 0:
            return mid
        if (fm > 0) == (flo > 0):
            lo, flo = mid, fm
        else:
            hi = mid
    return (lo + hi) / 2


def closure_beta(cell, eta, theta):
    """Solve the closure of two mirror-image links numerically.

    Link 1 on the reference panel moves the upper sheet by d u1(beta1); link 2
    can reach any vector of length d normal to its hinge, so closure is the
    scalar equation u1(beta1) . hinge2 = 0, solved by bisection on [0, pi] (the
    other root is that one plus pi: u1 is linear in cos and sin beta); the root in
    [0, pi] is the one kept (the link stays on the upper side of its own panel;
    past the self-locking angle the upper sheet may then lie below, which is the
    interpenetrated, unreachable part of the path).  beta2 then follows from
    u2(beta2) = u1(beta1).  Returns ((beta1, beta2), u1).
    """
    with mpmath.workdps(40):
        return _closure_beta(cell, eta, theta)


def _closure_beta(cell, eta, theta):
    v = _reference_vertices(cell.a, cell.b, cell.gamma, theta)
    h1, e1, n1 = _link_frame(v[2, 0], v[2, 1], v[1, 0], eta)  # reference panel (1, 0)
    h2, e2, n2 = _link_frame(v[0, 0], v[0, 1], v[1, 0], eta)  # its mirror, panel (0, 0)

    def u1(beta):
        return _comb(mpmath.cos(beta), e1, mpmath.sin(beta), n1)

    # u1(beta) . h2, with the two dot products taken once (u1 is linear in cos, sin beta)
    p, q = _dot(e1, h2), _dot(n1, h2)

    def g(beta):
        return p * mpmath.cos(beta) + q * mpmath.sin(beta)

    beta1 = _bisect(g, M(0), mpmath.pi)
    u = u1(beta1)
    beta2 = mpmath.atan2(_dot(u, n2), _dot(u, e2))
    resid = _comb(mpmath.cos(beta2), e2, mpmath.sin(beta2), n2)
    assert max(abs(x - y) for x, y in zip(resid, u, strict=True)) < M(10) ** -30
    return (float(beta1), float(beta2 % (2 * mpmath.pi))), np.array([float(x) for x in u])


@settings(max_examples=300, deadline=None)
@given(a=lengths, b=lengths, gamma=gammas, eta=etas, theta=thetas)
def test_closed_form_matches_numerical_closure(a, b, gamma, eta, theta):
    cell = MiuraCell(a, b, gamma)
    beta = float(sway_angle(cell, Link(eta, 1.0), theta))
    assert 0.0 <= beta <= np.pi
    if theta == 0.0:
        # Special Case 2/3: the deployed state beta = pi/2 closes for every eta
        assert abs(beta - np.pi / 2) < 1e-12
        return
    if abs(eta - np.pi / 2) < 1e-12:
        # Special Case 1: beta = 0 and beta = pi both close; pi is ruled out by contact
        (b1, _), _ = closure_beta(cell, eta, theta)
        assert min(abs(b1), abs(b1 - np.pi)) < 1e-9
        assert beta == 0.0
        assert contact_margin(cell, Link(eta, 1.0), theta, np.pi) < 0.0  # penetrates
        return
    (b1, b2), u = closure_beta(cell, eta, theta)
    # the two links agree (beta_1 = beta_2, Eq. Geometry_2) and match the closed form
    assert abs(b1 - b2) < 1e-9
    assert abs(b1 - beta) < 1e-9, (np.rad2deg(b1), np.rad2deg(beta))


@settings(max_examples=80, deadline=None)
@given(a=lengths, b=lengths, gamma=gammas, eta=etas, theta=thetas, d=lengths)
def test_offset_is_the_closure_vector(a, b, gamma, eta, theta, d):
    """Eq. Delta_xyz with R(0, d cos b, -d sin b) equals the closed link vector, dx = 0."""
    cell = MiuraCell(a, b, gamma)
    off = top_offset(cell, Link(eta, d), theta)
    np.testing.assert_allclose(np.linalg.norm(off), d, rtol=1e-12)
    assert abs(off[0]) < 1e-12 * d
    if off[2] < -1e-12 * d:  # only past the self-locking angle may the upper sheet dip
        assert theta > locking_angle(cell, Link(eta, d))
    if theta > 0 and abs(eta - np.pi / 2) > 1e-12:  # (eta = 90 deg: two roots, see above)
        _, u = closure_beta(cell, eta, theta)
        np.testing.assert_allclose(off, d * u, atol=1e-9 * d)


def test_beta_independent_of_a_b_d():
    """PAPER_NOTES: beta depends on gamma, eta and theta only."""
    th = np.linspace(0, np.pi / 2, 50)
    ref = sway_angle(MiuraCell(1, 1, 1.0), Link(0.7, 1.0), th)
    other = sway_angle(MiuraCell(0.3, 2.0, 1.0), Link(0.7, 5.0), th)
    np.testing.assert_allclose(ref, other, atol=1e-14)
