"""Regression pins (tests/data/pins.json): our own numbers kept to catch changes.

``pin(name)`` returns a ``pytest.approx`` of the pinned value with its stored
relative tolerance.  A pin is never validation; the paper comparisons live in the
claims and in tests that cite the paper.
"""

import json
from pathlib import Path

import pytest

PINS = json.loads((Path(__file__).parent / "data" / "pins.json").read_text())["pins"]


def pin(name: str):
    """The pinned value ``name`` as a pytest.approx."""
    p = PINS[name]
    return pytest.approx(p["value"], rel=p["rel"])
