"""The cloak design study (cases/cloak_design.toml, quick settings): its best design is
recomputed on another mesh through the public solve_frequency route, and scored out of
sample; our own numbers are regression pins (tests/data/pins.json)."""

import json
import tomllib
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from acoustics import solve_frequency
from acoustics.cloak import CloakSpec, SceneLayout, cloak_scene, derive_design, object_scene
from tests.pins import pin

CASE = Path(__file__).resolve().parents[2] / "cases" / "cloak_design.toml"


@pytest.fixture(scope="module")
def study(quick_runs):
    out = quick_runs.run_dir(CASE.stem)  # the session's quick run (tests/conftest.py)
    summary = json.loads((out / "summary.json").read_text())
    ds = xr.open_dataset(out / "result.nc", engine="h5netcdf")
    return out, summary, ds


def _s_from_grid(scene, ppw, h_plate, step):
    """s over the observation region from solve_frequency's grid (a second sampling of the
    field: regular box grid, not the metric's observation points)."""
    g = solve_frequency(scene, 300.0, ppw=ppw, h_plate=h_plate, grid_step=step)
    x0, x1, y0, y1 = scene.observation
    X, Y = np.meshgrid(g.x.values, g.y.values)
    inside = (Y >= y0) & (Y <= y1) & (X >= x0) & (X <= x1)
    rel = g.p_relative.values[inside]
    refl = (g.p_background - g.p_incident).values[inside]
    return float(np.linalg.norm(rel) / np.linalg.norm(refl))


def test_best_design_recomputed_independently(study):
    """The best design rebuilt from its spec and solved on a different mesh (ppw 12 and a
    finer plate mesh, against the study's ppw 8) through the public solve_frequency route,
    s sampled on a regular grid instead of the metric's observation points."""
    _, s, _ = study
    params = tomllib.loads(CASE.read_text())["params"]
    names = {f.name for f in fields(CloakSpec)}
    spec = CloakSpec(**{k: v for k, v in s["best_spec"].items() if k in names})
    design = derive_design(spec)
    lay = SceneLayout(incidence=np.deg2rad(params["incidence_deg"]))
    assert s["ppw"] != 12.0
    so = _s_from_grid(object_scene(design, lay), 12.0, 0.02, 0.05)
    sc = _s_from_grid(cloak_scene(design, lay, "impedance"), 12.0, 0.02, 0.05)
    # other mesh (the study's ppw 8 -> 10 change is 0.5 %) and other sampling: a few per cent
    assert so == pytest.approx(s["best_s_object"], rel=0.03)
    assert sc == pytest.approx(s["best_s_cloak"], rel=0.03)
    assert sc / so == pytest.approx(s["best_ratio"], rel=0.04)
    assert design.cmap.H1 == pytest.approx(s["best_object_height_m"], rel=1e-12)


def test_design_study_headline(study):
    out, s, ds = study
    # regression pins of our own output (tests/data/pins.json), not validation: the
    # paper-geometry reference and the tuned design at the point it was tuned for
    assert s["reference_ratio"] == pin("cloak_design.quick.reference_ratio")
    assert s["best_ratio"] == pin("cloak_design.quick.best_ratio")
    assert s["best_stage"].startswith("candidate")
    # scored against the fixed paper-geometry object, the design's cloak is compared with
    # the larger object's scattering: the ratio is the cloak's s over the reference's
    assert s["best_ratio_vs_paper_object"] == pytest.approx(
        s["best_s_cloak"] / s["reference_s_object"], rel=1e-12)
    # out of sample (quick: the corners of 250..350 Hz x 35..55 deg) the tuned point's ratio
    # does not hold: the band's worst case is well above it
    assert s["oos_frequencies_hz"] == [250.0, 350.0] and s["oos_incidences_deg"] == [35.0, 55.0]
    for name in ("best", "robust_best"):
        assert s[f"{name}_oos_worst"] >= s[f"{name}_oos_mean"] > 0
        assert s[f"{name}_oos_worst"] > s[f"{name}_ratio"]
    # ... for an object of nearly the paper's size (H1 0.728 m vs 0.754 m)
    assert s["best_object_height_m"] >= 0.95 * s["reference_object_height_m"]
    # robustness sweep: its 300 Hz / 45 deg entry is the same number
    assert s["robust_ratio_at_f0"] == pytest.approx(s["best_ratio"], rel=0.02)
    assert s["robust_ratio_max"] >= s["robust_ratio_at_f0"] >= s["robust_ratio_min"]
    # the point optimum is fragile: it is not <= 0.3 over the band (quick: 280, 300 Hz x
    # 40, 45 deg; full 280..320 x 40..50: 0.26..0.61), and no candidate's worst case is
    # (the band of the quick run is a subset of the full band, so this implies the full one)
    assert s["robust_ratio_max"] > 0.3
    assert s["robust_best_reaches_target"] is False
    assert s["robust_best_worst"] == pytest.approx(float(ds.robust_best_ratio.max()))
    # every design the case accepts keeps the object above 0.7 of the paper's
    assert min(s["candidate_object_height_m"]) >= 0.7 * s["reference_object_height_m"]
    # mesh convergence of the best design (quick: ppw 8 -> 10; full 10 -> 14 -> 18: 0.6 %)
    assert s["mesh_change_ratio"] < 0.02
    assert s["n_failed"] == len(s["failures"])
    assert s["residual_max"] < 1e-10
    assert np.isfinite(ds.map_ratio.values).all()
    for fig in ("design_map", "best_fields", "candidates"):
        assert (out / "figures" / f"{fig}.png").is_file()


# --- combined search (cases/cloak_design_search.toml, acoustics.design_search) -------------

SEARCH = CASE.parent / "cloak_design_search.toml"


@pytest.fixture(scope="module")
def search(quick_runs):
    out = quick_runs.run_dir(SEARCH.stem)  # the session's quick run (tests/conftest.py)
    return out, json.loads((out / "summary.json").read_text()), xr.open_dataset(
        out / "result.nc", engine="h5netcdf")


def test_search_band_entry_is_the_point_solve(search):
    """The search reads its point objective from the band sweep (one mesh for the highest
    band frequency, sweep factorisations); a single 300 Hz solve of the same design on its
    own mesh (design_study.evaluate_design, the map's route) gives the same ratio."""
    from acoustics.design_search import DesignSearchParams, _spec
    from acoustics.design_study import evaluate_design
    from origami_core.cases import load_case, parse_params

    _, s, _ = search
    p = parse_params(DesignSearchParams, load_case(SEARCH).params)
    x = {k: s[f"best_point_{k}"] for k in ("t", "hole_diameter", "hole_pitch", "member_scale")}
    spec, _ = _spec(p, x)
    r = evaluate_design(p, p.layout(), p.options(True), "impedance", t=spec.t,
                        hole_diameter=spec.hole_diameter, hole_pitch=spec.hole_pitch,
                        member_c=spec.member_c)
    # different meshes (300 vs 320 Hz sizing) of the same scenes: well within 2 %
    assert r["s_object"] == pytest.approx(s["best_point_s_object"], rel=0.02)
    assert r["ratio"] == pytest.approx(s["best_point_point"], rel=0.02)
    assert r["object_height_m"] == pytest.approx(s["best_point_object_height_m"], rel=1e-12)


def test_search_quick_run(search):
    out, s, ds = search
    # the exclusion threshold is 0.7 of the paper-geometry object (H1 = 0.754 m, docs)
    assert s["reference_object_height_m"] == pytest.approx(0.754, abs=0.001)
    assert s["min_object_height_m"] == pytest.approx(0.7 * s["reference_object_height_m"])
    # quick: one grid point, each refinement its start plus one new design
    assert s["n_grid_solved"] == 1 and s["n_refine"] == {"point": 2, "worst": 2}
    assert s["n_solved"] == 3 and s["n_failed"] == 0
    start = ds.refine_point.sel(refine="point").values[0]
    assert start == pytest.approx(float(np.nanmin(ds.grid_point.values)))
    assert s["best_point_point"] == pytest.approx(float(np.nanmin(ds.refine_point.values)))
    assert s["best_worst_worst"] <= s["grid_best_worst"]
    assert s["best_point_object_height_m"] >= s["min_object_height_m"]
    assert s["residual_max"] < 1e-10
    assert (out / "figures" / "search.png").is_file()


def test_pitch_enters_through_the_inertance():
    """Hole diameter and pitch enter the impedance plate model only through the unit-cell
    inertance ell (and the porosity in kappa, t (1 - phi): < 0.1 % here): at the same
    triangle, 6 mm holes at 4 cm and the hole at 6 cm with the same FEM ell give the same
    s_cloak; the same 6 mm hole at 6 cm (a different ell) does not."""
    from scipy.optimize import brentq

    from acoustics.design_study import DesignStudyParams, evaluate_design
    from acoustics.evaluate import ObjectCache
    from acoustics.unitcell import plate_cell

    p = DesignStudyParams(a=0.025, clearance=0.005)
    t = 0.001
    ell0 = plate_cell("hole", p.d, t, 0.006, 0.04).ell
    dh = brentq(lambda x: plate_cell("hole", p.d, t, x, 0.06).ell - ell0, 0.004, 0.02,
                xtol=1e-7)
    c = derive_design(p.spec(t=t, hole_diameter=0.006, hole_pitch=0.04),
                      build_stack=False).info["c"]
    lay, opts, cache = p.layout(), p.options(True), ObjectCache()  # one triangle: one solve
    base, same, other = (evaluate_design(p, lay, opts, t=t, hole_diameter=h, hole_pitch=P,
                                         member_c=c, cache=cache)
                         for h, P in ((0.006, 0.04), (dh, 0.06), (0.006, 0.06)))
    assert len(cache) == 1
    assert same["s_cloak"] == pytest.approx(base["s_cloak"], rel=2e-3)
    assert abs(other["s_cloak"] / base["s_cloak"] - 1) > 0.05
