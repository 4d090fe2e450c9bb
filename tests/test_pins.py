"""Regression pins that need no case run (the others sit in the case tests): see
tests/data/pins.json.  These catch changes; they do not validate against the paper."""

import numpy as np

from origami_core import MiuraCell
from origami_core.mechanics.stiffness import eta_sweep, isotropic_point
from tests.pins import PINS, pin


def test_pins_file_names_its_pins():
    for name, p in PINS.items():
        assert {"value", "rel", "source"} <= set(p), name
        assert 0 < p["rel"] <= 1e-2, f"{name}: a pin is tight, not a tolerance"


def test_stiffness_eta_star_and_K_star_pins():
    cell = MiuraCell(0.04, 0.04, np.deg2rad(60))
    eta = np.deg2rad(np.arange(55.0, 72.0, 1.0))
    C = eta_sweep(cell, eta, np.deg2rad(45.0), 0.02)
    ip = isotropic_point(eta, 1 / C[:, 0, 0], 1 / C[:, 1, 1])
    assert np.rad2deg(ip.eta) == pin("stiffness.eta_star_deg_1deg_grid")
    assert ip.K == pin("stiffness.K_star_N_per_m_1deg_grid")
