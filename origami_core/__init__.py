"""spaced-origami core: geometry, rigid-folding kinematics, stacks, packing, mechanics.

Public names (stable; the physics packages and acceptance checks use them)::

    MiuraCell, Link, sway_angle, sway_branches, top_offset, contact_margin,
    contact_margin_min, classify, classify_link, locking_angle, is_double_branch,
    Stack, StackState, Sheet, LinkSite, CrossSection, packing_ratio, locked_stiffness
"""

from .geometry import Link, MiuraCell, MiuraGeometry
from .kinematics import (
    LinkClass,
    SwayBranches,
    classify,
    classify_link,
    contact_margin,
    contact_margin_min,
    is_double_branch,
    locking_angle,
    sway_angle,
    sway_branches,
    top_offset,
)
from .packing import packing_ratio
from .stack import CrossSection, LinkSite, Sheet, Stack, StackState

__all__ = [
    "MiuraCell", "MiuraGeometry", "Link", "sway_angle", "sway_branches", "SwayBranches",
    "top_offset", "contact_margin", "contact_margin_min", "classify", "classify_link",
    "LinkClass", "locking_angle", "is_double_branch",
    "Stack", "StackState", "Sheet", "LinkSite", "CrossSection", "packing_ratio",
]


def __getattr__(name: str):
    # the bar-and-hinge model is heavier: import it on first use only
    if name == "locked_stiffness":
        from .mechanics import locked_stiffness

        return locked_stiffness
    raise AttributeError(f"module 'origami_core' has no attribute {name!r}")
