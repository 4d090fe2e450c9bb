"""The three acoustics cases run end to end (quick settings) and give physical headlines."""

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from tests.vocabulary import check_vocabulary

CASES = Path(__file__).resolve().parents[2] / "cases"


def _run(name, quick_runs):
    """The case's quick run from the session's reproduction (tests/conftest.py)."""
    out = quick_runs.run_dir(name)
    summary = json.loads((out / "summary.json").read_text())
    ds = xr.open_dataset(out / "result.nc", engine="h5netcdf")
    return out, summary, ds


@pytest.fixture(scope="module")
def cloak(quick_runs):
    return _run("acoustic_cloak", quick_runs)


def test_acoustic_cloak_headlines(cloak):
    out, s, ds = cloak
    # the ideal transformation medium cancels the object's scattering (validates map + FEM)
    assert s["s_ideal"] < 0.01 * s["s_object"]
    # the realisable plate cloak helps but is not "near perfect" (impedance mismatch)
    assert s["s_cloak"] < s["s_object"]
    assert 0.3 < s["ratio_cloak_object"] < 0.7
    # a 2-D slit of the hole's diameter has far less inertance: a much worse cloak
    assert s["hole_over_slit_inertance"] > 5
    assert s["s_cloak_impedance_slit"] > 2 * s["s_cloak_impedance"]
    # rigid plates (no holes) do not cloak either
    assert s["s_cloak_rigid"] > s["s_cloak_impedance"]
    # the paper's geometry as placed from the Stack cross-section
    assert s["plate_tilt_deg"] == pytest.approx(23.1, abs=1e-9)
    assert s["plate_spacing_m"] == pytest.approx(0.05, abs=1e-12)
    assert s["n_links"] == 80 and s["n_sheets"] == 9
    # impedance mismatch of the matched design (PAPER_NOTES: kappa ~ 0.4 kappa0 asked)
    assert s["required_kappa_ratio"] == pytest.approx(0.39, abs=0.02)
    assert s["impedance_ratio"] > 2
    for fig in ("fields", "geometry", "models", "design_scan"):
        assert (out / "figures" / f"{fig}.png").is_file()
    assert set(ds.scene.values) == {"ground", "object", "cloak", "ideal"}
    assert np.isfinite(ds.s_model.values).all()
    check_vocabulary(ds)
    assert s["residual_impedance"] < 1e-10


SCORE_KEYS = ("s_object", "s_cloak", "ratio_reading2d", "band_mean_ratio_reading2d",
              "band_worst_ratio_reading2d", "band_mean_ratio", "band_worst_ratio",
              "specular_ratio", "backscatter_ratio", "echo_reduction_dB")


def test_acoustic_cloak_scores(cloak):
    """The issue's summary keys, the detector scores' identities and both cloaks."""
    out, s, ds = cloak
    missing = [k for k in SCORE_KEYS if k not in s]
    assert not missing
    assert all(np.isfinite(s[k]) for k in SCORE_KEYS)
    # the sectors partition the observation region: their s add up in squares
    assert s["s_object_specular"] ** 2 + s["s_object_backscatter"] ** 2 == pytest.approx(
        s["s_object"] ** 2, rel=1e-9)
    assert s["specular_ratio"] == pytest.approx(s["s_cloak_specular"] / s["s_object_specular"])
    assert s["echo_reduction_dB"] == pytest.approx(
        20 * np.log10(s["echo_object"] / s["echo_cloak"]))
    # the band holds the 300 Hz point's neighbourhood: worst >= mean >= best
    assert s["band_worst_ratio"] >= s["band_mean_ratio"] >= s["band_best_ratio"] > 0
    assert s["band_frequencies_hz"][0] == 250.0 and s["band_frequencies_hz"][-1] == 350.0
    # the ideal medium is invisible to every detector score too
    assert s["detector_models"]["ideal"]["specular_ratio"] < 0.01
    assert s["detector_models"]["ideal"]["backscatter_ratio"] < 0.01
    # the 2-D reading: the slit-matched triangle (A = 2.10 -> c = 0.750, issue 14)
    assert s["reading2d_design"]["c"] == pytest.approx(0.750, abs=0.005)
    assert len(s["reading2d_ratio_vs_thickness"]) == len(s["reading2d_thickness_m"]) >= 2
    # the far-field pattern of the ground is zero (exact flat-ground background)
    assert np.all(ds.far_field.sel(pattern_scene="ground").values == 0)
    assert ds.band_ratio.dims == ("band_cloak", "band_frequency", "band_incidence")
    for fig in ("pattern", "sectors"):
        assert (out / "figures" / f"{fig}.png").is_file()
    check_vocabulary(ds)


def test_cloak_bandwidth(quick_runs, cloak):
    _, s, ds = _run("cloak_bandwidth", quick_runs)
    assert ds.ratio.dims == ("frequency", "incidence")
    check_vocabulary(ds)  # incidence in deg, like every angle coordinate
    assert np.isclose(ds.incidence.values, 45.0).any() and ds.incidence.attrs["units"] == "deg"
    assert 300.0 in s["frequencies_hz"] and 45.0 in s["incidence_deg"]
    # same scene and frequency as acoustic_cloak, on the sweep's 400 Hz mesh
    assert s["ratio_at_f0"] == pytest.approx(cloak[1]["ratio_cloak_object"], rel=0.03)
    # every sweep solve is certified: direct (~1e-13) or recycled (<= sweep_rtol)
    assert s["residual_max"] <= s["sweep_rtol"]
    assert np.isfinite(ds.s_cloak.values).all()
    # the one full solve at f0 on the sweep's mesh reproduces the sweep's s there
    assert s["s_cloak_one_solve"] == pytest.approx(s["s_cloak_at_f0"], rel=1e-5)


def test_cloak_deployment(quick_runs):
    _, s, ds = _run("cloak_deployment", quick_runs)
    assert s["n_invalid"] == 0
    r = s["ratio"]
    assert s["theta_deg"][0] == 0.0 and s["theta_deg"][-1] == pytest.approx(85.0)
    # the folded stack does not cloak: the paper's "only when fully deployed"
    assert r[0] < 0.7 < r[-1]
    assert ds.plate_spacing.values[0] == pytest.approx(0.05)
    check_vocabulary(ds)
    assert list(ds.theta.values) == pytest.approx(s["theta_deg"])
