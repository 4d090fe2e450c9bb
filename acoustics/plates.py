"""Plates that move: panel mass, a bending resonance, and the panel's admittance beside the holes.

The cloak's perforated plates are rigid in the paper ("acrylic plates that act
as rigid walls") and in :mod:`acoustics.scenes` by default.  Here a plate may
also move as a whole, driven by the pressure difference across it.

*Panel.*  A panel of mass per area ``m_s = rho_s t`` [kg/m^2] on a spring (its
bending stiffness) has, with the time factor ``exp(-i omega t)``
(:data:`acoustics.constants.TIME_CONVENTION`) and normal velocity
``u_p = -i omega w``, the equation of motion ``m_s w'' + K_s w = p- - p+``,
i.e. ``(-omega^2 m_s + K_s) w = Delta p`` and::

    Delta p = p- - p+ = -i omega m_s (1 - omega_r^2 / omega^2) u_p,   omega_r^2 = K_s / m_s

the same sign as the holes' inertance (``Delta p = -i omega rho0 ell u``): a
positive mass reactance above the resonance, a spring (negative inertance)
below it.  A hysteretic loss factor ``eta`` makes the stiffness
``K_s (1 - i eta)`` (passive for ``exp(-i omega t)``: ``Re Z > 0``).

*In parallel with the holes.*  ``ell`` of a perforation is defined on the
cell-averaged normal velocity ``<u>`` (volume flux per plate area).  Inviscid
air in a hole is driven by ``Delta p`` alone (the hole walls move along the
hole's axis and exert no normal force on the air column), so the two fluxes add
at the same ``Delta p``: ``<u> = Delta p / (-i omega rho0 ell_holes)
+ (1 - phi) u_p`` with ``phi`` the open-area fraction::

    1 / ell_eff = 1 / ell_holes + 1 / ell_plate(omega),
    ell_plate(omega) = m_s (1 - omega_r^2 / omega^2) / (rho0 (1 - phi))          [m]

*Resonance (support model).*  One Miura panel of sides ``a x b``, simply
supported on its creases (Leissa, *Vibration of Plates*, NASA SP-160 (1969),
Sec. 4.1, mode (1, 1))::

    omega_r = pi^2 (1/a^2 + 1/b^2) sqrt(D / m_s),   D = E t^3 / (12 (1 - nu^2))

The creases are where the panel's out-of-plane motion is held by its
neighbours and the links, so a panel between them is the smallest vibrating
unit; clamped creases would raise ``omega_r`` (factor 1.83 for a square
panel), a whole plate flexing between its links would lower it.  At
``a = b = 5 cm`` the panels are stiff (acrylic 3 mm: 1.9 kHz) and, at 300 Hz,
nearly rigid; the limp panel (``omega_r = 0``: no support at all) is the other
bound.  ``motion``: ``"rigid"`` (no plate term), ``"limp"`` (``omega_r = 0``) or
``"flexural"`` (``omega_r`` above).

*Materials* (:data:`PLATE_MATERIALS`, density [kg/m^3], Young's modulus [Pa],
Poisson's ratio):

* acrylic (PMMA, cast sheet): 1190, 3.3 GPa, 0.37 (Evonik PLEXIGLAS GS data
  sheet: density 1.19 g/cm^3, tensile modulus 3300 MPa; Poisson's ratio: a
  typical value of the 0.35-0.40 handbook range for PMMA);
* paperboard: 700, 1.5 GPa, 0.3 (E and nu: the paper's prototype sheets,
  :data:`origami_core.mechanics.materials.PAPERBOARD`; density: folding
  boxboard 600-800 kg/m^3, Niskanen (ed.), *Paper Physics*, 2nd ed. (2008),
  Ch. 1 -- a typical value, not measured);
* aluminium (6061-T6): 2700, 68.9 GPa, 0.33 (ASM Handbook Vol. 2 (1990),
  6061 properties).

In-plane stiffness of paperboard is anisotropic (machine / cross direction
about 2:1); the isotropic E of the paper is used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from origami_core.mechanics.materials import PAPERBOARD, Material
from origami_core.validation import check_range

from .constants import C0, RHO0

__all__ = ["PlateMaterial", "PLATE_MATERIALS", "PLATE_MOTIONS", "PlateDynamics",
           "plate_material", "panel_resonance", "plate_dynamics", "effective_inertance",
           "JumpCoefficient", "term_coefficient"]

PLATE_MOTIONS = ("rigid", "limp", "flexural")
"""How a plate moves: not at all (today's model), as a free mass, as a mass on the
bending stiffness of a simply supported panel."""


@dataclass(frozen=True)
class PlateMaterial:
    """Sheet material: ``density`` [kg/m^3], Young's modulus ``E`` [Pa], Poisson's ratio ``nu``."""

    name: str
    density: float
    E: float
    nu: float

    def __post_init__(self) -> None:
        check_range(f"{self.name} density", self.density, 0.0, lo_open=True, unit="kg/m^3")
        check_range(f"{self.name} E", self.E, 0.0, lo_open=True, unit="Pa")
        check_range(f"{self.name} nu", self.nu, -1.0, 0.5, lo_open=True, hi_open=True)

    def sheet(self, t: float) -> Material:
        """The core's :class:`~origami_core.mechanics.materials.Material` of thickness ``t`` [m]
        (its ``D`` is the bending rigidity E t^3 / (12 (1 - nu^2)) [N m])."""
        return Material(self.E, self.nu, t)

    def mass_per_area(self, t: float) -> float:
        """``m_s = rho_s t`` [kg/m^2] of a sheet of thickness ``t`` [m]."""
        check_range("t", t, 0.0, lo_open=True, unit="m")
        return self.density * t


PLATE_MATERIALS: dict[str, PlateMaterial] = {
    "acrylic": PlateMaterial("acrylic", 1190.0, 3.3e9, 0.37),
    "paperboard": PlateMaterial("paperboard", 700.0, PAPERBOARD.E, PAPERBOARD.nu),
    "aluminium": PlateMaterial("aluminium", 2700.0, 68.9e9, 0.33),
}
"""The plate materials (sources in the module docstring)."""


def plate_material(name: str) -> PlateMaterial:
    """The material called ``name`` (ValueError naming the choices)."""
    if name not in PLATE_MATERIALS:
        raise ValueError(f"plate_material = {name!r} is not one of "
                         f"{', '.join(map(repr, PLATE_MATERIALS))}")
    return PLATE_MATERIALS[name]


def panel_resonance(material: PlateMaterial, t: float, a: float, b: float) -> float:
    """``omega_r`` [rad/s] of a simply supported ``a x b`` [m] panel of thickness ``t`` [m]:
    ``pi^2 (1/a^2 + 1/b^2) sqrt(D / m_s)`` (mode (1, 1); module docstring)."""
    check_range("a", a, 0.0, lo_open=True, unit="m")
    check_range("b", b, 0.0, lo_open=True, unit="m")
    D = material.sheet(t).D
    return float(math.pi**2 * (1.0 / a**2 + 1.0 / b**2) * math.sqrt(D / material.mass_per_area(t)))


@dataclass(frozen=True)
class PlateDynamics:
    """A plate that moves in parallel with its holes (module docstring).

    ``mass`` ``m_s`` [kg/m^2], ``omega_r`` [rad/s] (0: limp), ``porosity`` ``phi`` of the
    holes (the panel covers ``1 - phi``), ``loss_factor`` ``eta`` of the stiffness,
    ``crack_offset`` [m]: the part of the plate's inertance already carried by the
    scene's volume medium (the plate thickness ``t`` with ``plate_volume``; the
    crack then carries ``ell_eff - t``, as a rigid plate's crack carries ``ell - t``).
    Frozen and hashable: plates with equal dynamics share one jump matrix.
    """

    mass: float
    omega_r: float = 0.0
    porosity: float = 0.0
    loss_factor: float = 0.0
    crack_offset: float = 0.0

    def __post_init__(self) -> None:
        check_range("mass", self.mass, 0.0, lo_open=True, unit="kg/m^2")
        check_range("omega_r", self.omega_r, 0.0, unit="rad/s")
        check_range("porosity", self.porosity, 0.0, 1.0, hi_open=True)
        check_range("loss_factor", self.loss_factor, 0.0)
        check_range("crack_offset", self.crack_offset, 0.0, unit="m")

    @property
    def frequency_dependent(self) -> bool:
        """Whether the jump weight depends on the frequency (a stiffness term)."""
        return self.omega_r > 0.0

    @property
    def resonance_hz(self) -> float:
        """``f_r = omega_r / (2 pi)`` [Hz]."""
        return self.omega_r / (2.0 * math.pi)

    def plate_inertance(self, omega: float) -> complex:
        """``ell_plate = m_s (1 - omega_r^2 (1 - i eta) / omega^2) / (rho0 (1 - phi))`` [m] at
        ``omega`` [rad/s]."""
        check_range("omega", omega, 0.0, lo_open=True, unit="rad/s")
        return (self.mass * (1.0 - self.omega_r**2 * (1.0 - 1j * self.loss_factor) / omega**2)
                / (RHO0 * (1.0 - self.porosity)))

    def plate_admittance(self, k: float) -> complex:
        """``1 / ell_plate`` [1/m] at wavenumber ``k`` [rad/m] (0 at the panel's resonance
        would be infinite: ValueError there without losses)."""
        check_range("k", k, 0.0, lo_open=True, unit="rad/m")
        kr2 = (self.omega_r / C0) ** 2 * (1.0 - 1j * self.loss_factor)
        den = self.mass * (k * k - kr2)
        if den == 0:
            raise ValueError(f"k = {k:g} rad/m is the lossless panel resonance "
                             f"(f_r = {self.resonance_hz:g} Hz): the plate is transparent there; "
                             "give a loss_factor > 0 or another frequency")
        return RHO0 * (1.0 - self.porosity) * k * k / den

    def jump_weight(self, ell_holes: float | None, k: float) -> complex:
        """Crack coupling ``1 / (ell_eff - crack_offset)`` [1/m] at ``k`` [rad/m].

        ``ell_holes`` [m]: the holes' inertance as the crack carries it (``None``: no
        holes), i.e. ``ell_holes + crack_offset`` is the plate's own.
        """
        y = self.plate_admittance(k)
        if ell_holes is not None:
            y = y + 1.0 / (ell_holes + self.crack_offset)
        den = 1.0 - self.crack_offset * y
        if den == 0:
            raise ValueError(f"k = {k:g} rad/m: the plate's effective inertance equals its "
                             "crack offset (zero crack inertance)")
        return y / den


def effective_inertance(ell_holes: float | None, dynamics: PlateDynamics | None,
                        frequency: float) -> complex | None:
    """``ell_eff`` [m] of holes (``ell_holes`` [m], ``None``: none) beside a moving plate at
    ``frequency`` [Hz]: ``1 / (1/ell_holes + 1/ell_plate)``; ``dynamics=None``: the holes'."""
    if dynamics is None:
        return ell_holes
    check_range("frequency", frequency, 0.0, lo_open=True, unit="Hz")
    y = 1.0 / dynamics.plate_inertance(2.0 * math.pi * frequency)
    if ell_holes is not None:
        y += 1.0 / ell_holes
    return 1.0 / y


def plate_dynamics(material: str, motion: str, t: float, a: float, b: float,
                   porosity: float = 0.0, crack_offset: float = 0.0,
                   loss_factor: float = 0.0) -> PlateDynamics | None:
    """The dynamics of a plate of ``material`` and thickness ``t`` [m] whose panels are
    ``a x b`` [m]; ``motion`` one of :data:`PLATE_MOTIONS` (``"rigid"``: ``None``)."""
    mat = plate_material(material)
    if motion not in PLATE_MOTIONS:
        raise ValueError(f"plate_motion = {motion!r} is not one of "
                         f"{', '.join(map(repr, PLATE_MOTIONS))}")
    if motion == "rigid":
        return None
    omega_r = panel_resonance(mat, t, a, b) if motion == "flexural" else 0.0
    return PlateDynamics(mat.mass_per_area(t), omega_r, porosity, loss_factor, crack_offset)


@dataclass(frozen=True)
class JumpCoefficient:
    """Scalar coefficient ``g(k)`` [1/m] of a frequency-dependent plate-jump matrix: the term
    ``g(k) int [u][v]`` of :class:`acoustics.solve.HelmholtzSystem` for plates with holes
    ``ell`` [m] (``None``: none) and flexural ``dynamics``.  Hashable: a key of
    ``HelmholtzSystem.matrix_terms`` beside the integer powers of ``k``."""

    ell: float | None
    dynamics: PlateDynamics

    def __call__(self, k: float) -> complex:
        return self.dynamics.jump_weight(self.ell, k)


def term_coefficient(key: int | JumpCoefficient, k: float) -> complex | float:
    """Coefficient of the matrix term ``key`` at wavenumber ``k`` [rad/m]: ``k**key`` for an
    integer power, ``key(k)`` for a :class:`JumpCoefficient`."""
    return k ** key if isinstance(key, int) else key(k)
