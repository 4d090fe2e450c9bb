"""Pipelines: discovery through entry points, one run of a case, atomic outputs.

A pipeline is a class registered in the entry-point group
``spaced_origami.pipelines`` (see pyproject.toml).  The core never imports a
physics package by name; it only loads what the entry points name.  A pipeline
class has::

    name: str              # the value of ``[case] pipeline``
    description: str       # one line for ``spaced-origami list``
    Params: type           # dataclass validated from ``[params]`` (origami_core.cases.param)
    def run(self, params, ctx: RunContext) -> PipelineResult

and computes only what its outputs need.  :func:`run_case` writes
``<out>/<case>/result.nc`` (NetCDF, atomically), ``figures/*.png`` and
``summary.json``; an existing run directory is kept unless ``force``.
"""

from __future__ import annotations

import json
import logging
import os
import shutil
import tempfile
import time
from dataclasses import asdict
from importlib.metadata import entry_points, version
from pathlib import Path
from typing import Any

import numpy as np

from .cases import Case, CaseError, load_case, parse_params
from .pipeline import PipelineResult, RunContext

__all__ = [
    "RunContext",
    "PipelineResult",
    "pipelines",
    "get_pipeline",
    "run_case",
    "write_dataset",
    "write_json",
    "RunExistsError",
]

log = logging.getLogger("spaced_origami")
GROUP = "spaced_origami.pipelines"


class RunExistsError(FileExistsError):
    """The run directory exists and ``force`` was not given."""


def pipelines() -> dict[str, Any]:
    """All registered pipelines by name; a pipeline that fails to import maps to its error."""
    found: dict[str, Any] = {}
    for ep in entry_points(group=GROUP):
        try:
            found[ep.name] = ep.load()
        except Exception as exc:  # report, never crash `list` because one package is broken
            found[ep.name] = exc
    return found


def get_pipeline(name: str) -> Any:
    """Instantiate the pipeline registered under ``name``.

    ``name`` may also be ``"package.module:Class"`` for a pipeline that is not
    registered as an entry point (a user's own, or a test's).
    """
    if ":" in name:
        import importlib

        mod, _, attr = name.partition(":")
        try:
            return getattr(importlib.import_module(mod), attr)()
        except (ImportError, AttributeError) as exc:
            raise CaseError(f"[case] pipeline = '{name}' cannot be imported: {exc}") from exc
    found = pipelines()
    if name not in found:
        import difflib

        close = difflib.get_close_matches(name, found, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else f"; known: {', '.join(sorted(found))}"
        raise CaseError(f"[case] pipeline = '{name}' is not a registered pipeline{hint}")
    cls = found[name]
    if isinstance(cls, Exception):
        raise CaseError(f"pipeline '{name}' could not be loaded: {cls}")
    return cls()


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, float) and not np.isfinite(value):
        return None if np.isnan(value) else ("inf" if value > 0 else "-inf")
    return value


def _atomic(path: Path, write) -> None:
    """Write through a temporary file in the same folder, then rename over ``path``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(Path(tmp))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json(path: Path, data: dict[str, Any]) -> None:
    """Atomically write ``data`` as indented JSON (numpy scalars converted)."""
    _atomic(Path(path), lambda p: p.write_text(json.dumps(_jsonable(data), indent=2) + "\n"))


def write_dataset(path: Path, ds: Any) -> None:
    """Atomically write an xarray Dataset to NetCDF (h5netcdf engine; complex allowed)."""
    ds = ds.copy()
    for key, value in list(ds.attrs.items()):
        if isinstance(value, bool | np.bool_):
            ds.attrs[key] = int(value)
        elif isinstance(value, dict | list | tuple) or value is None:
            ds.attrs[key] = json.dumps(_jsonable(value))
    _atomic(Path(path), lambda p: ds.to_netcdf(p, engine="h5netcdf", invalid_netcdf=True))


def _params_attrs(params: Any) -> str:
    try:
        return json.dumps(_jsonable(asdict(params)))
    except TypeError:
        return repr(params)


def run_case(
    case: Case | str | Path,
    out: str | Path = "runs",
    *,
    force: bool = False,
    quick: bool = False,
    progress: bool = True,
    params_override: dict[str, Any] | None = None,
) -> Path:
    """Run one case and write its outputs; returns the run directory.

    The outputs are computed in full before anything is written; the run
    directory is assembled in a temporary sibling and swapped in, so an
    interrupted run never leaves a half-written result behind.
    """
    if not isinstance(case, Case):
        case = load_case(case)
    pipe = get_pipeline(case.pipeline)
    raw = dict(case.params)
    raw.update(params_override or {})
    params = parse_params(pipe.Params, raw)
    run_dir = Path(out) / case.name
    if run_dir.exists() and not force:
        raise RunExistsError(f"{run_dir} exists; pass --force to overwrite it")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t0 = time.perf_counter()
    ctx = RunContext(quick=quick, progress=progress, out_dir=run_dir)
    result = pipe.run(params, ctx)
    wall = time.perf_counter() - t0
    ds = result.dataset
    ds.attrs.update(
        case=case.name,
        pipeline=case.pipeline,
        case_file=str(case.path) if case.path else "",
        params=_params_attrs(params),
        package_version=version("spaced-origami"),
        wall_time_s=wall,
        quick=int(quick),
    )
    summary = {"case": case.name, "pipeline": case.pipeline, "wall_time_s": wall,
               "quick": quick, **result.summary}

    staging = Path(tempfile.mkdtemp(dir=run_dir.parent if run_dir.parent.exists() else None,
                                    prefix=f".{case.name}."))
    run_dir.parent.mkdir(parents=True, exist_ok=True)
    try:
        write_dataset(staging / "result.nc", ds)
        (staging / "figures").mkdir()
        for name, fig in result.figures.items():
            fig.savefig(staging / "figures" / f"{name}.png", dpi=120, bbox_inches="tight")
            plt.close(fig)
        write_json(staging / "summary.json", summary)
        if run_dir.exists():
            old = run_dir.with_name(f".{run_dir.name}.old")
            shutil.rmtree(old, ignore_errors=True)
            os.replace(run_dir, old)
            os.replace(staging, run_dir)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(staging, run_dir)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    log.info("wrote %s in %.2f s", run_dir, wall)
    return run_dir
