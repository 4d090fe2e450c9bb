"""One vocabulary in every output Dataset: angle coordinates in degrees, CF unit strings.

The cheap pipelines build their quick Datasets here, in-process and without drawing
figures; the acoustics Datasets are checked where tests/acoustics/test_cases.py runs
those cases anyway; the mechanics cases are slow.
"""

import importlib
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from origami_core.cases import load_case, parse_params
from origami_core.pipeline import RunContext
from origami_core.runner import get_pipeline
from tests.vocabulary import check_vocabulary, vocabulary_errors

CASES = Path(__file__).resolve().parents[2] / "cases"
FIGURE_MODULES = ("origami_core.figures", "thermal.figures", "origami_core.mechanics.figures")


@pytest.fixture
def no_figures(monkeypatch):
    """Figure functions return None: the test reads the Dataset only."""
    for name in FIGURE_MODULES:
        mod = importlib.import_module(name)
        for fn in mod.__all__:
            if fn.endswith("_figure"):
                monkeypatch.setattr(mod, fn, lambda *a, **k: None)


# smaller maps than quick (the names and units do not depend on the sizes)
SMALLER = {"basic_assembly": dict(n_theta=7, n_eta=7, n_d=3, n_gamma=3, eta_paths_deg=[60.0],
                                  design_d_ratios=[1.0],
                                  design_gamma_bounds_deg=[30.0, 90.0])}


def _dataset(case: str) -> xr.Dataset:
    c = load_case(CASES / f"{case}.toml")
    pipe = get_pipeline(c.pipeline)
    params = parse_params(pipe.Params, {**c.params, **SMALLER.get(case, {})})
    return pipe.run(params, RunContext(quick=True, progress=False, figures=False)).dataset


@pytest.mark.parametrize("case", [
    "basic_assembly", "heat_shield", "heat_shield_trade",
    pytest.param("stiffness", marks=pytest.mark.slow),
    pytest.param("folding_paths", marks=pytest.mark.slow),
])
def test_result_dataset_vocabulary(case, no_figures):
    check_vocabulary(_dataset(case))


def test_kinematics_grid_vocabulary():
    c = load_case(CASES / "design_sweep.toml")
    pipe = get_pipeline(c.pipeline)
    params = parse_params(pipe.Params, dict(c.params))
    grid = {"eta_deg": [30.0, 60.0], "d": [0.01, 0.02], "gamma_deg": [45.0, 60.0]}
    check_vocabulary(pipe.run_grid(params, grid, RunContext(quick=True, progress=False)))


def test_the_check_finds_each_breach():
    ds = xr.Dataset(
        {"K": ("incidence", np.ones(2), {"units": "N/m"}),
         "R": ("incidence", np.ones(2), {"units": "m^2 K W-1"}),
         "ratio": ("incidence", np.ones(2), {"units": ""}),
         "theta_path": ("incidence", np.ones(2), {"units": "rad"}),
         "K_star_gamma": ("incidence", np.ones(2), {"units": "N m-1"})},
        coords={"incidence": ("incidence", np.zeros(2), {"units": "rad"}),
                "label": ("incidence", ["a", "b"], {"units": ""})})
    errors = vocabulary_errors(ds)
    assert len(errors) == 5, errors
    for name in ("'incidence'", "'K'", "'R'", "'ratio'", "'theta_path'"):
        assert any(name in e for e in errors), name
