"""Weak forms of the scattered-field Helmholtz problem (scikit-fem), stage three of the chain.

With ``p = p_bg + u`` (``p_bg`` the analytic background), every term below is
relative to air (multiplied through by ``rho0``)::

    a(u, v) = int D grad u . grad v - k^2 int m u v + sum_plates (1/ell) int [u][v]
              (- i k int_outer u v    for the first-order absorbing boundary)
    l(v)    = - int_media [(R - I) grad p_bg . grad v - k^2 (m - 1) p_bg v]
              - int_rigid (grad p_bg . n) v

The media term is applied as ``-(K_d - k^2 M_d) I(p_bg)`` with the
frequency-independent contrast matrices ``K_d``, ``M_d`` (coefficients ``R - I``
and ``m - 1``) and the nodal interpolant ``I(p_bg)`` of the background: a sweep
evaluates the background only at the media nodes.

* ``D``: ``I`` in air, ``R = rho0 rho^-1`` in a medium, ``diag(s_y / s_x, s_x / s_y)``
  in the PML; ``m``: 1 in air, ``kappa0 / kappa`` in a medium, ``s_x s_y`` in the PML.
  The PML stretch ``s = 1 + i beta0 (xi / L)^2`` (xi: depth into a layer of
  thickness L) does not depend on the frequency, so ``K`` and ``M`` are
  assembled once for a whole sweep.
* ``[u]`` is the jump across a plate (crack) face pair; the transfer impedance
  of a perforation with acoustic mass ``M = rho0 ell`` per unit area is
  ``Z = -i omega M`` (``p- - p+ = Z v_n``), which gives the
  frequency-independent coupling ``(1/ell) int [u][v]``.  A rigid plate has no
  coupling: its two faces are independent sound-hard boundaries.
* ``int_rigid`` runs over obstacle boundaries and both faces of every plate
  with their outward normals; on the ground the background already has zero
  normal velocity.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy import sparse
from skfem import BilinearForm, LinearForm

from .mesh import REGION_AIR, REGION_PML, SceneMesh

__all__ = ["stiffness", "mass", "rhs_rigid", "rigid_rhs_operator", "coefficients",
           "jump_matrix", "pml_stretch", "assemble_stiffness_mass"]

CArray = NDArray[np.complex128]


@BilinearForm(dtype=np.complex128)
def stiffness(u, v, w):
    return (w.a11 * u.grad[0] * v.grad[0] + w.a22 * u.grad[1] * v.grad[1]
            + w.a12 * (u.grad[0] * v.grad[1] + u.grad[1] * v.grad[0]))


@BilinearForm(dtype=np.complex128)
def mass(u, v, w):
    return w.m * u * v


def assemble_stiffness_mass(basis, a11: CArray, a12: CArray, a22: CArray, m: CArray
                            ) -> tuple[sparse.csr_matrix, sparse.csr_matrix]:
    """:data:`stiffness` and :data:`mass` assembled together, one einsum per term.

    Equal to ``stiffness.assemble(basis, a11=.., a12=.., a22=..)`` and
    ``mass.assemble(basis, m=..)`` (coefficients (nel, nq) at the quadrature
    points), but the local matrices of all basis-function pairs come from one
    tensor product instead of scikit-fem's loop over the ``nb^2`` pairs (225 for
    P4): the assembly that dominates a P3/P4 solve.
    """
    nb = basis.Nbfun
    # (ne, nb, nq) arrays: per element, a batched product (u * w) @ v^T gives (nb, nb)
    phi = np.array([np.asarray(basis.basis[i][0]) for i in range(nb)]).transpose(1, 0, 2)
    grad = np.array([np.asarray(basis.basis[i][0].grad) for i in range(nb)])  # (nb, 2, ne, nq)
    gx, gy = grad[:, 0].transpose(1, 0, 2), grad[:, 1].transpose(1, 0, 2)
    dx = np.asarray(basis.dx)

    def local(u, v, coef):
        """sum_q u_i v_j coef dx per element (ne, nb, nb); real products, the imaginary
        part only on the elements where the coefficient has one (the PML)."""
        w = coef * dx
        out = np.matmul(u * w.real[:, None, :], v.transpose(0, 2, 1)).astype(complex)
        im = np.flatnonzero(np.any(w.imag != 0, axis=1))
        if im.size:
            out[im] += 1j * np.matmul(u[im] * w.imag[im, None, :], v[im].transpose(0, 2, 1))
        return out

    ke = local(gx, gx, a11) + local(gy, gy, a22)
    if np.any(a12 != 0):
        cross = local(gx, gy, a12)
        ke += cross + cross.transpose(0, 2, 1)
    me = local(phi, phi, m)
    dofs = basis.element_dofs.T  # (ne, nb)
    rows = np.broadcast_to(dofs[:, :, None], ke.shape).ravel()
    cols = np.broadcast_to(dofs[:, None, :], ke.shape).ravel()
    n = basis.N
    K = sparse.coo_matrix((ke.ravel(), (rows, cols)), shape=(n, n)).tocsr()
    M = sparse.coo_matrix((me.ravel(), (rows, cols)), shape=(n, n)).tocsr()
    return K, M


@LinearForm(dtype=np.complex128)
def rhs_rigid(v, w):
    """``- (D grad p_bg . n) v`` on rigid facets; ``w.gx, w.gy``: background gradient,
    ``w.dx, w.dy``: the diagonal PML tensor ``(s_y / s_x, s_x / s_y)`` (1 outside the PML,
    where facets reach into it only for test geometries such as a screen across a duct)."""
    return -(w.dx * w.gx * w.n[0] + w.dy * w.gy * w.n[1]) * v


def rigid_rhs_operator(basis, point_index: NDArray[np.int64], n_points: int, dx: CArray,
                       dy: CArray) -> tuple[sparse.csr_matrix, sparse.csr_matrix]:
    """:data:`rhs_rigid` as two sparse maps from sampled background gradients to the load vector.

    ``b = S_x @ gx + S_y @ gy`` equals ``rhs_rigid.assemble(basis, gx=..., gy=..., dx=dx,
    dy=dy)`` when ``gx, gy`` (n_points, ...) are the background gradient at the
    distinct quadrature points, ``point_index`` (n_facets, n_quad) numbering
    them.  Built once per mesh, it turns the load of any number of backgrounds
    and frequencies into sparse products (a sweep never re-runs the form).
    """
    phi = np.array([np.asarray(basis.basis[i][0]) for i in range(basis.Nbfun)])  # (nb, nf, nq)
    nrm = np.asarray(basis.normals)
    w = -phi * np.asarray(basis.dx)[None]
    rows = np.broadcast_to(basis.element_dofs[:, :, None], phi.shape).ravel()
    cols = np.broadcast_to(point_index[None], phi.shape).ravel()
    shape = (basis.N, n_points)
    Sx = sparse.coo_matrix(((w * (dx * nrm[0])[None]).ravel(), (rows, cols)), shape=shape)
    Sy = sparse.coo_matrix(((w * (dy * nrm[1])[None]).ravel(), (rows, cols)), shape=shape)
    return Sx.tocsr(), Sy.tocsr()


def pml_stretch(xi: NDArray[np.float64], thickness: float, beta0: float) -> CArray:
    """Complex stretch ``1 + i beta0 (xi / L)^2`` at depth ``xi`` >= 0 [m] into the layer."""
    return 1.0 + 1j * beta0 * (np.clip(xi, 0.0, None) / thickness) ** 2


def stretches(sm: SceneMesh, x: NDArray[np.float64], beta0: float) -> tuple[CArray, CArray]:
    """PML stretches ``(s_x, s_y)`` at points ``x`` (2, ...): 1 in the physical box."""
    x0, x1, y0, y1 = sm.scene.box
    L = max(sm.pml_thickness, 1e-300)
    xx, yy = x[0], x[1]
    sx = pml_stretch(np.maximum(x0 - xx, xx - x1), L, beta0)
    below = (y0 - yy) if not sm.scene.ground else np.zeros_like(yy)
    sy = pml_stretch(np.maximum(below, yy - y1), L, beta0)
    return sx, sy


def coefficients(sm: SceneMesh, x: NDArray[np.float64], beta0: float,
                 elements: NDArray[np.int64] | None = None) -> dict[str, CArray]:
    """``a11, a12, a22, m`` at quadrature points ``x`` (2, nel, nq) of ``elements``.

    Region labels: :data:`REGION_PML`, :data:`REGION_AIR` or the index of a medium of the
    scene; any other label is a ValueError (it would silently read as air).
    """
    region = sm.region if elements is None else sm.region[elements]
    n_media = len(sm.scene.media)
    bad = (region < REGION_PML) | (region >= n_media)
    if np.any(bad):
        raise ValueError(f"SceneMesh.region holds labels {sorted(set(region[bad].tolist()))}; "
                         f"allowed: {REGION_PML} (PML), {REGION_AIR} (air), 0..{n_media - 1} "
                         "(the scene's media)")
    reg = region[:, None] * np.ones(x.shape[2], dtype=np.int64)[None, :]
    a11 = np.ones(reg.shape, complex)
    a22 = np.ones(reg.shape, complex)
    a12 = np.zeros(reg.shape, complex)
    m = np.ones(reg.shape, complex)
    for i, med in enumerate(sm.scene.media):
        on = reg == i
        r = np.asarray(med.rho_inv, float)
        a11[on], a12[on], a22[on], m[on] = r[0, 0], r[0, 1], r[1, 1], med.kappa_inv
    pml = reg == REGION_PML
    if pml.any() and sm.pml_thickness > 0:
        sx, sy = stretches(sm, x[:, pml], beta0)
        a11[pml], a22[pml], m[pml] = sy / sx, sx / sy, sx * sy
    return dict(a11=a11, a12=a12, a22=a22, m=m)


def jump_matrix(basis_plus, basis_minus, weight: float, sm: SceneMesh | None = None,
                beta0: float = 0.0) -> sparse.csr_matrix:
    """``weight * int [u][v]`` over paired facets (two FacetBasis on the two faces).

    Inside a PML the line element is stretched: ``ds~ = |(s_x t_x, s_y t_y)| ds``
    (``t`` the facet tangent), which matters only where a plate crosses the layer.

    The quadrature points of the two faces are matched by position (a pair of
    facets may be oriented oppositely; the Gauss rule is symmetric, so a
    reversed facet is a reversal of its point order).
    """
    xp = np.asarray(basis_plus.global_coordinates())  # (2, nf, nq)
    xm = np.asarray(basis_minus.global_coordinates())
    same = np.abs(xp - xm).max(axis=(0, 2))
    flip = np.abs(xp - xm[:, :, ::-1]).max(axis=(0, 2)) < same
    scale = np.abs(xp).max() + 1.0
    perm = np.where(flip[:, None], np.arange(xp.shape[2])[::-1][None, :],
                    np.arange(xp.shape[2])[None, :])
    xm = np.take_along_axis(xm, perm[None], axis=2)
    if np.abs(xp - xm).max() > 1e-9 * scale:
        raise RuntimeError("plate faces do not pair up facet by facet")
    dx = basis_plus.dx.astype(complex)  # (nf, nq), identical on both faces
    if sm is not None and sm.pml_thickness > 0:
        sx, sy = stretches(sm, xp, beta0)
        nrm = np.asarray(basis_plus.normals)
        dx = dx * np.sqrt((sx * nrm[1]) ** 2 + (sy * nrm[0]) ** 2)
    vals = [np.array([np.asarray(basis_plus.basis[i][0]) for i in range(basis_plus.Nbfun)]),
            -np.take_along_axis(np.array([np.asarray(basis_minus.basis[i][0])
                                          for i in range(basis_minus.Nbfun)]),
                                np.broadcast_to(perm[None], (basis_minus.Nbfun,) + perm.shape),
                                axis=2)]
    phi = np.concatenate(vals, axis=0)  # (2 nb, nf, nq): jump basis [v]
    dofs = np.concatenate([basis_plus.element_dofs, basis_minus.element_dofs], axis=0)
    local = np.einsum("ifq,jfq,fq->ijf", phi, phi, dx) * weight
    nb = phi.shape[0]
    rows = np.broadcast_to(dofs[:, None, :], (nb, nb, dofs.shape[1]))
    cols = np.broadcast_to(dofs[None, :, :], (nb, nb, dofs.shape[1]))
    n = basis_plus.N
    return sparse.coo_matrix((local.ravel(), (rows.ravel(), cols.ravel())), shape=(n, n)).tocsr()
