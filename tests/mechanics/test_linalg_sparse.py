"""The optional sparse direct routes (METIS nested dissection + SuperLU, MKL PARDISO)
against SuperLU on a multi-layer stack tangent; skipped where not installed."""

import numpy as np
import pytest

from origami_core import Link, MiuraCell
from origami_core.mechanics import SingularStiffnessError, mesh_stack, mgdcm
from origami_core.mechanics.folding import folding_setup
from origami_core.mechanics.linalg import factorize, factorize_data, sparse_route
from origami_core.stack import Stack

CELL = MiuraCell(0.04, 0.04, np.deg2rad(60))
NEEDS = {"superlu-nd": "pymetis", "pardiso": "pypardiso"}


@pytest.fixture(scope="module")
def stack_tangent():
    """Two layers of 3 x 3 cells with staggered links, 5 deg pre-fold (the paper's set-up)."""
    s = folding_setup(Stack.uniform(CELL, Link(np.deg2rad(60), 0.02), 2, 6, 6),
                      theta0=np.deg2rad(5.0))
    M = s.mesh.model
    _, data, asm = M.force_and_tangent_data(M.X0, s.free)
    return s, data, asm


@pytest.mark.parametrize("method", ["superlu-nd", "pardiso"])
def test_sparse_route_agrees_with_superlu(stack_tangent, method):
    pytest.importorskip(NEEDS[method])
    _, data, asm = stack_tangent
    K = asm.csc(data)
    b = np.random.default_rng(3).standard_normal((K.shape[0], 2))
    ref = factorize_data(asm, data, method="superlu").solve(b)
    for _ in range(2):  # the second reuses the ordering / PARDISO's symbolic analysis
        fac = factorize_data(asm, data, method=method, reuse_buffer="t")
        x = fac.solve(b)
        assert fac.method == method
        assert np.abs(x - ref).max() <= 1e-10 * np.abs(ref).max()
        assert np.linalg.norm(K @ x - b) <= 1e-10 * np.linalg.norm(b)
    if method == "pardiso":
        assert fac.positive_definite  # a stable stress-free state: no negative pivots
        neg = factorize_data(asm, -data, method=method, reuse_buffer="n")
        assert neg.positive_definite is False  # inertia: every pivot negative
        assert np.allclose(neg.solve(b), -ref, rtol=0, atol=1e-10 * np.abs(ref).max())
        # the two slots share one symbolic analysis but keep their own numeric factors
        assert np.abs(fac.solve(b) - ref).max() <= 1e-10 * np.abs(ref).max()


@pytest.mark.parametrize("method", ["superlu-nd", "pardiso"])
def test_sparse_route_refuses_a_mechanism(method):
    pytest.importorskip(NEEDS[method])
    m = mesh_stack(Stack.basic_assembly(CELL, Link(np.deg2rad(60), 0.02)), np.deg2rad(30))
    free = np.ones(m.model.n_dof, bool)
    _, data, asm = m.model.force_and_tangent_data(m.model.X0, free, geometric=False)
    with pytest.raises(SingularStiffnessError, match="not constrained"):
        factorize_data(asm, data, method=method)


@pytest.mark.parametrize("method", ["superlu-nd", "pardiso"])
def test_mgdcm_path_is_the_same_with_each_route(stack_tangent, method):
    pytest.importorskip(NEEDS[method])
    s = stack_tangent[0]
    runs = [mgdcm(s.mesh.model, s.free, s.load, n_steps=3, lam0=0.05, tol=1e-8, method=m)
            for m in ("banded", method)]
    assert runs[1].stats["method"] == method
    u = np.abs(runs[0].x[-1] - runs[0].x[0]).max()
    assert np.abs(runs[1].x - runs[0].x).max() <= 1e-6 * u
    assert np.allclose(runs[1].lam, runs[0].lam, rtol=1e-6)


def test_sparse_route_is_an_installed_one():
    route = sparse_route()
    assert route in ("pardiso", "superlu-nd", "superlu")
    if route != "superlu":
        pytest.importorskip(NEEDS[route])


def test_auto_works_without_the_optional_solvers(stack_tangent, monkeypatch):
    """With neither pymetis nor pypardiso, "auto" uses banded / SuperLU as before."""
    import origami_core.mechanics.linalg as la

    monkeypatch.setattr(la, "_OPTIONAL", {"metis": False, "pardiso": False})
    assert la.sparse_route() == "superlu"
    _, data, asm = stack_tangent
    asm2 = type(asm).__new__(type(asm))
    asm2.__dict__.update({k: v for k, v in asm.__dict__.items() if k != "_layouts"})
    lay = la._Layouts(asm2)
    monkeypatch.setattr(la, "PROBE_FLOPS", 0.0)  # force the probe on this small pattern
    lay.choice = None
    asm2._layouts = lay
    fac = la.factorize_data(asm2, data)
    assert set(lay.probe_s) == {"banded", "superlu"}
    assert fac.method in ("banded-cholesky", "superlu")


def test_auto_skips_the_banded_probe_where_pardiso_counts_far_fewer_flops(stack_tangent,
                                                                         monkeypatch):
    pytest.importorskip("pypardiso")
    import origami_core.mechanics.linalg as la

    _, data, asm = stack_tangent
    for ratio, expect in ((0.0, set()), (1e30, {"banded", "pardiso"})):
        asm2 = type(asm).__new__(type(asm))
        asm2.__dict__.update({k: v for k, v in asm.__dict__.items() if k != "_layouts"})
        asm2._layouts = la._Layouts(asm2)
        monkeypatch.setattr(la, "PROBE_FLOPS", 0.0)  # force the probe on this small pattern
        monkeypatch.setattr(la, "PROBE_SKIP_RATIO", ratio)
        fac = la.factorize_data(asm2, data, reuse_buffer="p")
        assert set(asm2._layouts.probe_s) == expect
        if not expect:
            assert fac.method == "pardiso" and asm2._layouts.choice == "pardiso"


def _stack_system(n_layers: int, n_cells: int):
    s = folding_setup(Stack.uniform(CELL, Link(np.deg2rad(60), 0.02), n_layers, 2 * n_cells,
                                    2 * n_cells), theta0=np.deg2rad(5.0))
    M = s.mesh.model
    _, data, asm = M.force_and_tangent_data(M.X0, s.free)
    b = np.random.default_rng(0).standard_normal((asm.n_free, 2))
    return data, asm, b


def _routes_agree_after_refinement(data, asm, b):
    """Every installed route, refined once (extended-precision residual), within 1e-10
    (max norm, relative to max |x|) of SuperLU refined once; returns the unrefined spread."""
    if np.finfo(np.longdouble).nmant < 63:  # long double = double: no extended residual
        pytest.skip("np.longdouble has no extended precision on this platform")
    ref = factorize_data(asm, data, method="superlu").solve(b, refine=1)
    spread = 0.0
    for method in ("banded", "superlu-nd", "pardiso"):
        if method in NEEDS:
            try:
                __import__(NEEDS[method])
            except ImportError:
                continue
        fac = factorize_data(asm, data, method=method, reuse_buffer="r")
        assert fac.method.startswith(method)
        spread = max(spread, np.abs(fac.solve(b) - ref).max() / np.abs(ref).max())
        x = fac.solve(b, refine=1)
        assert np.abs(x - ref).max() <= 1e-10 * np.abs(ref).max(), method
    return spread


def test_refined_sparse_routes_agree_to_1e_10_on_a_two_layer_stack():
    """2 layers of 10 x 10 cells (5,040 free DOF): unrefined, the routes differ by ~1e-9
    (cond(K) eps; their residuals sit at the rounding floor), refined within 1e-10."""
    data, asm, b = _stack_system(2, 10)
    _routes_agree_after_refinement(data, asm, b)


@pytest.mark.slow
def test_refined_sparse_routes_agree_to_1e_10_on_the_seven_layer_tangent():
    """The issue's 7-layer tangent (23,655 free DOF, 848k nonzeros; SuperLU alone ~7 s)."""
    data, asm, b = _stack_system(7, 10)
    assert asm.n_free == 23655
    spread = _routes_agree_after_refinement(data, asm, b)
    assert spread > 1e-10  # without refinement they do not agree (3e-9 measured)


def test_refinement_is_validated_and_needs_the_matrix():
    from origami_core.mechanics.linalg import Factorization
    from origami_core.validation import ParameterError

    data, asm, b = _stack_system(1, 2)
    fac = factorize_data(asm, data, method="banded")
    with pytest.raises(ParameterError, match="refine"):
        fac.solve(b, refine=-1)
    with pytest.raises(ValueError, match="no matrix"):
        Factorization("x", lambda r: r, None).solve(b, refine=1)
    K = asm.csc(data)
    x = factorize(K).solve(b, refine=2)  # the plain sparse route refines on K itself
    assert np.linalg.norm(K @ x - b) <= 1e-12 * np.linalg.norm(K @ x) + 1e-12
