"""The cloak design study (cases/cloak_design.toml, quick settings): its best design is
recomputed independently through the public solve_frequency route."""

import json
import tomllib
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from acoustics import solve_frequency
from acoustics.cloak import CloakSpec, SceneLayout, cloak_scene, derive_design, object_scene
from origami_core.runner import run_case

CASE = Path(__file__).resolve().parents[2] / "cases" / "cloak_design.toml"


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = run_case(CASE, out=tmp_path_factory.mktemp("design"), quick=True, progress=False)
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
    _, s, _ = study
    params = tomllib.loads(CASE.read_text())["params"]
    names = {f.name for f in fields(CloakSpec)}
    spec = CloakSpec(**{k: v for k, v in s["best_spec"].items() if k in names})
    design = derive_design(spec)
    lay = SceneLayout(incidence=np.deg2rad(params["incidence_deg"]))
    so = _s_from_grid(object_scene(design, lay), s["ppw"], 0.025, 0.05)
    sc = _s_from_grid(cloak_scene(design, lay, "impedance"), s["ppw"], 0.025, 0.05)
    # same mesh and solve, different sampling of the observation region: a few per cent
    assert so == pytest.approx(s["best_s_object"], rel=0.03)
    assert sc == pytest.approx(s["best_s_cloak"], rel=0.03)
    assert sc / so == pytest.approx(s["best_ratio"], rel=0.04)
    assert design.cmap.H1 == pytest.approx(s["best_object_height_m"], rel=1e-12)


def test_design_study_headline(study):
    out, s, ds = study
    # the paper-geometry reference reproduces the acoustic_cloak result (0.48 at ppw 10;
    # docs/acoustics.md): the study's reference is the same design, not a new one
    assert s["reference_ratio"] == pytest.approx(0.476, abs=0.02)
    # documented headline (docs/acoustics.md, "Design study"): finer Miura panels that fill
    # the layers' chords bring the ratio from 0.48 to ~0.35 at the same object size; the
    # 0.3 target is NOT reached by any design of the study
    assert s["best_ratio"] < 0.8 * s["reference_ratio"]
    assert 0.3 < s["best_ratio"] < 0.4
    assert s["best_reaches_target"] is False
    assert s["best_object_height_m"] >= 0.95 * s["reference_object_height_m"]
    # robustness sweep: its 300 Hz / 45 deg entry (on the 320 Hz mesh) is the same number
    assert s["robust_ratio_at_f0"] == pytest.approx(s["best_ratio"], rel=0.05)
    assert s["robust_ratio_max"] >= s["robust_ratio_at_f0"] >= s["robust_ratio_min"]
    # mesh convergence of the best design (quick: ppw 8 -> 10)
    assert s["mesh_change_ratio"] < 0.05
    assert s["n_failed"] == len(s["failures"])
    assert s["residual_max"] < 1e-10
    assert np.isfinite(ds.map_ratio.values).all()
    for fig in ("design_map", "best_fields"):
        assert (out / "figures" / f"{fig}.png").is_file()
