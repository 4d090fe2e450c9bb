"""The case files run (quick settings) and give their headline values."""

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from origami_core.cases import CaseError
from origami_core.runner import run_case
from thermal.claims import eq_thermal_r

CASES = Path(__file__).resolve().parents[2] / "cases"


@pytest.fixture(scope="module")
def shield(quick_runs):
    run = quick_runs.run_dir("heat_shield")  # the session's quick run (tests/conftest.py)
    return run, json.loads((run / "summary.json").read_text())


@pytest.fixture(scope="module")
def trade(quick_runs):
    run = quick_runs.run_dir("heat_shield_trade")  # the session's quick run (tests/conftest.py)
    return run, json.loads((run / "summary.json").read_text())


def test_heat_shield_headline_values(shield):
    run, s = shield
    # layer counts are read from the Stack states
    assert s["N_deployed"] == 7 and s["N_swayed"] == 5 and s["n_links_per_gap"] == 3
    # Eq. Thermal_R with the printed inputs (our evaluation; the paper prints no R)
    assert s["R_deployed_m2K_per_W"] == pytest.approx(eq_thermal_r(7, 3)[0], rel=1e-9)
    assert s["R_swayed_m2K_per_W"] == pytest.approx(eq_thermal_r(5, 3)[0], rel=1e-9)
    assert s["R_solver_vs_paper_max_rel_diff"] < 1e-10
    # heat load Q = q A = (T1 - T2) A / R
    assert s["Q_deployed_W"] == pytest.approx(347.0 * 249.75 / 63.706, rel=1e-4)
    # link share at n = 3, 12, 48 (hand values in test_paper.py)
    for key, pct in (("link_share_n3", 3.78), ("link_share_n12", 13.57),
                     ("link_share_n48", 38.59)):
        assert 100 * s[key] == pytest.approx(pct, abs=0.005)
    T = s["T_layers_swayed_K"]
    assert T[0] == 383.0 and T[4] == T[5] == T[6] == 36.0  # merged layers share T2
    # a 36 K cold side is not passive without rims: radiating to space it sits far above 36 K
    assert s["T_cold_passive_infinite_K"] > 80.0
    assert s["T_cold_passive_finite_K"] < s["T_cold_passive_infinite_K"]
    assert s["view_factor_disc"] > s["view_factor_mc"] > s["view_factor_edge"] > 0.9
    ds = xr.open_dataset(run / "result.nc", engine="h5netcdf")
    assert ds.T.dims == ("model", "state", "layer") and ds.T.attrs["units"] == "K"
    assert "newton_iterations_max" in ds.attrs and "solve_wall_time_s" in ds.attrs
    assert not any(np.isnan(ds[v]).any() for v in ds.data_vars if ds[v].dtype.kind == "f")
    assert {p.name for p in (run / "figures").iterdir()} == {
        "layer_temperatures.png", "contact_conductance.png", "states.png"}


def test_trade_headline_values(trade):
    run, s = trade
    assert s["R_paper_N7_n3"] == pytest.approx(eq_thermal_r(7, 3)[0], rel=1e-9)
    assert s["R_paper_N5_n3"] == pytest.approx(eq_thermal_r(5, 3)[0], rel=1e-9)
    assert s["R_paper_max_linear_deviation"] < 1e-12
    assert s["n_sway_states"] == 63
    # the swayed 7-layer states with equal open-layer counts differ only through h_c
    assert 0 < s["R_sway_same_N_max_rel_spread"] < 0.05
    ds = xr.open_dataset(run / "result.nc", engine="h5netcdf")
    assert set(ds.R_paper.dims) == {"state", "n"} and ds.R_paper_deployed.dims == ("N", "n")
    # the deployed grid is linear in N - 1 and falls with n
    R = ds.R_paper_deployed.values
    assert np.all(np.diff(R, axis=0) > 0) and np.all(np.diff(R, axis=1) < 0)
    assert np.all(np.isfinite(ds.R_coupled.values))
    assert {p.name for p in (run / "figures").iterdir()} == {
        "R_vs_N.png", "R_vs_n.png", "pareto.png", "sway_states.png"}


def test_bad_case_values(tmp_path):
    bad = tmp_path / "bad.toml"
    src = (CASES / "heat_shield.toml").read_text()
    for old, new, msg in (("n_layers = 7", "n_layers = 1", "n_layers"),
                          ("T_cold = 36.0", "T_cold = 400.0", "T_cold"),
                          ("emissivity = 0.05", "emissivity = 1.5", "emissivity"),
                          ("swayed_gaps = 2", "swayed_gaps = 6", "swayed_gaps"),
                          ("link_length = 0.4", "link_length = -0.4", "link_length"),
                          ("n_layers = 7", "n_layers = 7.5", "n_layers")):
        bad.write_text(src.replace(old, new))
        with pytest.raises(CaseError, match=msg):
            run_case(bad, out=tmp_path / "runs", quick=True, progress=False)
