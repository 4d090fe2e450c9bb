"""Quantitative claims of the paper (and beyond it), checked by ``spaced-origami reproduce``.

Each package lists its claims in its own ``claims.py`` as ``CLAIMS`` and
registers that list in the entry-point group ``spaced_origami.claims``.  A claim
names the case whose ``summary.json`` holds the computed value, so the report
only collects: it runs the cases and compares.  A list may also hold
:class:`Reported` items: numbers the report shows but never claims (e.g. an
optimiser's value at the point it optimised).

Kinds (``Claim.kind``):

``"paper"``
    a number printed in the paper: ``paper_value`` as printed, ``printed`` the
    literal token of ``quote`` (the paper's sentence, verbatim from the .tex)
    that prints it, ``where`` the section / equation / figure.
``"reading"``
    a paper statement reproduced under a stated interpretation that fills an
    unstated choice (``reading`` names the case-file option that holds it; the
    other readings are reported in ``others``).  A qualitative statement
    ("no observable differences") is compared through ``expected``, the
    number the reading gives it.
``"derived"``
    a number computed from printed numbers (``expected``; the text says how).
``"check"``
    a solver or consistency check (formula vs solve, ideal medium, symmetry).
``"beyond"``
    a result the paper does not give, against an independent reference.

A value the case file sets is never a claim.  Tolerances come from the paper's
printed precision ("56 deg": +-0.5 deg) or a stated figure-reading uncertainty;
``tol_basis`` says which.  ``reason`` (why a claim fails, or what else the run
shows) may hold ``{key}`` / ``{key:fmt}`` placeholders filled from the summary of
the run it describes (``{case/key}`` reads another case's summary; ``/`` also
walks into dicts and lists), so a quick run never quotes a full run's numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Claim", "CLAIMS", "KINDS", "PAPER_KINDS", "Reported"]

KINDS = ("paper", "reading", "derived", "check", "beyond")
PAPER_KINDS = ("paper", "reading", "derived")  # the report's headline counts these


@dataclass(frozen=True)
class Claim:
    """One number of the paper (or a new result) and how it is checked (see module doc).

    ``others``: (label, summary key) pairs of the other readings of a "reading"
    claim, reported beside it.
    """

    id: str
    text: str
    where: str
    case: str
    key: str
    kind: str = "paper"
    paper_value: float | str | None = None
    printed: str = ""
    quote: str = ""
    expected: float | str | None = None
    rel_tol: float = 0.0
    abs_tol: float = 0.0
    tol_basis: str = ""
    unit: str = ""
    reading: str = ""
    others: tuple[tuple[str, str], ...] = ()
    reason: str = ""
    figure: str = ""
    paper_figure: str = ""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"claim {self.id}: kind = {self.kind!r} must be one of {KINDS}")
        if self.kind in ("paper", "reading") and not (self.quote and self.printed):
            raise ValueError(f"claim {self.id}: a {self.kind} claim quotes the paper "
                             "(quote and printed)")
        if self.kind == "reading" and not self.reading:
            raise ValueError(f"claim {self.id}: a reading claim names its case-file option")
        if self.kind in ("derived", "check", "beyond") and self.expected is None:
            raise ValueError(f"claim {self.id}: a {self.kind} claim needs 'expected'")

    def reference(self) -> float | str | None:
        """The value compared against: ``expected`` where given, else ``paper_value``."""
        return self.paper_value if self.expected is None else self.expected

    def check(self, value: float | str | bool | None) -> bool:
        """Whether ``value`` agrees with the reference within tolerance."""
        ref = self.reference()
        if ref is None or value is None:
            return False
        if isinstance(ref, str | bool) or isinstance(value, str | bool):
            return str(ref) == str(value)
        return abs(value - ref) <= max(self.abs_tol, self.rel_tol * abs(ref))


@dataclass(frozen=True)
class Reported:
    """A number the report shows and never claims (e.g. a tuned design at its own point)."""

    id: str
    text: str
    case: str
    key: str
    unit: str = ""
    figure: str = ""


_K = "Sec. Rigid folding paths (Sec. 4.1), Fig. Kinematics(a)"
_P = "Sec. Rigid foldability, flat foldability, and packing ratio, Fig. PackRatio"
_Q_CLUSTER = (r"Four types of rigid folding paths exist: 1) the \textit{blue cluster} "
              r"($\eta\in[30^{\circ},90^{\circ})$) represents a \textit{flat foldable} "
              r"kinematic motion.")
_Q_ETA60 = (r"For example, when the Miura sector angle $\gamma$ is $60^{\circ}$, setting the "
            r"link orientation angle $\eta$ to $60^{\circ}$ results in a structure with a "
            r"packing ratio of 9 (marked with (i) in Fig.~\ref{fig:PackRatio}(a, b)).")
_Q_TWICE = (r"However, almost twice this value can be obtained if we set $\eta$ to "
            r"$160^{\circ}$ (marked with (ii) in Fig.~\ref{fig:PackRatio}(a, b)).")
_Q_THIRD = (r"When $d$ is relatively small ($d=0.5a$), only around $\frac{1}{3}$ of the "
            r"$\eta$--$\gamma$ space is available for rigid, flat foldable design.")
_Q_QUARTER = (r"For example, when $d=2a$, around $\frac{3}{4}$ of the $\eta$--$\gamma$ space "
              "is available.")
_FRACTION_TOL = ("'around' a simple fraction: half the distance to the nearest other fraction "
                 "with denominator <= 4 (1/3 vs 1/4; 3/4 vs 2/3), i.e. +-1/24")
_GAMMA_READING = ("design_gamma_bounds_deg (basic_assembly): gamma in [40, 80] deg, the range of "
                  "the curves of Fig. PackRatio(b); the paper does not state the range of (a)")


def _ranges(d: str) -> tuple[tuple[str, str], ...]:
    return tuple((f"gamma in {lab}", f"design_fraction_d{d}a_gamma{key}")
                 for lab, key in (("(0, 90) (the whole domain)", "0-90"),
                                  ("[30, 90)", "30-90"), ("[40, 80]", "40-80")))


CLAIMS: list[Claim | Reported] = [
    Claim("kinematics.eta60_flat", "eta = 60 deg (a = b = 4 cm, gamma = 60 deg, d = 2 cm) "
          "is flat-foldable (inside the blue cluster)", _K, "basic_assembly", "classification",
          paper_value="flat-foldable", printed="flat foldable", quote=_Q_CLUSTER,
          tol_basis="a classification: exact", figure="beta_vs_theta.png",
          paper_figure="Fig. Kinematics(a)"),
    Claim("kinematics.lower_edge", "the flat-foldable cluster starts at eta = 30 deg",
          _K, "basic_assembly", "flat_foldable_lower_edge_deg", paper_value=30.0,
          printed=r"30^{\circ}", quote=_Q_CLUSTER, abs_tol=0.5,
          tol_basis="printed to the degree: +-0.5 deg", unit="deg",
          figure="classification_map.png", paper_figure="Fig. Kinematics(a)"),
    Claim("kinematics.eta160_d2a_locks", "eta = 160 deg at d = 2a self-locks by the contact "
          "condition (the paper folds it to 85 deg); independent reference: the PAPER_NOTES "
          "model, whose flat-foldable window opens near 160.9 deg", "new", "packing_eta160",
          "classification", kind="beyond", expected="self-locking",
          tol_basis="a classification: exact",
          reason="self-locks at {locking_angle_deg:.1f} deg"),
    Claim("packing.eta60_d2a", "packing ratio 9 at gamma = eta = 60 deg, d = 2a (4 x 3 x 2 "
          "block, circumscribed cuboid at theta = 85 deg)", _P, "packing_d2a", "packing_ratio",
          paper_value=9.0, printed="9", quote=_Q_ETA60, abs_tol=0.5,
          tol_basis="printed as an integer: +-0.5",
          reason="the circumscribed-cuboid definition bounds it by 11.47 d/(H + d) = 8.0 for "
          "infinite sheets (docs/kinematics.md); the finite 4 x 3 x 2 block gives "
          "{packing_ratio:.2f}", figure="packing_ratio_map.png",
          paper_figure="Fig. PackRatio(b, c)"),
    Claim("packing.eta160_d2a", "'almost twice' the packing ratio 9 at eta = 160 deg, d = 2a: "
          "derived from the printed 9, reading 'almost twice' as 1.75..2 times (15.75..18)",
          _P, "packing_eta160", "packing_ratio", kind="derived", expected=16.875,
          abs_tol=1.125, tol_basis="the span 1.75..2 x 9 of 'almost twice'",
          reason="the design self-locks at {locking_angle_deg:.1f} deg (Eq. Condition_Contact), "
          "so its theta = 85 deg state interpenetrates; the ratio of that unreachable state is "
          "{packing_ratio:.2f}", figure="packing_ratio_map.png",
          paper_figure="Fig. PackRatio(c)"),
    Claim("design.fraction_d05a", "about 1/3 of the eta-gamma space is rigid and flat-foldable "
          "at d = 0.5a, for gamma in [40, 80] deg", _P, "basic_assembly",
          "design_fraction_d0.5a_gamma40-80", kind="reading", paper_value=1 / 3,
          printed=r"\frac{1}{3}", quote=_Q_THIRD, abs_tol=1 / 24, tol_basis=_FRACTION_TOL,
          reading=_GAMMA_READING, others=_ranges("0.5"),
          reason="the flat-foldable set at d = 0.5a is the band 2 gamma - 90 < eta < 90 deg, "
          "so the fraction over gamma in [g1, g2] is 1 - (g1 + g2)/180: 1/3 for any range "
          "centred on 60 deg, 1/2 on the whole domain; this run: whole domain "
          "{design_fraction_d0.5a_gamma0-90:.3f}, [30, 90) {design_fraction_d0.5a_gamma30-90:.3f}",
          figure="design_space.png", paper_figure="Fig. PackRatio(a)"),
    Claim("design.fraction_d2a", "about 3/4 of the eta-gamma space at d = 2a, for gamma in "
          "[40, 80] deg", _P, "basic_assembly", "design_fraction_d2a_gamma40-80",
          kind="reading", paper_value=0.75, printed=r"\frac{3}{4}", quote=_Q_QUARTER,
          abs_tol=1 / 24, tol_basis=_FRACTION_TOL, reading=_GAMMA_READING, others=_ranges("2"),
          reason="no stated range gives 3/4 at d = 2a: whole domain "
          "{design_fraction_d2a_gamma0-90:.3f} (an independent model: 0.666), [30, 90) "
          "{design_fraction_d2a_gamma30-90:.3f}, [40, 80] {design_fraction_d2a_gamma40-80:.3f} "
          "(independent: 0.56); and no range gives 1/3 at d = 0.5a together with 3/4 here",
          figure="design_space.png", paper_figure="Fig. PackRatio(a)"),
]
