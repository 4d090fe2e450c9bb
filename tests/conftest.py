"""Shared test configuration: the Agg backend for every figure a test draws."""

import matplotlib

matplotlib.use("Agg")
