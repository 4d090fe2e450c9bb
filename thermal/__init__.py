"""Heat shield of multi-layered spaced origami: radiation + link conduction vs N layers, n links.

Public names::

    paper_resistance, paper_fluxes, paper_link_share   Eq. Thermal_R of the paper
    solve_layers, LayerSolution, ConvergenceError      coupled per-layer Newton solve
    ConstantEmissivity, PowerLawEmissivity,            eps(T) (Hagen-Rubens scaling)
    ConstantConductivity, AL1100, AL6061_T6            k(T) (NIST cryogenic fits)
    heat_shield_stack, shield_state, ShieldState       geometry from origami_core
    ThermalSetup, solve_states, trade_study            batched studies of stack states
    SIGMA, SIGMA_PAPER, PAPER_SHIELD                   constants (thermal.constants)
"""

from .constants import PAPER_SHIELD, SIGMA, SIGMA_PAPER
from .materials import (
    AL1100,
    AL6061_T6,
    ConstantConductivity,
    ConstantEmissivity,
    LogPolyConductivity,
    PowerLawEmissivity,
)
from .paper import paper_fluxes, paper_link_share, paper_resistance
from .solver import ConvergenceError, LayerSolution, solve_layers

__all__ = [
    "paper_resistance", "paper_fluxes", "paper_link_share",
    "solve_layers", "LayerSolution", "ConvergenceError",
    "ConstantEmissivity", "PowerLawEmissivity", "ConstantConductivity", "LogPolyConductivity",
    "AL1100", "AL6061_T6", "SIGMA", "SIGMA_PAPER", "PAPER_SHIELD",
    "heat_shield_stack", "shield_state", "ShieldState", "ThermalSetup", "solve_states",
    "trade_study",
]


def __getattr__(name: str):
    # the geometry-backed helpers import origami_core.stack: load them on first use
    if name in ("heat_shield_stack", "shield_state", "ShieldState"):
        from . import shield

        return getattr(shield, name)
    if name in ("ThermalSetup", "solve_states"):
        from . import models

        return getattr(models, name)
    if name == "trade_study":
        from .trade import trade_study

        return trade_study
    raise AttributeError(f"module 'thermal' has no attribute {name!r}")
