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

import contextlib
import difflib
import errno
import fcntl
import importlib
import json
import logging
import os
import re
import secrets
import shutil
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import asdict
from importlib.metadata import entry_points, version
from pathlib import Path
from typing import Any

import numpy as np

from .cases import Case, CaseError, load_case, parse_params
from .pipeline import Pipeline, PipelineResult, RunContext

__all__ = [
    "RunContext",
    "PipelineResult",
    "pipelines",
    "get_pipeline",
    "run_case",
    "write_dataset",
    "write_json",
    "write_atomic",
    "RunExistsError",
    "RunLockedError",
    "import_pipeline",
    "imported_pipelines",
    "prepare_out",
    "run_lock",
    "stage_dir",
    "swap_in",
]

log = logging.getLogger("spaced_origami")
GROUP = "spaced_origami.pipelines"


class RunExistsError(FileExistsError):
    """The run directory exists and ``force`` was not given."""


_IMPORT_SPEC = re.compile(r"[A-Za-z_]\w*(\.[A-Za-z_]\w*)*:[A-Za-z_]\w*")
_IMPORTED: dict[str, str] = {}  # pipeline name -> "module:Class" (--import-pipeline)


def import_pipeline(spec: str) -> str:
    """Import the pipeline class ``"package.module:Class"`` and make it available by name.

    This *imports and runs* that module's code: the CLI reaches it only through the
    explicit ``--import-pipeline`` option, never from a case file.  Returns the
    pipeline's ``name`` (what ``[case] pipeline`` then names).
    """
    if not isinstance(spec, str) or not _IMPORT_SPEC.fullmatch(spec):
        raise CaseError(f"--import-pipeline {spec!r} must be 'package.module:Class'")
    mod, _, attr = spec.partition(":")
    try:
        cls = getattr(importlib.import_module(mod), attr)
    except Exception as exc:  # ImportError, AttributeError or the module's own failure
        raise CaseError(f"--import-pipeline {spec}: cannot import it: "
                        f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"
                        ) from exc
    name = getattr(cls, "name", None)
    if not (isinstance(cls, type) and issubclass(cls, Pipeline)) or not isinstance(name, str):
        raise CaseError(f"--import-pipeline {spec} is not a pipeline class (a subclass of "
                        "origami_core.pipeline.Pipeline)")
    _IMPORTED[name] = spec
    return name


def imported_pipelines() -> tuple[str, ...]:
    """The ``module:Class`` specs imported so far (passed on to sweep workers)."""
    return tuple(_IMPORTED.values())


_REGISTERED: dict[str, Any] | None = None  # the entry points, loaded once per process
_LOADED: dict[str, Any] = {}  # entry points loaded one by one (get_pipeline)


def _load_entry(ep) -> Any:
    """The class behind one entry point, or the exception that loading it raised."""
    if ep.name not in _LOADED:
        try:
            _LOADED[ep.name] = ep.load()
        except Exception as exc:  # report, never crash `list` because one package is broken
            _LOADED[ep.name] = exc
    return _LOADED[ep.name]


def _load_registered() -> None:
    global _REGISTERED
    _REGISTERED = {ep.name: _load_entry(ep) for ep in entry_points(group=GROUP)}


def _lookup(name: str) -> dict[str, Any]:
    """``{name: class}`` for one pipeline, importing only its module (a run of one case
    then does not import every area: acoustics, mechanics, thermal); otherwise every
    pipeline, for the error message's suggestions."""
    if name in _IMPORTED:
        return {name: _imported_class(_IMPORTED[name])}
    eps = [ep for ep in entry_points(group=GROUP) if ep.name == name]
    if len(eps) == 1:
        return {name: _load_entry(eps[0])}
    return pipelines()


def pipelines() -> dict[str, Any]:
    """All registered pipelines by name; a pipeline that fails to import maps to its error.

    Pipelines imported with :func:`import_pipeline` join (and override) the registered ones.
    """
    if _REGISTERED is None:
        _load_registered()
    found = dict(_REGISTERED or {})
    for name, spec in _IMPORTED.items():
        found[name] = _imported_class(spec)
    return found


def _imported_class(spec: str) -> Any:
    """The class behind an ``import_pipeline`` spec (its module is imported already)."""
    mod, _, attr = spec.partition(":")
    return getattr(importlib.import_module(mod), attr)


def get_pipeline(name: str) -> Any:
    """Instantiate the pipeline registered (or imported) under ``name``.

    A case file is data: it names a pipeline registered in the entry-point group
    ``spaced_origami.pipelines``; nothing is imported because a case file says so.
    """
    if not isinstance(name, str) or ":" in name:
        raise CaseError(f"[case] pipeline = {name!r} is not a registered pipeline name: a case "
                        f"file names only pipelines of the entry-point group '{GROUP}'; "
                        "an unregistered one is run with --import-pipeline module:Class")
    found = _lookup(name)
    if name not in found:
        close = difflib.get_close_matches(name, found, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else f"; known: {', '.join(sorted(found))}"
        raise CaseError(f"[case] pipeline = '{name}' is not a registered pipeline{hint}")
    cls = found[name]
    if isinstance(cls, Exception):
        raise CaseError(f"pipeline '{name}' could not be loaded: {cls}")
    if not (isinstance(cls, type) and issubclass(cls, Pipeline)):
        raise CaseError(f"pipeline '{name}' is not a subclass of origami_core.pipeline.Pipeline")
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


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _follow_umask(path: Path) -> None:
    """Give a file made by mkstemp (0600) or a folder made by mkdtemp (0700) the mode
    any other file the user writes gets: 0666 / 0777 less the umask."""
    mode = 0o777 if path.is_dir() else 0o666
    os.chmod(path, mode & ~_umask())


def write_atomic(path: Path, write: Callable[[Path], Any]) -> None:
    """Write through a temporary file in the same folder, then rename over ``path``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(Path(tmp))
        _follow_umask(Path(tmp))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


class RunLockedError(FileExistsError):
    """Another process is running the same case into the same folder."""


def prepare_out(out: str | Path) -> Path:
    """Create the output folder ``out`` (one line naming it when it cannot be a folder)."""
    out = Path(out)
    if out.is_symlink() and not out.exists():
        raise CaseError(f"--out {out} is a dangling symbolic link")
    if out.exists() and not out.is_dir():
        raise CaseError(f"--out {out} exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    return out


@contextlib.contextmanager
def run_lock(out: Path, name: str) -> Iterator[Path]:
    """Hold an exclusive lock on the run ``<out>/<name>`` (the file ``<out>/.<name>.lock``).

    The lock is an ``flock`` on that file, so it dies with its process: a stale lock
    file of a killed run never blocks the next one.  A second run of the same case
    raises :class:`RunLockedError` at once instead of silently replacing the first.
    """
    path = Path(out) / f".{name}.lock"
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                try:
                    holder = path.read_text().strip()
                except OSError:
                    holder = "?"
                raise RunLockedError(f"{Path(out) / name} is being written by another run "
                                     f"(pid {holder or '?'}, lock {path}); wait for it to "
                                     "finish") from exc
            raise
        try:  # the holder we waited on may have removed the file: lock the one that is there
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    try:
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        _remove_leftovers(Path(out), name)
        yield path
    finally:
        with contextlib.suppress(OSError):
            path.unlink()
        os.close(fd)


def _remove_leftovers(out: Path, name: str) -> None:
    """Remove the staging and swapped-out folders a killed run of ``name`` left in ``out``
    (only ``.<name>~*``: '~' is in no run name, so no other case's folders match)."""
    for left in out.glob(f".{name}~*"):
        if left.name.endswith((".tmp", ".old")):
            if left.is_dir() and not left.is_symlink():
                shutil.rmtree(left, ignore_errors=True)
            else:
                left.unlink(missing_ok=True)


def stage_dir(out: Path, name: str) -> Path:
    """A fresh hidden folder ``<out>/.<name>~<random>.tmp`` next to the run (same file
    system as the destination, so the final rename never crosses devices)."""
    staging = Path(tempfile.mkdtemp(dir=out, prefix=f".{name}~", suffix=".tmp"))
    _follow_umask(staging)
    return staging


def swap_in(staging: Path, run_dir: Path) -> None:
    """Rename ``staging`` to ``run_dir``; an existing run is moved aside first and
    removed only once the new one is in place (on failure it is put back)."""
    if not (run_dir.exists() or run_dir.is_symlink()):
        os.replace(staging, run_dir)
        return
    old = run_dir.with_name(f".{run_dir.name}~{secrets.token_hex(4)}.old")
    os.replace(run_dir, old)
    try:
        os.replace(staging, run_dir)
    except BaseException:
        os.replace(old, run_dir)
        raise
    if old.is_symlink() or not old.is_dir():
        old.unlink()
    else:
        shutil.rmtree(old, ignore_errors=True)


def write_json(path: Path, data: dict[str, Any]) -> None:
    """Atomically write ``data`` as indented JSON (numpy scalars converted)."""
    write_atomic(Path(path), lambda p: p.write_text(json.dumps(_jsonable(data), indent=2) + "\n"))


def write_dataset(path: Path, ds: Any) -> None:
    """Atomically write an xarray Dataset to NetCDF (h5netcdf engine; complex allowed)."""
    ds = ds.copy()
    for key, value in list(ds.attrs.items()):
        if isinstance(value, bool | np.bool_):
            ds.attrs[key] = int(value)
        elif isinstance(value, dict | list | tuple) or value is None:
            ds.attrs[key] = json.dumps(_jsonable(value))
    write_atomic(Path(path), lambda p: ds.to_netcdf(p, engine="h5netcdf", invalid_netcdf=True))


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
    yes: bool = False,
) -> Path:
    """Run one case and write its outputs; returns the run directory.

    The run holds the lock of ``<out>/<name>`` (:func:`run_lock`) from before the
    compute to the end.  The outputs are computed in full before anything is
    written; the run directory is assembled in a hidden sibling inside ``out``
    (:func:`stage_dir`) and swapped in (:func:`swap_in`), so an interrupted or
    failed run never leaves a half-written result and never loses the earlier one.
    """
    if not isinstance(case, Case):
        case = load_case(case)
    pipe = get_pipeline(case.pipeline)
    raw = dict(case.params)
    raw.update(params_override or {})
    params = parse_params(pipe.Params, raw)
    out = prepare_out(out)
    run_dir = out / case.name
    with run_lock(out, case.name):
        if (run_dir.exists() or run_dir.is_symlink()) and not force:
            raise RunExistsError(f"{run_dir} exists; pass --force to overwrite it")
        _run_locked(case, pipe, params, run_dir, quick=quick, progress=progress, yes=yes)
    return run_dir


def _run_locked(case: Case, pipe: Any, params: Any, run_dir: Path, *, quick: bool,
                progress: bool, yes: bool) -> None:
    import matplotlib

    matplotlib.use("Agg")

    t0 = time.perf_counter()
    ctx = RunContext(quick=quick, progress=progress, out_dir=run_dir, yes=yes, label=case.name)
    try:
        result = pipe.run(params, ctx)
        wall = time.perf_counter() - t0
        ctx.stage("writing outputs")
        _write_run(case, params, result, run_dir, wall, quick)
    finally:
        ctx.close()
    log.info("wrote %s in %.2f s", run_dir, wall)


def _write_run(case: Case, params: Any, result: PipelineResult, run_dir: Path, wall: float,
               quick: bool) -> None:
    import matplotlib.pyplot as plt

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

    staging = stage_dir(run_dir.parent, case.name)
    try:
        write_dataset(staging / "result.nc", ds)
        write_figures(staging / "figures", result.figures, plt)
        write_json(staging / "summary.json", summary)
        swap_in(staging, run_dir)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise


def write_figures(folder: Path, figures: dict[str, Any], plt: Any) -> None:
    """Save each figure as ``<folder>/<name>.png`` (the folder follows the umask)."""
    folder.mkdir()
    _follow_umask(folder)
    for name, fig in figures.items():
        fig.savefig(folder / f"{name}.png", dpi=120, bbox_inches="tight")
        plt.close(fig)
