"""Parameter sweeps declared in a case file's ``[sweep]`` table.

::

    [sweep]
    eta_deg = [30, 45, 60]                       # a list of values
    d = { start = 0.01, stop = 0.08, num = 8 }   # or a linspace
    # the grid is the Cartesian product of all keys

Each key is a key of the pipeline's ``[params]`` (validated the same way).  The
grid is counted before any array is built: more than :data:`MAX_POINTS` points
are refused, and more than :data:`MAX_POINTS_WITHOUT_YES` per-point runs need
``yes``.  A pipeline that can evaluate a whole grid at once provides
``run_grid(params, grid, ctx) -> xarray.Dataset`` and is called once.
Otherwise every point is one run of the pipeline, executed in a local process
pool (default; its workers die with the sweep) or on a dask.distributed cluster
(``scheduler="tcp://..."``).

A sweep holds the lock of its run folder.  Every finished point is written at
once to ``<run>/points/<index>.json`` (atomically), so an interrupted sweep
keeps its work and a rerun computes only the missing points.  Ctrl-C cancels the
pending points at once, lets running pool points finish within
:data:`INTERRUPT_GRACE_S` (keeping them), terminates the rest and stops within
about two seconds (the CLI exits 130).  A point file is
trusted only if it validates (:func:`load_point`): its index, its parameters,
numeric values and a finite wall time; otherwise it is recomputed and the log
names the file.  ``force`` recomputes every point (in a staging folder: the old
run stays until the new one is complete).  When all points are done they are
assembled into one labelled dataset ``result.nc`` (dims = the swept keys,
variables = the numeric headline values of each point) with ``summary.json``
and figures; these are written into a staging folder next to the run and the
whole run swapped in, so a sweep is finished (``summary.json`` present) only
when every output is in place.
"""

from __future__ import annotations

import ctypes
import itertools
import json
import logging
import math
import os
import re
import shutil
import signal
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any

import numpy as np

from .cases import Case, CaseError, case_keys, parse_params
from .pipeline import Pipeline
from .runner import (
    RunContext,
    RunExistsError,
    get_pipeline,
    import_pipeline,
    imported_pipelines,
    prepare_out,
    run_lock,
    stage_dir,
    swap_in,
    write_dataset,
    write_json,
)
from .validation import ConvergenceError

__all__ = ["sweep_grid", "sweep_size", "run_sweep", "load_point", "MAX_POINTS_WITHOUT_YES",
           "MAX_POINTS"]

log = logging.getLogger("spaced_origami")
MAX_POINTS_WITHOUT_YES = 2000
#: No sweep, vectorised or not, with or without ``yes``, has more points than this.
MAX_POINTS = 1_000_000
_POINT_FORMAT = 1
_OUTPUTS = ("result.nc", "summary.json")  # a sweep with both (and its figures) is finished
_SCHEDULER = re.compile(r"(tcp|tls|inproc|ucx|ws|wss)://\S+|[\w.-]+:\d+")


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _axis_size(key: str, spec: Any) -> int:
    """The number of values of one ``[sweep]`` key, checked without building them."""
    if isinstance(spec, dict):
        extra = set(spec) - {"start", "stop", "num"}
        if extra or not {"start", "stop", "num"} <= set(spec):
            raise CaseError(f"[sweep] {key} must be a list or {{start, stop, num}}")
        for end in ("start", "stop"):
            v = spec[end]
            if not _is_number(v) or not math.isfinite(v):
                raise CaseError(f"[sweep] {key}.{end} = {v!r} must be a finite number")
        num = spec["num"]
        if not isinstance(num, int) or isinstance(num, bool) or num < 1:
            raise CaseError(f"[sweep] {key}.num = {num!r} must be an integer >= 1")
        return num
    if isinstance(spec, list):
        if not spec:
            raise CaseError(f"[sweep] {key} is empty: the sweep would run 0 points")
        return len(spec)
    raise CaseError(f"[sweep] {key} must be a list or {{start, stop, num}}, got {spec!r}")


def sweep_size(case: Case, pipe: Any) -> int:
    """Count the grid points of ``case.sweep`` (keys and shapes checked, no values built);
    more than :data:`MAX_POINTS` is a :class:`CaseError`."""
    keys = case_keys(pipe.Params)
    n = 1
    for key, spec in case.sweep.items():
        if key not in keys:
            import difflib

            close = difflib.get_close_matches(key, keys, n=1, cutoff=0.6)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise CaseError(f"unknown key '{key}' in [sweep]{hint}")
        n *= _axis_size(key, spec)
    if n > MAX_POINTS:
        raise CaseError(f"the sweep would run {n} points; at most {MAX_POINTS} are allowed")
    return n


def sweep_grid(case: Case, pipe: Any) -> dict[str, list]:
    """The swept values per key, counted first (:func:`sweep_size`), then validated
    value by value against the pipeline's Params."""
    sweep_size(case, pipe)
    grid: dict[str, list] = {}
    for key, spec in case.sweep.items():
        if isinstance(spec, dict):
            values = np.linspace(spec["start"], spec["stop"], spec["num"]).tolist()
        else:
            values = list(spec)
        for v in values:  # validate each value through the Params rules
            parse_params(pipe.Params, {**case.params, key: v}, where="sweep")
        grid[key] = values
    return grid


def _run_point(pipeline: str, params: dict[str, Any], quick: bool,
               imports: tuple[str, ...] = (), yes: bool = False) -> dict[str, Any]:
    """One sweep point: run the pipeline, keep its numeric headline values."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    for spec in imports:  # a worker process re-imports what --import-pipeline named
        import_pipeline(spec)
    pipe = get_pipeline(pipeline)
    p = parse_params(pipe.Params, params)
    t0 = time.perf_counter()
    try:
        res = pipe.run(p, RunContext(quick=quick, progress=False, figures=False, yes=yes))
    except ConvergenceError as exc:
        raise ConvergenceError(f"sweep point {params}: {exc}") from None
    for fig in res.figures.values():
        plt.close(fig)
    out = {k: v for k, v in res.summary.items()
           if isinstance(v, int | float | bool | np.number) and not isinstance(v, str)}
    out["point_wall_time_s"] = time.perf_counter() - t0
    out[_ATTRS] = {k: _value_attrs(k, res.dataset) for k in out}
    return out


_ATTRS = "__attrs__"  # the key of a point's result that carries units and long names
#: Units read from the name of a summary value where its dataset has no such variable.
_SUFFIX_UNITS = (("_deg", "deg"), ("_m2K_per_W", "m2 K W-1"), ("_W_per_m2K", "W m-2 K-1"),
                 ("_W_per_m2", "W m-2"), ("_m3", "m3"), ("_m2", "m2"), ("_hz", "Hz"),
                 ("_Hz", "Hz"), ("_s", "s"), ("_m", "m"), ("_K", "K"), ("_W", "W"),
                 ("_N_per_m", "N m-1"), ("_N", "N"), ("_Pa", "Pa"))


def _value_attrs(name: str, dataset: Any) -> dict[str, str]:
    """``units`` and ``long_name`` of a summary value: the pipeline dataset's own attrs
    where it has a variable (or coordinate, or attr) of that name, else the unit its name
    ends in (``_deg``, ``_m``, ``_s``, ...; "1" for ratios, counts and flags)."""
    attrs: dict[str, str] = {}
    try:
        var = dataset[name] if name in dataset.variables else None
    except (TypeError, KeyError, AttributeError):
        var = None
    if var is not None:
        for key in ("units", "long_name"):
            if isinstance(var.attrs.get(key), str):
                attrs[key] = var.attrs[key]
    if "units" not in attrs:
        attrs["units"] = next((u for suffix, u in _SUFFIX_UNITS if name.endswith(suffix)),
                              "1")
    attrs.setdefault("long_name", name.replace("_", " "))
    return attrs


def _read_attrs(path: Path) -> dict[str, dict[str, str]]:
    """The units and long names a point file carries (empty for an older file)."""
    try:
        attrs = json.loads(path.read_text()).get("attrs")
    except (OSError, ValueError, AttributeError):
        return {}
    if not isinstance(attrs, dict):
        return {}
    return {k: {a: v for a, v in d.items() if isinstance(v, str)} for k, d in attrs.items()
            if isinstance(d, dict)}


def _point_record(i: int, params: dict[str, Any], values: dict[str, Any],
                  attrs: dict[str, Any] | None = None) -> dict[str, Any]:
    return {"format": _POINT_FORMAT, "point": i, "params": params, "values": values,
            "attrs": attrs or {}}


def load_point(path: Path, i: int, params: dict[str, Any]) -> dict[str, Any] | None:
    """The values of point ``i`` from ``path`` if the file validates, else None.

    Valid: a JSON object of this format with index ``i``, exactly the point's
    ``params``, and ``values`` mapping names to numbers (None where the pipeline
    reported NaN) with a finite ``point_wall_time_s``.
    """
    try:
        rec = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError, RecursionError):
        return None
    if not isinstance(rec, dict) or rec.get("format") != _POINT_FORMAT or rec.get("point") != i:
        return None
    if rec.get("params") != json.loads(json.dumps(params)):
        return None
    values = rec.get("values")
    if not isinstance(values, dict) or not values:
        return None
    if not all(v is None or isinstance(v, bool) or (_is_number(v) and math.isfinite(v))
               or v in ("inf", "-inf") for v in values.values()):
        return None
    wall = values.get("point_wall_time_s")
    if not _is_number(wall) or not math.isfinite(wall) or wall < 0:
        return None
    return values


def _dask_client(address: str):
    if not isinstance(address, str) or not _SCHEDULER.fullmatch(address):
        raise CaseError(f"--scheduler {address!r} is not a scheduler address "
                        "(tcp://host:port, tls://host:port, ...)")
    try:
        from distributed import Client
    except ImportError as exc:  # pragma: no cover - extra not installed
        raise CaseError("--scheduler needs the 'distributed' extra: "
                        "pip install 'spaced-origami[distributed]'") from exc
    try:
        return Client(address, timeout="5s")
    except Exception as exc:  # OSError, TimeoutError, TypeError (tls without security), ...
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise CaseError(f"cannot reach the dask scheduler at {address}: {msg}") from exc


def _is_vectorised(pipe: Pipeline) -> bool:
    return type(pipe).supports_grid()


def run_sweep(case: Case, out: str | Path = "runs", *, force: bool = False, quick: bool = False,
              progress: bool = True, scheduler: str | None = None, yes: bool = False,
              workers: int | None = None) -> Path:
    """Run the case's ``[sweep]`` grid; returns the run directory (see module doc)."""
    pipe = get_pipeline(case.pipeline)
    vectorised = _is_vectorised(pipe) and scheduler is None
    n = sweep_size(case, pipe)
    if n > MAX_POINTS_WITHOUT_YES and not yes and not vectorised:
        raise CaseError(f"the sweep would run {n} points (> {MAX_POINTS_WITHOUT_YES}); "
                        "pass --yes to run it")
    if workers is not None and not 1 <= workers <= 1024:
        raise CaseError(f"--workers {workers} is outside the allowed range [1, 1024]")
    grid = sweep_grid(case, pipe)
    out = prepare_out(out)
    with run_lock(out, case.name):
        return _sweep_locked(case, pipe, grid, out / case.name, force=force, quick=quick,
                             progress=progress, scheduler=scheduler, workers=workers,
                             vectorised=vectorised, yes=yes)


def _sweep_locked(case: Case, pipe: Any, grid: dict[str, list], run_dir: Path, *,
                  force: bool, quick: bool, progress: bool, scheduler: str | None,
                  workers: int | None, vectorised: bool, yes: bool) -> Path:
    keys = list(grid)
    shape = tuple(len(grid[k]) for k in keys)
    n = math.prod(shape)
    manifest = json.loads(json.dumps(
        {"pipeline": case.pipeline, "params": case.params, "grid": grid, "quick": quick}))
    exists = run_dir.exists() or run_dir.is_symlink()
    if exists and not force:
        old = run_dir / "sweep.json"
        try:
            same = old.is_file() and json.loads(old.read_text()) == manifest
        except (OSError, ValueError):
            same = False
        if not same:
            raise RunExistsError(f"{run_dir} holds a different run; pass --force to replace it")
        if all((run_dir / f).is_file() for f in _OUTPUTS):
            raise RunExistsError(f"{run_dir} is a finished sweep; pass --force to recompute it")
    # --force recomputes everything in a staging folder; the old run stays until the end
    work = stage_dir(run_dir.parent, case.name) if exists and force else run_dir
    points_dir = work / "points"
    try:
        points_dir.mkdir(parents=True, exist_ok=True)
        write_json(work / "sweep.json", manifest)
        t0 = time.perf_counter()
        if vectorised:
            params = parse_params(pipe.Params, case.params)
            ds = pipe.run_grid(params, grid, RunContext(quick=quick, progress=progress, yes=yes))
            computed, reused = n, 0
        else:
            combos = list(itertools.product(*(grid[k] for k in keys)))
            point_params = [{**case.params, **dict(zip(keys, c, strict=True))} for c in combos]
            rows, computed, attrs = _points(case, point_params, points_dir, quick, progress,
                                            scheduler, workers, yes)
            reused = n - computed
            ds = _assemble(rows, keys, grid, shape, attrs, pipe.Params)
        wall = time.perf_counter() - t0
        ds.attrs.update(case=case.name, pipeline=case.pipeline, sweep_points=n,
                        computed_points=computed, reused_points=reused, wall_time_s=wall)
        summary = {"case": case.name, "pipeline": case.pipeline, "sweep_points": n,
                   "computed_points": computed, "reused_points": reused,
                   "wall_time_s": wall, "swept": keys}
        _finish(work, run_dir, ds, keys, summary)
    except BaseException:
        if work != run_dir:
            shutil.rmtree(work, ignore_errors=True)
        raise
    return run_dir


def _finish(work: Path, run_dir: Path, ds: Any, keys: list[str], summary: dict) -> None:
    """Write result.nc, figures and summary.json into a staging copy of the run and swap
    it in: the run shows ``summary.json`` only once every output is in place."""
    final = stage_dir(run_dir.parent, run_dir.name)
    try:
        for item in work.iterdir():  # the points and the manifest, hard-linked (same folder)
            if item.is_dir():
                shutil.copytree(item, final / item.name, copy_function=_link_or_copy)
            else:
                _link_or_copy(item, final / item.name)
        write_dataset(final / "result.nc", ds)
        _sweep_figures(ds, keys, final / "figures")
        write_json(final / "summary.json", summary)
        swap_in(final, run_dir)
    except BaseException:
        shutil.rmtree(final, ignore_errors=True)
        raise
    if work != run_dir:
        shutil.rmtree(work, ignore_errors=True)


def _link_or_copy(src: str | Path, dst: str | Path) -> None:
    try:
        os.link(src, dst)
    except OSError:
        shutil.copy2(src, dst)


def _die_with_parent(parent: int) -> None:
    """Pool worker initializer: the worker is killed when the sweep process dies (even by
    SIGKILL): PR_SET_PDEATHSIG on Linux, and a check that the parent is still there."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):  # pragma: no cover - no libc prctl
            pass
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(1)


def _points(case: Case, point_params: list[dict[str, Any]], points_dir: Path, quick: bool,
            progress: bool, scheduler: str | None, workers: int | None, yes: bool = False
            ) -> tuple[list[dict[str, Any]], int, dict[str, dict[str, str]]]:
    """Load the valid point files, compute the rest; returns (values per point, computed,
    units and long names per value)."""
    n = len(point_params)
    rows: list[dict[str, Any] | None] = []
    for i, params in enumerate(point_params):
        path = points_dir / f"{i}.json"
        row = load_point(path, i, params) if path.exists() else None
        if row is None and path.exists():
            log.warning("sweep %s: point file %s is invalid or stale; recomputing it",
                        case.name, path)
        rows.append(row)
    # a point lacking a value that the other points have is damaged too
    names = [set(r) for r in rows if r is not None]
    if names:
        common = max(names, key=lambda s: (names.count(s), len(s)))
        for i, r in enumerate(rows):
            if r is not None and not common <= set(r):
                log.warning("sweep %s: point file %s lacks %s; recomputing it", case.name,
                            points_dir / f"{i}.json", ", ".join(sorted(common - set(r))))
                rows[i] = None
    todo = [i for i in range(n) if rows[i] is None]
    attrs: dict[str, dict[str, str]] = {}
    for i in (i for i in range(n) if rows[i] is not None):
        attrs = _read_attrs(points_dir / f"{i}.json")
        if attrs:
            break
    log.info("sweep %s: %d points, %d already done", case.name, n, n - len(todo))
    for i, values in _compute(case, point_params, todo, quick, progress, scheduler, workers,
                              n - len(todo), yes):
        point_attrs = values.pop(_ATTRS, {})
        attrs = attrs or point_attrs
        write_json(points_dir / f"{i}.json",
                   _point_record(i, point_params[i], values, point_attrs))
        rows[i] = json.loads(json.dumps(values))
    return rows, len(todo), attrs


def _compute(case: Case, point_params: list[dict[str, Any]], todo: list[int], quick: bool,
             progress: bool, scheduler: str | None, workers: int | None, initial: int,
             yes: bool = False):
    """Yield (index, values) of the ``todo`` points as they finish."""
    from tqdm import tqdm

    imports = imported_pipelines()
    bar = tqdm(total=len(point_params), initial=initial, disable=not progress,
               desc=case.name, unit="pt")
    try:
        if not todo:
            return
        if scheduler is not None:
            client = _dask_client(scheduler)
            try:
                futs = {client.submit(_run_point, case.pipeline, point_params[i], quick,
                                      imports, yes, pure=False): i for i in todo}
                from distributed import as_completed

                try:
                    for fut in as_completed(futs):
                        yield futs[fut], fut.result()
                        bar.update()
                except BaseException:  # Ctrl-C or a failed point: drop the queued points
                    client.cancel(list(futs))
                    raise
            finally:
                client.close()
        elif (workers or os.cpu_count() or 1) == 1 or len(todo) <= 1:
            for i in todo:
                yield i, _run_point(case.pipeline, point_params[i], quick, imports, yes)
                bar.update()
        else:
            yield from _pool_points(case, point_params, todo, quick, imports, yes, workers, bar)
    finally:
        bar.close()


#: On Ctrl-C, a running pool point gets this long to finish before its worker is killed.
INTERRUPT_GRACE_S = 0.75


def _ignore_sigint_and_die_with_parent(parent: int) -> None:
    """Pool worker initializer: Ctrl-C is the sweep's to handle (a terminal sends SIGINT to
    the whole process group; a worker that raised KeyboardInterrupt would break the pool),
    and the worker dies with the sweep (:func:`_die_with_parent`)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent(parent)


def _pool_points(case: Case, point_params: list[dict[str, Any]], todo: list[int], quick: bool,
                 imports: tuple[str, ...], yes: bool, workers: int | None, bar: Any):
    """Yield (index, values) of the ``todo`` points from a local process pool.

    Ctrl-C (KeyboardInterrupt in the sweep process) stops the sweep within about two
    seconds: the points that finish within :data:`INTERRUPT_GRACE_S` are yielded (so the
    caller keeps them), then the workers are terminated, which fails every other point
    at once (the pool is broken on purpose: cancelling the queued futures first races
    with the pool's own clean-up in Python 3.11), and the interrupt is re-raised.
    A failed point terminates the other workers the same way.
    """
    pool = ProcessPoolExecutor(max_workers=min(workers or os.cpu_count() or 1, len(todo)),
                               initializer=_ignore_sigint_and_die_with_parent,
                               initargs=(os.getpid(),))
    pending: dict[Any, int] = {}
    try:
        for i in todo:
            pending[pool.submit(_run_point, case.pipeline, point_params[i], quick, imports,
                                yes)] = i
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                i = pending.pop(fut)
                yield i, fut.result()
                bar.update()
    except KeyboardInterrupt:
        log.warning("sweep %s interrupted: keeping the points that finish within %.2g s, "
                    "stopping the other %d", case.name, INTERRUPT_GRACE_S, len(pending))
        kept: list[tuple[int, dict[str, Any]]] = []
        deadline = time.monotonic() + INTERRUPT_GRACE_S
        while pending and (left := deadline - time.monotonic()) > 0:
            finished, _ = wait(pending, timeout=left, return_when=FIRST_COMPLETED)
            for fut in finished:
                i = pending.pop(fut)
                if fut.exception() is None:
                    kept.append((i, fut.result()))
        _terminate_workers(pool)
        for i, values in kept:
            yield i, values
            bar.update()
        raise
    finally:
        if pending:  # interrupted, a failed point or a closed consumer: stop the rest now
            _terminate_workers(pool)
        pool.shutdown(wait=not pending)


def _terminate_workers(pool: ProcessPoolExecutor) -> None:
    """Kill the pool's worker processes (those still running a point) and reap them."""
    procs = list((getattr(pool, "_processes", None) or {}).values())
    for proc in procs:
        if proc.is_alive():
            proc.terminate()
    deadline = time.monotonic() + 0.5
    for proc in procs:
        proc.join(max(0.0, deadline - time.monotonic()))
        if proc.is_alive():
            proc.kill()
            proc.join(0.1)


def _assemble(rows: list[dict[str, Any]], keys: list[str], grid: dict[str, list],
              shape: tuple[int, ...], attrs: dict[str, dict[str, str]] | None = None,
              params_cls: type | None = None):
    """One Dataset over the swept keys: a variable per headline value (in the pipeline's
    summary order) with its units and long name, a coordinate per key with the unit and
    the meaning its Params field declares."""
    import xarray as xr

    def number(v: Any) -> float:
        if v is None:
            return np.nan
        if isinstance(v, str):
            return math.inf if v == "inf" else -math.inf
        return float(v)

    attrs = attrs or {}
    names = list(dict.fromkeys(k for r in rows for k in r))
    data = {}
    for name in names:
        vals = np.array([number(r.get(name)) for r in rows]).reshape(shape)
        meta = dict(attrs.get(name) or _value_attrs(name, {}))
        if name == "point_wall_time_s":
            meta = {"units": "s", "long_name": "wall time of the point's run"}
        data[name] = (keys, vals, meta)
    fields = case_keys(params_cls) if params_cls is not None else {}
    coords = {}
    for k in keys:
        f = fields.get(k)
        meta = f.metadata if f is not None else {}
        values = np.asarray(grid[k])
        unit = "deg" if k.endswith("_deg") else (meta.get("unit") or
                                                 ("1" if values.dtype.kind in "iuf" else ""))
        coord_attrs = {"long_name": meta.get("doc") or k.replace("_", " ")}
        if unit:
            coord_attrs["units"] = unit
        coords[k] = (k, values, coord_attrs)
    return xr.Dataset(data, coords=coords)


#: At most this many outputs (rows) and slices of a third swept key (columns) are drawn.
MAX_SWEEP_PANELS = 6


def _label(da: Any, name: str) -> str:
    """``long name [units]`` of a variable or coordinate."""
    long = da.attrs.get("long_name") or name
    unit = da.attrs.get("units")
    return f"{long} [{unit}]" if unit else long


def _sweep_outputs(ds: Any, keys: list[str]) -> list[str]:
    """The variables worth plotting: numeric (not boolean) outputs that vary over the grid,
    in the pipeline's order; a value that is the same at every point (an echoed input or a
    constant) and the points' wall time are left out."""
    names = []
    for v in ds.data_vars:
        da = ds[v]
        if v == "point_wall_time_s" or v in keys or da.dtype.kind not in "fiu":
            continue
        vals = da.values[np.isfinite(da.values)] if da.dtype.kind == "f" else da.values
        if vals.size and np.ptp(vals) > 1e-12 * max(1.0, float(np.max(np.abs(vals)))):
            names.append(v)
    return names[:MAX_SWEEP_PANELS]


def _sweep_figures(ds, keys: list[str], folder: Path) -> None:
    """Small multiples of the sweep (``figures/sweep.png``): one row per output that varies
    (:func:`_sweep_outputs`), a line over one swept key or a map over two, one column per
    value of a third swept key (at most :data:`MAX_SWEEP_PANELS`, evenly picked); further
    keys at their first value (named in the title).  Labels carry long names and units."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    names = _sweep_outputs(ds, keys) or [v for v in ds.data_vars
                                         if v != "point_wall_time_s"
                                         and ds[v].dtype.kind in "fiu"][:1]
    if not names:
        return
    varying = [k for k in keys if ds.sizes.get(k, 1) > 1]
    facet = varying[2] if len(varying) >= 3 else None
    fixed = [k for k in keys if k not in varying[:3]]
    if facet is not None:
        n = ds.sizes[facet]
        cols = sorted(set(np.linspace(0, n - 1, min(n, MAX_SWEEP_PANELS)).round().astype(int)))
    else:
        cols = [None]
    fig, axes = plt.subplots(len(names), len(cols), figsize=(3.6 * len(cols) + 0.6,
                                                              2.9 * len(names) + 0.8),
                             squeeze=False, layout="constrained")
    for r, name in enumerate(names):
        da = ds[name].isel({k: 0 for k in fixed if k in ds[name].dims})
        vmin, vmax = float(np.nanmin(da.values)), float(np.nanmax(da.values))
        for c, j in enumerate(cols):
            ax = axes[r][c]
            sub = da.isel({facet: j}) if facet is not None else da
            if len(varying) >= 2:
                x, y = varying[0], varying[1]
                pc = ax.pcolormesh(ds[x].values, ds[y].values,
                                   np.asarray(sub.transpose(y, x).values, float),
                                   shading="auto", cmap="viridis", vmin=vmin, vmax=vmax)
                ax.set_ylabel(_label(ds[y], y), fontsize=8)
                if c == len(cols) - 1:
                    fig.colorbar(pc, ax=axes[r].tolist()).set_label(_label(ds[name], name),
                                                                   fontsize=8)
            elif len(varying) == 1:
                ax.plot(ds[varying[0]].values, sub.values, "o-", ms=3)
                ax.set_ylabel(_label(ds[name], name), fontsize=8)
            else:
                ax.plot([0], [float(sub)], "o")
                ax.set_xticks([])
                ax.set_ylabel(_label(ds[name], name), fontsize=8)
            if varying:
                ax.set_xlabel(_label(ds[varying[0]], varying[0]), fontsize=8)
            if facet is not None:
                v = ds[facet].values[j]
                unit = ds[facet].attrs.get("units", "")
                ax.set_title(f"{facet} = {v:g} {unit if unit != '1' else ''}".strip()
                             if isinstance(v, int | float | np.number) else f"{facet} = {v}",
                             fontsize=9)
            ax.tick_params(labelsize=8)
    at = ", ".join(f"{k} = {ds[k].values[0]}" for k in fixed)
    fig.suptitle(f"{ds.attrs.get('case', 'sweep')}: sweep over {' x '.join(keys)}"
                 + (f" (at {at})" if at else "") + " (beyond the paper)", fontsize=10)
    fig.savefig(folder / "sweep.png", dpi=110)
    plt.close(fig)
