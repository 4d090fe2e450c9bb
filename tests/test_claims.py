"""The claims themselves: every paper number is printed in the paper as the claim says,
every quote is the paper's own sentence, and no claim reads back a case-file input."""

import re
import tomllib
from fractions import Fraction
from pathlib import Path

import pytest

from origami_core.cases import case_keys
from origami_core.claims import KINDS, Claim
from origami_core.reproduce import MISSING, collect_claims, collect_reported, render_reason

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT.parent / "shared" / "paper"
CLAIMS, BROKEN = collect_claims()


def normalise(text: str) -> str:
    """Whitespace-normalised text (LaTeX kept as is)."""
    return re.sub(r"\s+", " ", text).strip()


def parse_printed(token: str) -> float:
    r"""The number a printed LaTeX token states: ``56^{\circ}``, ``6.9\times10^4``,
    ``\frac{1}{3}``, ``w^{\frac{4}{3}}`` (an exponent), ``100 Hz``."""
    t = token.replace("$", "").replace(r"^{\circ}", "").strip()
    t = re.sub(r"\s*(Hz|N/m|K|m)$", "", t)
    m = re.fullmatch(r"[A-Za-z]\^\{(.+)\}", t)
    if m:  # a power: the exponent is the number
        return parse_printed(m.group(1))
    m = re.fullmatch(r"\\frac\{(-?\d+)\}\{(\d+)\}", t)
    if m:
        return float(Fraction(int(m.group(1)), int(m.group(2))))
    m = re.fullmatch(r"(-?[\d.]+)\s*\\times\s*10\^\{?(-?\d+)\}?", t)
    if m:
        return float(m.group(1)) * 10.0 ** int(m.group(2))
    return float(t)


def _words(text: str) -> str:
    return normalise(text.lower().replace("-", " "))


def test_claims_load_with_unique_ids_and_known_kinds():
    assert not BROKEN
    ids = [c.id for c in CLAIMS] + [r.id for r in collect_reported()]
    assert len(ids) == len(set(ids))
    assert {c.kind for c in CLAIMS} <= set(KINDS)


@pytest.mark.parametrize("token,value", [(r"56^{\circ}", 56.0), (r"6.9\times10^4", 6.9e4),
                                         (r"1.1\times 10^{5}", 1.1e5), (r"\frac{1}{3}", 1 / 3),
                                         (r"w^{\frac{4}{3}}", 4 / 3), ("d^{-1}", -1.0),
                                         ("100 Hz", 100.0), ("9.6", 9.6)])
def test_parse_printed(token, value):
    assert parse_printed(token) == pytest.approx(value, rel=1e-12)


def test_parse_printed_rejects_a_number_it_does_not_state():
    with pytest.raises(ValueError):
        parse_printed("no observable differences")


@pytest.mark.parametrize("c", [c for c in CLAIMS if c.kind in ("paper", "reading")],
                         ids=lambda c: c.id)
def test_paper_value_is_printed_in_its_quote(c: Claim):
    """The printed token is in the quoted sentence and states ``paper_value`` exactly."""
    assert normalise(c.printed) in normalise(c.quote), f"{c.id}: {c.printed!r} not in quote"
    if isinstance(c.paper_value, str):  # a statement: its words, as printed
        assert _words(c.paper_value) in _words(c.printed)
    else:
        assert parse_printed(c.printed) == pytest.approx(c.paper_value, rel=1e-12, abs=1e-12)
    assert c.where and c.where != "new"


@pytest.mark.skipif(not PAPER.is_dir(), reason=f"paper not found at {PAPER}")
def test_every_quote_is_in_the_paper():
    tex = normalise(" ".join(p.read_text() for p in PAPER.glob("*.tex")))
    missing = [c.id for c in CLAIMS if c.quote and normalise(c.quote) not in tex]
    assert not missing


def test_no_claim_reads_back_a_case_file_input():
    """A claim's summary key is not a key the case file (or its Params) sets."""
    from origami_core.cases import load_case
    from origami_core.runner import get_pipeline

    bad = []
    for c in CLAIMS:
        path = ROOT / "cases" / f"{c.case}.toml"
        params = tomllib.loads(path.read_text()).get("params", {})
        pkeys = set(case_keys(get_pipeline(load_case(path).pipeline).Params)) | set(params)
        names = {k.removesuffix("_deg") for k in pkeys}
        parts = c.key.split("/")
        # "input/i" indexes an input list; a deeper path ("readings/<name>/K") is a table
        # the run computed under the same top-level name
        if c.key in pkeys or c.key in names or (len(parts) == 2 and parts[0] in pkeys):
            bad.append(c.id)
    assert not bad


def test_derived_check_and_beyond_claims_carry_an_independent_reference():
    for c in CLAIMS:
        if c.kind in ("derived", "check", "beyond"):
            assert c.expected is not None and c.tol_basis, c.id
        if c.kind == "reading":
            assert c.reading, c.id


def test_paper_tolerances_are_not_wider_than_the_printed_precision():
    """A printed integer or degree gets at most +-0.5; a two-figure mantissa half its last
    digit (the fractions and exponents state their own basis in tol_basis)."""
    for c in CLAIMS:
        if c.kind != "paper" or isinstance(c.paper_value, str):
            continue
        t = c.printed.replace(r"^{\circ}", "")
        m = re.fullmatch(r"(-?\d+)(?:\.(\d+))?(?:\\times10\^(\d+))?", t)
        if m:
            step = 10.0 ** (-len(m.group(2) or "") + int(m.group(3) or 0))
            assert c.abs_tol <= 0.5 * step * (1 + 1e-9) and not c.rel_tol, c.id
        assert c.tol_basis, c.id


def test_reason_templates_fill_from_the_run_and_flag_what_is_missing():
    s = {"a": 1.23456, "b": [1.0, 2.0], "d": {"x=1": {"y": 3.0}}, "n": None}
    assert render_reason("{a:.2f} {b/1:.0f} {d/x=1/y:g} {n}", s) == "1.23 2 3 n/a"
    assert render_reason("{other/a:.1f}", {}, {"other": s}) == "1.2"
    assert render_reason("{nope}", s).startswith(MISSING)


def test_quotes_render_without_raw_latex():
    """REPORT.html shows each quote as text: no backslash commands, braces or $ left."""
    from origami_core.reproduce import tex_html

    for c in CLAIMS:
        if c.quote:
            shown = tex_html(c.quote)
            assert not any(ch in shown for ch in "\\{}$"), (c.id, shown)
