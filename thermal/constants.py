"""Physical constants and the paper's heat-shield data: one source for each number.

References
----------
* CODATA 2018 (Tiesinga et al., Rev. Mod. Phys. 93, 025010, 2021): the
  Stefan-Boltzmann constant 5.670374419e-8 W m^-2 K^-4 (exact in the 2019 SI).
* Tu & Filipov, "Multi-layered spaced origami", Sec. "Adjustable heat shield",
  Eq. Thermal_R: sigma = 5.7e-8 (rounded), A = 249.75 m^2, d = 0.4 m,
  w = 0.5 m, t = 1 mm, eps = 0.05, k = 237 W/m/K (aluminium), T1 = 383 K,
  T2 = 36 K.  The paper's k = 237 W/m/K is pure aluminium at 300 K
  (Incropera & DeWitt, Fundamentals of Heat and Mass Transfer, Table A.1).
* Density of aluminium 2700 kg/m^3 (Incropera & DeWitt, Table A.1, pure Al:
  2702 kg/m^3; 6061: 2700 kg/m^3), used only for the link mass in trade studies.
"""

from __future__ import annotations

__all__ = [
    "SIGMA",
    "SIGMA_PAPER",
    "PAPER_SHIELD",
    "ALUMINIUM_DENSITY",
    "T_SPACE",
]

SIGMA = 5.670374419e-8
"""Stefan-Boltzmann constant [W m^-2 K^-4] (CODATA 2018)."""

SIGMA_PAPER = 5.7e-8
"""The rounded Stefan-Boltzmann constant the paper substitutes into Eq. Thermal_R."""

ALUMINIUM_DENSITY = 2700.0
"""Density of aluminium [kg m^-3] (Incropera & DeWitt, Table A.1)."""

T_SPACE = 2.7
"""Temperature of the deep-space background [K] (cosmic microwave background, 2.725 K)."""

PAPER_SHIELD = dict(
    area=249.75,  # m^2, area of one sheet
    link_length=0.4,  # m, d
    link_width=0.5,  # m, w
    link_thickness=1e-3,  # m, t
    emissivity=0.05,  # aluminium
    conductivity=237.0,  # W/m/K, aluminium
    T_hot=383.0,  # K, sun side
    T_cold=36.0,  # K, instrument side
    sigma=SIGMA_PAPER,
)
"""The substitution of the paper's Sec. "Adjustable heat shield" into Eq. Thermal_R."""
