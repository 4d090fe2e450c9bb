"""Radiative exchange across one gap: two grey diffuse plates and the space around them.

Each gap is a three-surface enclosure (Incropera & DeWitt, Sec. 13.3, the
radiosity network): surface a (upper face of the lower layer, emissivity e_a,
temperature T_a), surface b (lower face of the upper layer) and the black
environment (deep space, T_env) seen through the open rim.  For two parallel
plates of equal area with view factor F = F_ab = F_ba, F_a,env = F_b,env = 1 - F.
Writing x = sigma (T^4 - T_env^4) and r = 1 - e, the radiosities solve

    J_a = e_a x_a + r_a F J_b,   J_b = e_b x_b + r_b F J_a      (J measured from sigma T_env^4)

and the net flux leaving each surface is, with D = 1 - r_a r_b F^2,

    q_a = e_a ((1 - r_b F^2) x_a - F e_b x_b) / D
    q_b = e_b ((1 - r_a F^2) x_b - F e_a x_a) / D.

For F = 1 (infinite plates) q_a = -q_b = e_a e_b (x_a - x_b) / (e_a + e_b - e_a e_b),
i.e. sigma (T_a^4 - T_b^4) / (1/e_a + 1/e_b - 1), Incropera Eq. 13.24; the
written form has no 1/e and stays finite for e -> 0 and e = 1.
:func:`grey_gap` returns the fluxes and their exact partial derivatives for
the Newton solver.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

__all__ = ["GapExchange", "grey_gap"]

Array = NDArray[np.float64]


class GapExchange(NamedTuple):
    """Net radiative fluxes leaving surfaces a and b [W/m^2] and their partial derivatives.

    ``qa_xa`` is d q_a / d x_a, ``qa_ea`` is d q_a / d e_a, and so on.
    """

    qa: Array
    qb: Array
    qa_xa: Array
    qa_xb: Array
    qa_ea: Array
    qa_eb: Array
    qb_xa: Array
    qb_xb: Array
    qb_ea: Array
    qb_eb: Array


def grey_gap(xa: Array, xb: Array, ea: Array, eb: Array, F: Array) -> GapExchange:
    """Fluxes of the grey three-surface gap (see the module docstring) and their derivatives.

    Parameters
    ----------
    xa, xb : sigma (T^4 - T_env^4) of surfaces a and b [W/m^2].
    ea, eb : emissivities in [0, 1] (not both 0 when F = 1).
    F : view factor between the two plates, in [0, 1].
    """
    if np.all(F == 1.0):
        return _infinite_plates(xa, xb, ea, eb)
    ra, rb = 1.0 - ea, 1.0 - eb
    F2 = F * F
    D = 1.0 - ra * rb * F2
    Pa = (1.0 - rb * F2) * xa - F * eb * xb  # q_a = ea Pa / D
    Pb = (1.0 - ra * F2) * xb - F * ea * xa
    qa = ea * Pa / D
    qb = eb * Pb / D
    # dD/dea = rb F^2, dD/deb = ra F^2
    qa_ea = (Pa - qa * rb * F2) / D
    qa_eb = (ea * F * (F * xa - xb) - qa * ra * F2) / D
    qb_eb = (Pb - qb * ra * F2) / D
    qb_ea = (eb * F * (F * xb - xa) - qb * rb * F2) / D
    return GapExchange(
        qa=qa, qb=qb,
        qa_xa=ea * (1.0 - rb * F2) / D, qa_xb=-ea * F * eb / D, qa_ea=qa_ea, qa_eb=qa_eb,
        qb_xa=-eb * F * ea / D, qb_xb=eb * (1.0 - ra * F2) / D, qb_ea=qb_ea, qb_eb=qb_eb,
    )


def _infinite_plates(xa: Array, xb: Array, ea: Array, eb: Array) -> GapExchange:
    """F = 1: q_a = -q_b = phi (x_a - x_b), phi = e_a e_b / (e_a + e_b - e_a e_b).

    d phi / d e_a = (e_b / D)^2 and d phi / d e_b = (e_a / D)^2 with D = e_a + e_b - e_a e_b.
    """
    D = ea + eb - ea * eb
    inv = 1.0 / D
    phi = ea * eb * inv
    dx = xa - xb
    qa = phi * dx
    pa = (eb * inv) ** 2 * dx
    pb = (ea * inv) ** 2 * dx
    phi = np.broadcast_to(phi, qa.shape)
    return GapExchange(qa=qa, qb=-qa, qa_xa=phi, qa_xb=-phi, qa_ea=pa, qa_eb=pb,
                       qb_xa=-phi, qb_xb=phi, qb_ea=-pa, qb_eb=-pb)
