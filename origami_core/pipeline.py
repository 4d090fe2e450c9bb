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

__all__ = ["Pipeline", "RunContext", "PipelineResult"]


@dataclass
class RunContext:
    """How a pipeline should run: quick settings for tests, progress bars, where to write."""

    quick: bool = False
    progress: bool = True
    out_dir: Path | None = None
    figures: bool = True  # False inside sweeps: a pipeline may skip building figures
    yes: bool = False  # --yes: run past the size guards (e.g. the acoustic mesh estimate)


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
