"""Shared test configuration: markers for optional dependencies."""

import importlib.util

import matplotlib
import pytest

matplotlib.use("Agg")

requires_kwave = pytest.mark.skipif(
    importlib.util.find_spec("kwave") is None, reason="k-wave-python (extra 'kwave') not installed"
)
