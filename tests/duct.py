"""The duct of the screen tests: one plate across a duct at normal incidence.

The plate's ends run through the PML, so the exact field is 1-D: a series element
of transmission coefficient T gives ``R = 1 - T`` and the scattered field below.
Shared by the perforated-screen tests (P2 and P3/P4) and the moving-plate mass law.
"""

import numpy as np

from acoustics import scenes as sc
from acoustics.constants import wavelength
from acoustics.fields import PlaneWave
from acoustics.metrics import l2_error

HALF_HEIGHT = 0.6  # duct half-height [m]


def duct_scene(frequency: float, pml_wavelengths: float, ell: float | None,
               dynamics=None, name: str = "screen") -> tuple[sc.Scene, float]:
    """The scene with a plate (inertance ``ell`` [m], optional dynamics) across the duct at
    x = 0, and the PML thickness [m] it was built for."""
    pml = pml_wavelengths * wavelength(frequency)
    H = HALF_HEIGHT
    plate = sc.Plate(((0.0, -H - pml), (0.0, H + pml)), ell, name=name, dynamics=dynamics)
    return sc.Scene(name, (-1.5, 1.5, -H, H), incident=PlaneWave(0.0), plates=(plate,)), pml


def series_error(system, u, k: float, T: complex) -> float:
    """Relative L2 error of the scattered field ``u`` against the series element ``T``."""
    R = 1.0 - T

    def exact(x, y):
        return np.where(x < 0, R * np.exp(-1j * k * x), (T - 1.0) * np.exp(1j * k * x))

    return l2_error(system, u, exact)
