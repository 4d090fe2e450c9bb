"""Frequency sweeps against independent single-frequency solves (small mesh, seconds).

The reference is :meth:`HelmholtzSystem.solve` at each frequency: its own
SuperLU factorisation with the fill-reducing ordering, its own load vector; the
sweep shares neither (one ordering for all frequencies, loads from one batched
background sampling, Galerkin solves in a recycled subspace).
"""

import numpy as np
import pytest
from scipy import sparse

from acoustics import forms
from acoustics import scenes as sc
from acoustics.constants import wavenumber
from acoustics.fields import GaussianBeam, PlaneWave, WithImage, sample_fields
from acoustics.kwave_check import LineSources
from acoustics.metrics import cloak_metric, observation_points
from acoustics.sampling import probe_matrix
from acoustics.solve import HelmholtzSystem, SolverOptions, mesh_for
from acoustics.sweep import MatrixFamily, _Basis, anchor_indices, sweep

F_MIN, F_MAX = 200.0, 320.0
FREQS = np.linspace(F_MIN, F_MAX, 9)
ANGLES = np.deg2rad([35.0, 55.0])
RTOL = 1e-6
S_TOL = 1e-5  # stated agreement of the sweep's s with direct solves (relative)


def _scene(boundary_media=True):
    """Ground, a rigid triangle, two perforated plates and a denser anisotropic medium."""
    tri = sc.Polygon(((-0.45, 0.0), (0.45, 0.0), (0.0, 0.3)))
    plates = (sc.Plate(((-0.9, 0.25), (-0.35, 0.5)), ell=0.4, name="p1"),
              sc.Plate(((0.35, 0.5), (0.9, 0.25)), ell=0.4, name="p2"))
    media = ((sc.Medium(sc.Polygon(((-1.0, 0.55), (1.0, 0.55), (0.6, 0.8), (-0.6, 0.8))),
                        ((0.8, 0.1), (0.1, 0.5)), 1.3, name="m"),) if boundary_media else ())
    beam = GaussianBeam(ANGLES[0], 0.8)
    return sc.Scene("sweep_test", (-1.6, 1.6, 0.0, 1.5), incident=beam,
                    background=WithImage(beam), ground=True, obstacles=(tri,), media=media,
                    plates=plates, observation=(-1.2, 1.2, 0.95, 1.35))


@pytest.fixture(scope="module")
def setup():
    scene = _scene()
    o = SolverOptions(ppw=7.0, h_plate=0.08)
    system = HelmholtzSystem(mesh_for(scene, F_MAX, o), o, wavenumber(F_MIN))
    x, y = observation_points(scene.observation, 0.1)
    P, valid = probe_matrix(system, x, y)
    assert valid.all()
    bgs = [WithImage(GaussianBeam(a, 0.8)) for a in ANGLES]
    ks = wavenumber(FREQS)
    # independent reference: one full factorisation and load per frequency
    ref = np.array([[P @ system.solve(k, [bg]).u[:, 0] for bg in bgs] for k in ks])
    refl = np.array([[bg(x, y, k) - bg.field(x, y, k) for bg in bgs] for k in ks])
    return dict(system=system, P=P, bgs=bgs, ks=ks, ref=ref, refl=refl, xy=(x, y))


def _s(values, refl):
    return np.array([[cloak_metric(v, r) for v, r in zip(vk, rk, strict=True)]
                     for vk, rk in zip(values, refl, strict=True)])


@pytest.mark.parametrize("method", ["recycled", "direct"])
def test_sweep_matches_single_frequency_solves(setup, method):
    st = setup
    r = sweep(st["system"], st["ks"], st["bgs"], st["P"], method=method, rtol=RTOL)
    assert r.method == method
    assert r.values.shape == st["ref"].shape
    s_ref, s_sw = _s(st["ref"], st["refl"]), _s(r.values, st["refl"])
    assert np.all(s_ref > 0.05)  # the object scatters: s is a meaningful quantity
    if method == "direct":
        assert np.abs(s_sw - s_ref).max() < 1e-10 * s_ref.max()
        assert r.residual.max() < 1e-10
        assert r.n_factorisations == FREQS.size and r.iterations.max() == 0
    else:
        # the stated tolerance, and the certified residual of every system
        assert np.abs(s_sw / s_ref - 1).max() < S_TOL
        assert r.residual.max() <= RTOL
        err = np.linalg.norm(r.values - st["ref"], axis=2) / np.linalg.norm(st["ref"], axis=2)
        assert err.max() < 20 * RTOL
        # fewer factorisations than frequencies; the others took preconditioned iterations
        assert r.n_factorisations < FREQS.size
        off = np.setdiff1d(np.arange(FREQS.size), r.anchors)
        assert np.all(r.iterations[off] >= 1)
        assert np.all(r.iterations[r.anchors] == 0)
        assert r.basis_size > 0


def test_recycled_many_angles_against_direct_solves(setup):
    """Four incidence angles: one basis for 36 systems, every residual certified."""
    st = setup
    bgs = [WithImage(GaussianBeam(a, 0.8)) for a in np.deg2rad([30.0, 40.0, 50.0, 60.0])]
    ref = np.array([P_u.T for P_u in (st["P"] @ st["system"].solve(k, bgs).u
                                      for k in st["ks"])])
    x, y = st["xy"]
    refl = np.array([[bg(x, y, k) - bg.field(x, y, k) for bg in bgs] for k in st["ks"]])
    r = sweep(st["system"], st["ks"], bgs, st["P"], method="recycled", rtol=RTOL)
    assert r.residual.shape == (FREQS.size, 4) and r.residual.max() <= RTOL
    s_ref, s_sw = _s(ref, refl), _s(r.values, refl)
    assert np.abs(s_sw / s_ref - 1).max() < S_TOL
    err = np.linalg.norm(r.values - ref, axis=2) / np.linalg.norm(ref, axis=2)
    assert err.max() < 20 * RTOL
    # each expanded system adds at most one direction a round (fewer where compressed)
    assert 0 < r.stats["preconditioner_solves"] <= r.iterations.sum()
    assert r.stats["residual_time"] > 0
    no_compress = sweep(st["system"], st["ks"], bgs, st["P"], method="recycled", rtol=RTOL,
                        compress=0.0)
    assert no_compress.residual.max() <= RTOL
    assert no_compress.stats["preconditioner_solves"] >= r.stats["preconditioner_solves"]


@pytest.mark.parametrize("boundary", ["pml", "abc"])
@pytest.mark.parametrize("symmetric_split", [True, False])
def test_basis_blocks_equal_explicit_products(boundary, symmetric_split):
    """Galerkin blocks of the basis (lower half from the upper one and the imaginary part)
    against explicit V^H C_p V, V^H B and observe V."""
    scene = _scene(boundary_media=False)
    o = SolverOptions(ppw=6.0, h_plate=0.1, boundary=boundary)
    system = HelmholtzSystem(mesh_for(scene, F_MAX, o), o, wavenumber(F_MIN))
    terms = MatrixFamily(system.matrix_terms(), o).terms
    n = system.ndof
    rng = np.random.default_rng(3)
    B = rng.standard_normal((n, 5)) + 1j * rng.standard_normal((n, 5))
    obs = sparse.random(7, n, density=0.01, random_state=4, format="csr")
    basis = _Basis(terms, B, obs, max_size=40)
    assert basis.symmetric  # K, M, J, B are complex symmetric
    basis.symmetric = symmetric_split
    open_cols = np.array([0, 2, 3])
    for p in (6, 9, 5):  # nearly dependent second block: reorthogonalised
        Z = rng.standard_normal((n, p)) + 1j * rng.standard_normal((n, p))
        if basis.m:
            Z[:, :2] = basis.V[:, :2] + 1e-3 * Z[:, :2]
        assert basis.add(Z, open_cols) == p
    V = basis.V[:, :basis.m]
    assert np.abs(V.conj().T @ V - np.eye(basis.m)).max() < 1e-12
    for p, c in terms.items():
        G = V.conj().T @ (c @ V)
        assert np.abs(basis.G[p][:basis.m, :basis.m] - G).max() < 1e-12 * np.abs(G).max()
    VhB = V.conj().T @ B[:, open_cols]
    assert np.abs(basis.VhB[:basis.m, open_cols] - VhB).max() < 1e-12 * np.abs(VhB).max()
    np.testing.assert_allclose(basis.PV[:, :basis.m], obs @ V, atol=1e-13)


def test_recycled_fallback_still_certified(setup):
    st = setup
    # one round only: the remaining systems are factorised at their own frequency
    r = sweep(st["system"], st["ks"], st["bgs"], st["P"], method="recycled", rtol=1e-12,
              max_rounds=1, n_anchors=1)
    assert r.stats["fallback_factorisations"]
    assert r.residual.max() <= 1e-10
    np.testing.assert_allclose(r.values, st["ref"], rtol=0, atol=1e-8 * np.abs(st["ref"]).max())


def test_callable_backgrounds_and_auto(setup):
    st = setup
    r = sweep(st["system"], st["ks"][:3], lambda k: st["bgs"], st["P"])
    assert r.method == "direct"  # fewer than eight wavenumbers
    np.testing.assert_allclose(r.values, st["ref"][:3], atol=1e-9 * np.abs(st["ref"]).max())
    assert sweep(st["system"], st["ks"], st["bgs"][:1], st["P"]).method == "recycled"
    three = [WithImage(GaussianBeam(a, 0.8)) for a in np.deg2rad([30.0, 45.0, 60.0])]
    assert sweep(st["system"], st["ks"], three, st["P"]).method == "recycled"
    four = three + [WithImage(GaussianBeam(np.deg2rad(50.0), 0.8))]
    assert sweep(st["system"], st["ks"], four, st["P"]).method == "direct"
    # threads speed up the factorisations, not the projection: direct from two angles
    assert sweep(st["system"], st["ks"], st["bgs"], st["P"], workers=2).method == "direct"
    assert sweep(st["system"], st["ks"], st["bgs"][:1], st["P"], workers=2).method == "recycled"


def test_worker_threads_give_the_same_answer(setup):
    st = setup
    for method in ("direct", "recycled"):
        r1 = sweep(st["system"], st["ks"], st["bgs"], st["P"], method=method)
        r2 = sweep(st["system"], st["ks"], st["bgs"], st["P"], method=method, workers=2)
        np.testing.assert_allclose(r2.values, r1.values, rtol=0,
                                   atol=1e-12 * np.abs(r1.values).max())


def test_sweep_bad_input(setup):
    st = setup
    with pytest.raises(ValueError, match="method"):
        sweep(st["system"], st["ks"], st["bgs"], st["P"], method="gmres")
    with pytest.raises(ValueError, match="wavenumbers must be > 0"):
        sweep(st["system"], [0.0, 1.0], st["bgs"], st["P"])
    with pytest.raises(ValueError, match="rtol"):
        sweep(st["system"], st["ks"], st["bgs"], st["P"], rtol=0.5)
    with pytest.raises(ValueError, match="backgrounds is empty"):
        sweep(st["system"], st["ks"], [], st["P"])
    with pytest.raises(ValueError, match="n_anchors"):
        sweep(st["system"], st["ks"], st["bgs"], st["P"], n_anchors=99)
    with pytest.raises(ValueError, match="workers"):
        sweep(st["system"], st["ks"], st["bgs"], st["P"], workers=0)
    with pytest.raises(ValueError, match="compress"):
        sweep(st["system"], st["ks"], st["bgs"], st["P"], compress=2.0)


def test_loads_from_samples_match_the_form_assembly(setup):
    """The precomputed rigid-facet operator and media columns against scikit-fem's assembly."""
    system = setup["system"]
    k = wavenumber(270.0)
    bg = setup["bgs"][1]
    b = system.rhs(k, [bg])[:, 0]
    xq = np.asarray(system.rigid_basis.global_coordinates())
    _, gx, gy = bg.evaluate(xq[0], xq[1], k)
    ref = forms.rhs_rigid.assemble(system.rigid_basis, gx=gx, gy=gy, **system.rigid_tensor)
    x = system.basis.doflocs[:, system.media_dofs]
    pn = np.zeros(system.ndof, complex)
    pn[system.media_dofs] = bg(x[0], x[1], k)
    ref = ref - (system.K_media @ pn - k * k * (system.M_media @ pn))
    assert np.abs(b - ref).max() < 1e-12 * np.abs(ref).max()


@pytest.mark.parametrize("boundary", ["pml", "abc"])
def test_matrix_family_reuses_one_ordering(boundary):
    scene = _scene(boundary_media=False)
    o = SolverOptions(ppw=6.0, h_plate=0.1, boundary=boundary)
    system = HelmholtzSystem(mesh_for(scene, F_MAX, o), o, wavenumber(F_MIN))
    fam = MatrixFamily(system.matrix_terms(), o)
    assert set(fam.terms) == ({0, 2} if boundary == "pml" else {0, 1, 2})
    rng = np.random.default_rng(1)
    b = rng.standard_normal((system.ndof, 2)) + 0j
    for f in (F_MIN, 260.0, F_MAX):  # first call orders, the others reuse the permutation
        k = wavenumber(f)
        A = system.matrix(k)
        assert abs(fam.matrix(k) - A).max() <= 1e-13 * abs(A).max()
        u = fam.factorise(k).solve(b)
        assert np.linalg.norm(A @ u - b) < 1e-10 * np.linalg.norm(b)
    assert fam.perm is not None


def test_anchor_placement():
    ks = wavenumber(np.linspace(200, 400, 21))
    assert anchor_indices(ks, 4).tolist() == [1, 7, 13, 19]
    assert anchor_indices(ks, 1).tolist() == [10]
    assert anchor_indices(ks[:2], 5).tolist() == [0, 1]


def test_sample_fields_matches_per_frequency_evaluation():
    rng = np.random.default_rng(0)
    x, y = rng.uniform(-3, 3, 700), rng.uniform(-1, 3, 700)
    fields = [WithImage(GaussianBeam(0.6, 1.5)), PlaneWave(0.3), GaussianBeam(-0.2, 0.5),
              LineSources(np.array([[0.1, -2.0]]), np.array([1.0 + 0.5j]))]
    # uniform steps, a change of step, and a jump past 12 / waist (new wave directions)
    f = np.concatenate([np.linspace(200, 400, 11), [410.0, 430.0]])
    ks = np.append(wavenumber(f), 12.0 / 1.5 + 0.5)
    p, px, py = sample_fields(x, y, ks, fields, gradient=True)
    for i, k in enumerate(ks):
        for j, f in enumerate(fields):
            a, b, c = f.evaluate(x, y, k)
            scale = np.abs(a).max()
            assert np.abs(p[i, :, j] - a).max() < 1e-12 * scale
            assert np.abs(px[i, :, j] - b).max() < 1e-12 * k * scale
            assert np.abs(py[i, :, j] - c).max() < 1e-12 * k * scale


def test_family_pattern_keeps_each_term():
    # terms with different sparsity patterns land on the union pattern exactly
    c0 = sparse.csr_matrix(np.array([[2.0, 1.0, 0.0], [1.0, 3.0, 0.0], [0.0, 0.0, 1.0]]))
    c2 = sparse.csr_matrix(np.array([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.5], [0.0, 0.5, -1.0]]))
    fam = MatrixFamily({0: c0, 2: c2}, SolverOptions())
    k = 1.7
    np.testing.assert_array_equal(fam.matrix(k).toarray(), (c0 + k * k * c2).toarray())
