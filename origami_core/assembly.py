"""Case parameters shared by every pipeline that builds the basic assembly.

One definition of the design fields (a, b, gamma, d, w, t) with their units,
ranges and the paper's values (Sec. 4.1: a = b = 4 cm, gamma = 60 deg,
w = 1 cm, d = 2 cm; Sec. 3.2: link thickness t2 = 0.6 mm); pipeline ``Params``
dataclasses inherit it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cases import param
from .geometry import Link, MiuraCell

__all__ = ["AssemblyParams"]


@dataclass(frozen=True)
class AssemblyParams:
    a: float = param(0.04, "Miura panel side a", unit="m", lo=0.0, hi=100.0, lo_open=True)
    b: float = param(0.04, "Miura panel side b", unit="m", lo=0.0, hi=100.0, lo_open=True)
    gamma: float = param(np.deg2rad(60), "sector angle", angle=True, lo=0, hi=90,
                         lo_open=True, hi_open=True)
    d: float = param(0.02, "link length = sheet spacing", unit="m", lo=0.0, hi=100.0, lo_open=True)
    w: float = param(0.01, "link width", unit="m", lo=0.0, hi=100.0, lo_open=True)
    t: float = param(0.6e-3, "link thickness t2", unit="m", lo=0.0, hi=1.0, lo_open=True)

    def cell(self) -> MiuraCell:
        """The Miura cell of this design."""
        return MiuraCell(self.a, self.b, self.gamma)

    def link(self, eta: float) -> Link:
        """A link of this design at orientation ``eta`` [rad]."""
        return Link(eta, self.d, self.w, self.t)
