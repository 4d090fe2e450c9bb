"""Quantitative claims of the paper (and beyond it), checked by ``spaced-origami reproduce``.

Each package lists its claims in its own ``claims.py`` as ``CLAIMS: list[Claim]``
and registers that list in the entry-point group ``spaced_origami.claims``.  A
claim names the case whose ``summary.json`` holds the computed value, so the
report only collects: it runs the cases and compares.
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
    figure : the figure file (in the run's figures/) that shows it, and the
        paper's figure label it corresponds to.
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

    def check(self, value: float | str | None) -> bool:
        """Whether ``value`` agrees with the reference within tolerance."""
        ref = self.expected if self.beyond_paper else self.paper_value
        if ref is None or value is None:
            return False
        if isinstance(ref, str) or isinstance(value, str):
            return str(ref) == str(value)
        return abs(value - ref) <= max(self.abs_tol, self.rel_tol * abs(ref))


CLAIMS: list[Claim] = []  # filled in origami_core/claims_core.py once the kinematics land
