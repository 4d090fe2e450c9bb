"""The pipeline contract: what a class must provide to be run from a case file.

A pipeline is a subclass of :class:`Pipeline` registered in the entry-point
group ``spaced_origami.pipelines`` (pyproject.toml), in the way xarray's
``BackendEntrypoint`` defines what a storage backend provides.  The core only
ever talks to this interface, so it never imports a physics package::

    class MyStudy(Pipeline):
        name = "my_study"                 # the value of ``[case] pipeline``
        description = "one line for `spaced-origami list`"
        Params = MyParams                 # dataclass of origami_core.cases.param fields

        def stack(self, p): ...           # the Stack the case describes (export, figures)
        def run(self, p, ctx): ...        # -> PipelineResult
        # optional: def run_grid(self, p, grid, ctx) -> xarray.Dataset  (vectorised sweep)

``run`` assembles outputs (dataset, summary, figures) from study functions of
its package; it keeps no state on the instance between runs.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field, is_dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

if TYPE_CHECKING:  # the contract names the Stack type; importing it here would be circular
    from .stack import Stack

__all__ = ["Pipeline", "RunContext", "PipelineResult", "STAGE_BAR_DELAY_S"]

#: A run's stage bar appears only once the run has taken this long (seconds).
STAGE_BAR_DELAY_S = 2.0


@dataclass
class RunContext:
    """How a pipeline should run: quick settings for tests, progress bars, where to write.

    A pipeline marks its stages with :meth:`stage` (cheap; nothing shows for a run
    that ends within :data:`STAGE_BAR_DELAY_S`)::

        ctx.stage("folding paths", total=4)   # first call: how many stages there are
        ...
        ctx.stage("figures")
    """

    quick: bool = False
    progress: bool = True
    out_dir: Path | None = None
    figures: bool = True  # False inside sweeps: a pipeline may skip building figures
    yes: bool = False  # --yes: run past the size guards (e.g. the acoustic mesh estimate)
    label: str = ""  # the bar's prefix (the case name)
    _bar: Any = field(default=None, init=False, repr=False, compare=False)

    def stage(self, name: str, total: int | None = None) -> None:
        """Start stage ``name``: the previous one counts as done on a tqdm bar on stderr
        (off when ``progress`` is False; shown only once the run has taken
        :data:`STAGE_BAR_DELAY_S`).  ``total`` (number of stages) may be given on any
        call; it fixes the bar's length."""
        if not self.progress:
            return
        if self._bar is None:
            import sys

            from tqdm import tqdm

            self._bar = tqdm(total=total, desc=self.label or "run", unit="stage",
                             file=sys.stderr, delay=STAGE_BAR_DELAY_S, leave=False,
                             bar_format="{desc}: {n_fmt}/{total_fmt} stages done |{bar}| "
                                        "{elapsed}{postfix}")
        else:
            self._bar.update()
            if total is not None:
                self._bar.total = total
            if self._bar.total is not None and self._bar.n >= self._bar.total:
                self._bar.total = self._bar.n + 1  # a stage the count left out (outputs)
        self._bar.set_postfix_str(name)

    def close(self) -> None:
        """Finish the stage bar (the runner calls it after ``run``)."""
        if self._bar is not None:
            self._bar.update()
            self._bar.close()
            self._bar = None


@dataclass
class PipelineResult:
    """What a pipeline returns: one labelled dataset, headline numbers, figures."""

    dataset: Any  # xarray.Dataset
    summary: dict[str, Any]
    figures: dict[str, Any] = field(default_factory=dict)  # name -> matplotlib Figure


class Pipeline(ABC):
    """Base class of every pipeline; subclasses set ``name``, ``description``, ``Params``."""

    name: ClassVar[str]
    description: ClassVar[str]
    Params: ClassVar[type]

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        if getattr(cls, "__abstractmethods__", None):
            return  # an intermediate base class
        for attr in ("name", "description", "Params"):
            if not hasattr(cls, attr):
                raise TypeError(f"pipeline {cls.__qualname__} must set '{attr}'")
        if not is_dataclass(cls.Params):
            raise TypeError(f"pipeline {cls.__qualname__}: Params must be a dataclass")

    @abstractmethod
    def stack(self, params: Any) -> Stack:
        """The origami Stack this case describes (exported by ``spaced-origami export``)."""

    @abstractmethod
    def run(self, params: Any, ctx: RunContext) -> PipelineResult:
        """Compute what the outputs need and return them; nothing is written here."""

    def run_grid(self, params: Any, grid: dict[str, list], ctx: RunContext) -> Any:
        """Evaluate a whole ``[sweep]`` grid at once (xarray.Dataset); optional."""
        raise NotImplementedError(f"pipeline '{self.name}' has no vectorised sweep")

    @classmethod
    def supports_grid(cls) -> bool:
        """Whether this pipeline evaluates sweeps vectorised (overrides :meth:`run_grid`)."""
        return cls.run_grid is not Pipeline.run_grid
