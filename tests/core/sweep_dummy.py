"""A tiny pipeline for sweep tests (slept, so a sweep can be killed midway).

Not registered: tests name it with ``--import-pipeline tests.core.sweep_dummy:Slow``
(or :func:`origami_core.runner.import_pipeline`).
"""

import time
from dataclasses import dataclass

import xarray as xr

from origami_core.cases import param
from origami_core.pipeline import Pipeline, PipelineResult
from origami_core.validation import ConvergenceError


@dataclass(frozen=True)
class SlowParams:
    x: float = param(1.0, "input", lo=-100, hi=100)
    delay: float = param(0.0, "seconds to sleep", unit="s", lo=0, hi=3600)
    diverge_above: float = param(1000.0, "raise ConvergenceError for x above this", lo=-1000,
                                 hi=1000)


class Slow(Pipeline):
    name = "slow"
    description = "test pipeline: y = x^2 after a delay"
    Params = SlowParams

    def stack(self, p):  # pragma: no cover - nothing to export
        raise NotImplementedError

    def run(self, p, ctx):
        time.sleep(p.delay)
        if p.x > p.diverge_above:
            raise ConvergenceError(f"Newton stopped after 50 iterations at x = {p.x:g}")
        ds = xr.Dataset({"y": ((), p.x**2, {"units": "m2", "long_name": "x squared"})})
        return PipelineResult(ds, {"y": p.x**2, "label": "txt", "delay_s": p.delay})
