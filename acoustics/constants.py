"""Material constants of air, one source for the whole package.

Air at 20 degC and 1 atm: Kinsler, Frey, Coppens & Sanders, *Fundamentals of
Acoustics*, 4th ed. (Wiley, 2000), Appendix A10: rho0 = 1.21 kg/m^3,
c0 = 343 m/s.  The bulk modulus is kappa0 = rho0 c0^2.
"""

from __future__ import annotations

RHO0: float = 1.21
"""Density of air [kg/m^3]."""
C0: float = 343.0
"""Speed of sound in air [m/s]."""
KAPPA0: float = RHO0 * C0**2
"""Adiabatic bulk modulus of air [Pa]."""

TIME_CONVENTION = "exp(-i omega t)"
"""Harmonic time dependence of every complex field in this package."""


def wavelength(frequency: float) -> float:
    """Wavelength in air [m] at ``frequency`` [Hz]."""
    return C0 / frequency


def wavenumber(frequency: float) -> float:
    """Wavenumber in air [rad/m] at ``frequency`` [Hz]."""
    import math

    return 2.0 * math.pi * frequency / C0
