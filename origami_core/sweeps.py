"""Parameter sweeps declared in a case file's ``[sweep]`` table.

::

    [sweep]
    eta_deg = [30, 45, 60]                       # a list of values
    d = { start = 0.01, stop = 0.08, num = 8 }   # or a linspace
    # the grid is the Cartesian product of all keys

Each key is a key of the pipeline's ``[params]`` (validated the same way).  A
pipeline that can evaluate a whole grid at once provides
``run_grid(params, grid, ctx) -> xarray.Dataset`` and is called once (the
point-count limit then does not apply: there are no per-point runs).
Otherwise every point is one run of the pipeline, executed in a local process
pool (default) or on a dask.distributed cluster (``scheduler="tcp://..."``).

Every finished point is written at once to ``<run>/points/<index>.json``
(atomically), so an interrupted sweep keeps its work and a rerun computes only
the missing points.  When all points are done they are assembled into one
labelled dataset ``result.nc`` (dims = the swept keys, variables = the numeric
headline values of each point) with ``summary.json`` and figures.
"""

from __future__ import annotations

import itertools
import json
import logging
import os
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any

import numpy as np

from .cases import Case, CaseError, case_keys, parse_params
from .runner import RunContext, get_pipeline, write_dataset, write_json

__all__ = ["sweep_grid", "run_sweep", "MAX_POINTS_WITHOUT_YES"]

log = logging.getLogger("spaced_origami")
MAX_POINTS_WITHOUT_YES = 2000


def sweep_grid(case: Case, pipe: Any) -> dict[str, list]:
    """The swept values per key, validated against the pipeline's Params."""
    keys = case_keys(pipe.Params)
    grid: dict[str, list] = {}
    for key, spec in case.sweep.items():
        if key not in keys:
            import difflib

            close = difflib.get_close_matches(key, keys, n=1, cutoff=0.6)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise CaseError(f"unknown key '{key}' in [sweep]{hint}")
        if isinstance(spec, dict):
            extra = set(spec) - {"start", "stop", "num"}
            if extra or not {"start", "stop", "num"} <= set(spec):
                raise CaseError(f"[sweep] {key} must be a list or {{start, stop, num}}")
            num = spec["num"]
            if not isinstance(num, int) or num < 1:
                raise CaseError(f"[sweep] {key}.num = {num!r} must be an integer >= 1")
            values = np.linspace(spec["start"], spec["stop"], num).tolist()
        elif isinstance(spec, list):
            values = list(spec)
        else:
            raise CaseError(f"[sweep] {key} must be a list or {{start, stop, num}}, got {spec!r}")
        if not values:
            raise CaseError(f"[sweep] {key} is empty: the sweep would run 0 points")
        for v in values:  # validate each value through the Params rules
            parse_params(pipe.Params, {**case.params, key: v}, where="sweep")
        grid[key] = values
    return grid


def _run_point(pipeline: str, params: dict[str, Any], quick: bool) -> dict[str, Any]:
    """One sweep point: run the pipeline, keep its numeric headline values."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pipe = get_pipeline(pipeline)
    p = parse_params(pipe.Params, params)
    t0 = time.perf_counter()
    res = pipe.run(p, RunContext(quick=quick, progress=False, figures=False))
    for fig in res.figures.values():
        plt.close(fig)
    out = {k: v for k, v in res.summary.items()
           if isinstance(v, int | float | bool | np.number) and not isinstance(v, str)}
    out["point_wall_time_s"] = time.perf_counter() - t0
    return out


def _dask_client(address: str):
    try:
        from distributed import Client
    except ImportError as exc:  # pragma: no cover - extra not installed
        raise CaseError("--scheduler needs the 'distributed' extra: "
                        "pip install 'spaced-origami[distributed]'") from exc
    try:
        return Client(address, timeout="5s")
    except (OSError, TimeoutError) as exc:
        raise CaseError(f"cannot reach the dask scheduler at {address}: {exc}") from exc


def run_sweep(case: Case, out: str | Path = "runs", *, force: bool = False, quick: bool = False,
              progress: bool = True, scheduler: str | None = None, yes: bool = False,
              workers: int | None = None) -> Path:
    """Run the case's ``[sweep]`` grid; returns the run directory (see module doc)."""
    pipe = get_pipeline(case.pipeline)
    grid = sweep_grid(case, pipe)
    keys = list(grid)
    shape = tuple(len(grid[k]) for k in keys)
    n = int(np.prod(shape))
    vectorised = hasattr(pipe, "run_grid") and scheduler is None
    if n > MAX_POINTS_WITHOUT_YES and not yes and not vectorised:
        raise CaseError(f"the sweep would run {n} points (> {MAX_POINTS_WITHOUT_YES}); "
                        "pass --yes to run it")
    run_dir = Path(out) / case.name
    points_dir = run_dir / "points"
    manifest = {"pipeline": case.pipeline, "params": case.params, "grid": grid, "quick": quick}
    if run_dir.exists():
        old = run_dir / "sweep.json"
        same = old.is_file() and json.loads(old.read_text()) == json.loads(json.dumps(manifest))
        if force and not same:
            import shutil

            shutil.rmtree(run_dir)
        elif not same:
            raise FileExistsError(f"{run_dir} holds a different run; pass --force to replace it")
        elif (run_dir / "result.nc").exists() and not force:
            raise FileExistsError(f"{run_dir} is a finished sweep; pass --force to recompute "
                                  "the dataset")
    points_dir.mkdir(parents=True, exist_ok=True)
    write_json(run_dir / "sweep.json", manifest)

    combos = list(itertools.product(*(grid[k] for k in keys)))
    todo = [i for i in range(n) if not (points_dir / f"{i}.json").exists()]
    reused = n - len(todo)
    log.info("sweep %s: %d points, %d already done", case.name, n, reused)

    t0 = time.perf_counter()
    if vectorised:
        params = parse_params(pipe.Params, case.params)
        ds = pipe.run_grid(params, grid, RunContext(quick=quick, progress=progress))
        computed = n
    else:
        computed = _run_points(case, combos, todo, points_dir, keys, quick, progress,
                               scheduler, workers)
        ds = _assemble(points_dir, keys, grid, shape)
    wall = time.perf_counter() - t0
    ds.attrs.update(case=case.name, pipeline=case.pipeline, sweep_points=n,
                    computed_points=computed, reused_points=reused, wall_time_s=wall)
    write_dataset(run_dir / "result.nc", ds)
    _sweep_figures(ds, keys, run_dir / "figures")
    write_json(run_dir / "summary.json", {
        "case": case.name, "pipeline": case.pipeline, "sweep_points": n,
        "computed_points": computed, "reused_points": reused, "wall_time_s": wall,
        "swept": keys})
    return run_dir


def _run_points(case, combos, todo, points_dir, keys, quick, progress, scheduler, workers
                ) -> int:
    from tqdm import tqdm

    def params_of(i):
        return {**case.params, **dict(zip(keys, combos[i], strict=True))}

    bar = tqdm(total=len(combos), initial=len(combos) - len(todo), disable=not progress,
               desc=case.name, unit="pt")
    done = 0
    if scheduler is not None:
        client = _dask_client(scheduler)
        try:
            futs = {client.submit(_run_point, case.pipeline, params_of(i), quick, pure=False): i
                    for i in todo}
            from distributed import as_completed

            for fut in as_completed(futs):
                i = futs[fut]
                write_json(points_dir / f"{i}.json", fut.result())
                done += 1
                bar.update()
        finally:
            client.close()
    elif (workers or os.cpu_count() or 1) == 1 or len(todo) <= 1:
        for i in todo:
            write_json(points_dir / f"{i}.json", _run_point(case.pipeline, params_of(i), quick))
            done += 1
            bar.update()
    else:
        with ProcessPoolExecutor(max_workers=workers or os.cpu_count()) as pool:
            pending = {pool.submit(_run_point, case.pipeline, params_of(i), quick): i
                       for i in todo}
            while pending:
                finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in finished:
                    i = pending.pop(fut)
                    write_json(points_dir / f"{i}.json", fut.result())
                    done += 1
                    bar.update()
    bar.close()
    return done


def _assemble(points_dir: Path, keys: list[str], grid: dict[str, list], shape: tuple):
    import xarray as xr

    rows = [json.loads((points_dir / f"{i}.json").read_text()) for i in range(int(np.prod(shape)))]
    names = sorted({k for r in rows for k in r})
    data = {}
    for name in names:
        vals = np.array([float(r.get(name, np.nan)) if r.get(name) is not None else np.nan
                         for r in rows]).reshape(shape)
        data[name] = (keys, vals, {"long_name": name})
    coords = {k: (k, np.asarray(grid[k]), {"units": "deg" if k.endswith("_deg") else ""})
              for k in keys}
    return xr.Dataset(data, coords=coords)


def _sweep_figures(ds, keys: list[str], folder: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    names = [v for v in ds.data_vars if v != "point_wall_time_s" and ds[v].dtype.kind == "f"][:6]
    if not names:
        return
    fig, axes = plt.subplots(1, len(names), figsize=(3.6 * len(names), 3.2), squeeze=False)
    for ax, name in zip(axes[0], names, strict=False):
        da = ds[name]
        if da.ndim == 1:
            ax.plot(da[keys[0]], da, "o-")
            ax.set_xlabel(keys[0])
        else:
            fixed = {k: 0 for k in keys[2:]}
            da.isel(fixed).plot(ax=ax, x=keys[0], add_colorbar=True)
        at = ", ".join(f"{k} = {float(ds[k][0]):g}" for k in keys[2:] if da.ndim > 1)
        ax.set_title(f"{name}" + (f" ({at})" if at else ""), fontsize=9)
    fig.tight_layout()
    fig.savefig(folder / "sweep.png", dpi=110)
    plt.close(fig)
