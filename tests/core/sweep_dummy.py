"""A tiny pipeline for sweep tests (slept, so a sweep can be killed midway)."""

import time
from dataclasses import dataclass

import xarray as xr

from origami_core.cases import param
from origami_core.runner import PipelineResult


@dataclass(frozen=True)
class SlowParams:
    x: float = param(1.0, "input", lo=-100, hi=100)
    delay: float = param(0.0, "seconds to sleep", unit="s", lo=0)


class Slow:
    name = "slow"
    description = "test pipeline: y = x^2 after a delay"
    Params = SlowParams

    def run(self, p, ctx):
        time.sleep(p.delay)
        return PipelineResult(xr.Dataset({"y": ((), p.x**2)}), {"y": p.x**2, "label": "txt"})
