"""Quantitative claims of the paper (and beyond it), checked by ``spaced-origami reproduce``.

Each package lists its claims in its own ``claims.py`` as ``CLAIMS: list[Claim]``
and registers that list in the entry-point group ``spaced_origami.claims``.  A
claim names the case whose ``summary.json`` holds the computed value, so the
report only collects: it runs the cases and compares.  This module holds the
:class:`Claim` type and the kinematics claims.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Claim", "CLAIMS"]


@dataclass(frozen=True)
class Claim:
    """One number of the paper (or a new result) and how to check it.

    Attributes
    ----------
    id : short unique identifier, e.g. ``"thermal.R_N7_n3"``.
    text : what is claimed, in words.
    where : where in the paper (section, equation, figure), or ``"new"``.
    case : stem of the case file in ``cases/`` whose summary holds the value.
    key : key in that ``summary.json``.
    paper_value : the paper's number (None for claims beyond the paper).
    rel_tol, abs_tol : tolerance of the comparison with ``paper_value``
        (or with ``expected`` for claims beyond the paper).
    unit : unit of the value.
    reproducible : False where the suite knowingly does not reproduce the
        paper; ``reason`` then says why, and the claim is reported, not hidden.
    beyond_paper : True for results the paper does not give.
    expected : reference value for a claim beyond the paper (from an
        independent route, not from the code's own output).
    figure : the figure file (in the run's figures/) that shows it, and
        ``paper_figure`` the paper's figure label it corresponds to.
    """

    id: str
    text: str
    where: str
    case: str
    key: str
    paper_value: float | str | None = None
    rel_tol: float = 0.0
    abs_tol: float = 0.0
    unit: str = ""
    reproducible: bool = True
    reason: str = ""
    beyond_paper: bool = False
    expected: float | str | None = None
    figure: str = ""
    paper_figure: str = ""

    def reference(self) -> float | str | None:
        """The value compared against: the paper's, or ``expected`` beyond the paper."""
        return self.expected if self.beyond_paper else self.paper_value

    def check(self, value: float | str | bool | None) -> bool:
        """Whether ``value`` agrees with the reference within tolerance."""
        ref = self.reference()
        if ref is None or value is None:
            return False
        if isinstance(ref, str | bool) or isinstance(value, str | bool):
            return str(ref) == str(value)
        return abs(value - ref) <= max(self.abs_tol, self.rel_tol * abs(ref))


_K = "Sec. 4.1 (Rigid folding paths)"
_P = "Sec. 4.3 (packing ratio)"

CLAIMS: list[Claim] = [
    Claim("kinematics.eta60_flat", "eta = 60 deg (a = b = 4 cm, gamma = 60 deg, d = 2 cm) "
          "is flat-foldable", _K, "basic_assembly", "classification", "flat-foldable",
          figure="beta_vs_theta.png", paper_figure="Fig. Kinematics(a)"),
    Claim("kinematics.lower_edge", "the flat-foldable cluster starts at eta = 30 deg",
          _K, "basic_assembly", "flat_foldable_lower_edge_deg", 30.0, abs_tol=1e-6,
          unit="deg", figure="classification_map.png", paper_figure="Fig. Kinematics(a)"),
    Claim("kinematics.eta160_d2a_locks", "eta = 160 deg at d = 2a self-locks by the contact "
          "condition (the paper folds it to 85 deg)", "new", "packing_eta160",
          "classification", beyond_paper=True, expected="self-locking"),
    Claim("packing.eta60_d2a", "packing ratio ~9 at gamma = eta = 60 deg, d = 2a "
          "(4 x 3 x 2 block)", _P, "packing_d2a", "packing_ratio", 9.0, rel_tol=0.1,
          reproducible=False,
          reason="the circumscribed-cuboid definition bounds it by 11.47 d/(H + d) = 8.01 "
          "for infinite sheets; the finite block gives 6.55",
          figure="packing_ratio_map.png", paper_figure="Fig. PackRatio(b, c)"),
    Claim("packing.eta160_d2a", "packing ratio ~18 at eta = 160 deg, d = 2a", _P,
          "packing_eta160", "packing_ratio", 18.0, rel_tol=0.1, reproducible=False,
          reason="the design self-locks at 65.5 deg (Eq. Condition_Contact); the window "
          "opening just below 161 deg gives ~10", figure="packing_ratio_map.png",
          paper_figure="Fig. PackRatio(c)"),
    Claim("design.fraction_d05a", "about 1/3 of the eta-gamma space is rigid and flat-foldable "
          "at d = 0.5a", _P, "basic_assembly", "design_fraction_d0.5a", 1 / 3, abs_tol=0.05,
          reproducible=False,
          reason="eta < 90 deg alone gives 0.375 in closed form; small gamma also folds flat "
          "at eta > 90 deg, total ~0.50", figure="design_space.png",
          paper_figure="Fig. PackRatio(a)"),
    Claim("design.fraction_d2a", "about 3/4 of the eta-gamma space at d = 2a", _P,
          "basic_assembly", "design_fraction_d2a", 0.75, abs_tol=0.05, reproducible=False,
          reason="the contact condition gives ~0.67 (an independent model found 0.56)",
          figure="design_space.png", paper_figure="Fig. PackRatio(a)"),
]
