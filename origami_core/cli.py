"""Command line: ``spaced-origami run|list|show|export|reproduce|bench``.

Bad input (a case file error, an out-of-range value, an existing or locked run
directory, an output folder that cannot be written) prints one line on stderr
and exits with status 2; a solver that does not converge, status 3.
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from .cases import Case, CaseError, load_case
from .runner import RunExistsError, get_pipeline, import_pipeline, pipelines, run_case
from .validation import ConvergenceError

__all__ = ["main"]

log = logging.getLogger("spaced_origami")

EXIT_CODES = """exit status:
  0    success
  2    bad input: case file, parameter, option, existing or locked run, unwritable --out
  3    a solver did not converge (the message names the case and its parameters)
  130  interrupted (Ctrl-C)"""


#: Where the example cases live next to the installed package (a source or editable
#: install: the repository's ``cases/``).
PACKAGE_CASES = Path(__file__).resolve().parents[1] / "cases"


def _case_dirs() -> list[Path]:
    """The folders searched for case files, in order: ``./cases``, the package's cases."""
    dirs = [Path.cwd() / "cases", PACKAGE_CASES]
    return [d for i, d in enumerate(dirs) if d not in dirs[:i]]


def _cases_dir() -> Path:
    """The first existing folder of :func:`_case_dirs`; a :class:`CaseError` naming every
    folder looked in when there is none."""
    for d in _case_dirs():
        if d.is_dir():
            return d
    raise CaseError("no cases folder found; looked in " + ", ".join(map(str, _case_dirs()))
                    + " (pass --cases FOLDER)")


def _resolve_case(arg: str) -> Path:
    """A case argument as given, or a bare case name (``basic_assembly``) looked up in the
    cases folders."""
    path = Path(arg)
    if path.exists() or path.suffix == ".toml" or len(path.parts) > 1:
        return path
    for d in _case_dirs():
        if (d / f"{arg}.toml").is_file():
            return d / f"{arg}.toml"
    return path


#: Summary keys never printed as headline numbers (bookkeeping, not results).
_NOT_HEADLINE = ("wall", "time", "quick")
MAX_HEADLINE = 8


def headline(summary: dict) -> list[tuple[str, float | int]]:
    """The summary's main numbers: numeric scalars in the pipeline's order (booleans,
    timings and bookkeeping left out), at most :data:`MAX_HEADLINE`."""
    out = []
    for key, value in summary.items():
        if isinstance(value, bool) or not isinstance(value, int | float):
            continue
        if any(word in key for word in _NOT_HEADLINE) or key in ("sweep_points",):
            continue
        out.append((key, value))
        if len(out) == MAX_HEADLINE:
            break
    return out


def _print_headline(run_dir: Path, elapsed: float) -> None:
    import json

    try:
        summary = json.loads((run_dir / "summary.json").read_text())
    except (OSError, ValueError):
        summary = {}
    for key, value in headline(summary):
        print(f"  {key:<34} {value:.6g}" if isinstance(value, float) else f"  {key:<34} {value}")
    print(f"  {'elapsed (wall, s)':<34} {elapsed:.1f}")


def _import_pipelines(args: argparse.Namespace) -> None:
    for spec in getattr(args, "import_pipeline", None) or ():
        import_pipeline(spec)


def _params_text(case: Case, limit: int = 300) -> str:
    text = ", ".join(f"{k} = {v!r}" for k, v in case.params.items()) or "defaults"
    return text if len(text) <= limit else text[:limit - 3] + "..."


def radians_warning(case: Case) -> str | None:
    """A one-line warning when every nonzero ``*_deg`` value of a case (params and sweep)
    is below 2 pi: the angles look like radians.  None otherwise."""
    import math

    values: list[float] = []

    def collect(v: object) -> None:
        if isinstance(v, bool):
            return
        if isinstance(v, int | float):
            values.append(abs(float(v)))
        elif isinstance(v, list | tuple):
            for x in v:
                collect(x)
        elif isinstance(v, dict):
            for key in ("start", "stop"):
                collect(v.get(key))

    keys = []
    for table in (case.params, case.sweep):
        for key, v in table.items():
            if key.endswith("_deg"):
                keys.append(key)
                collect(v)
    nonzero = [v for v in values if v > 0]
    if nonzero and max(nonzero) < 2 * math.pi:
        return (f"spaced-origami: warning: every angle of case '{case.name}' "
                f"({', '.join(sorted(set(keys)))}) is below 2 pi; *_deg keys are in degrees, "
                "not radians (running as given)")
    return None


def _valid(case: Case) -> bool:
    from .cases import parse_params

    try:
        parse_params(get_pipeline(case.pipeline).Params, case.params)
    except ValueError:
        return False
    return True


def cmd_run(args: argparse.Namespace) -> int:
    import time

    t0 = time.perf_counter()
    _import_pipelines(args)
    case = load_case(_resolve_case(args.case))
    warning = radians_warning(case)
    if warning and _valid(case):  # a rejected case gets its one-line error only
        print(warning, file=sys.stderr)
    try:
        if case.sweep:
            from .sweeps import run_sweep

            out = run_sweep(case, out=args.out, force=args.force, quick=args.quick,
                            progress=not args.quiet, scheduler=args.scheduler, yes=args.yes,
                            workers=args.workers)
        else:
            out = run_case(case, out=args.out, force=args.force, quick=args.quick,
                           progress=not args.quiet, yes=args.yes)
    except ConvergenceError as exc:
        raise ConvergenceError(f"case '{case.name}' ({case.pipeline}; {_params_text(case)}) "
                               f"did not converge: {_one_line(exc)}") from exc
    print(out)
    _print_headline(Path(out), time.perf_counter() - t0)
    return 0


def cmd_list(args: argparse.Namespace) -> int:
    print("pipelines:")
    for name, cls in sorted(pipelines().items()):
        desc = f"unavailable ({cls})" if isinstance(cls, Exception) else cls.description
        print(f"  {name:<20} {desc}")
    folder = Path(args.cases) if args.cases else _cases_dir()
    if not folder.is_dir():
        raise CaseError(f"--cases {folder} is not a folder")
    print(f"cases ({folder}; run one by its path or its name, e.g. "
          f"`spaced-origami run basic_assembly`; your own case files can live anywhere):")
    for path in sorted(folder.glob("*.toml")):
        try:
            case = load_case(path)
            print(f"  {path.name:<28} [{case.pipeline}] {case.description}")
        except CaseError as exc:
            print(f"  {path.name:<28} invalid: {exc}")
    return 0


def _range_text(meta: dict, tp: object) -> str:
    """The allowed values of a parameter as text: an interval or the choices."""
    if meta.get("choices") is not None:
        return "one of " + ", ".join(map(str, meta["choices"]))
    lo, hi = meta.get("lo"), meta.get("hi")
    if lo is None and hi is None:
        return "any" if tp in (str, bool) else "finite"
    left = "(" if meta.get("lo_open") or lo is None else "["
    right = ")" if meta.get("hi_open") or hi is None else "]"
    low = "-inf" if lo is None else f"{lo:g}"
    high = "inf" if hi is None else f"{hi:g}"
    return f"{left}{low}, {high}{right}"


def _default_text(f: object, angle: bool) -> str:
    import dataclasses
    import math

    default = f.default  # type: ignore[attr-defined]
    if default is dataclasses.MISSING:
        return "(required)"
    if angle:
        conv = [math.degrees(v) for v in default] if isinstance(default, tuple) \
            else math.degrees(default)
        default = conv
    if isinstance(default, float):
        return f"{default:.6g}"
    if isinstance(default, tuple | list):
        items = [f"{v:.6g}" if isinstance(v, float) else str(v) for v in default]
        text = "[" + ", ".join(items) + "]"
        return text if len(text) <= 40 else text[:37] + "...]"
    return repr(default) if isinstance(default, str) else str(default)


def parameter_rows(pipe_cls: type) -> list[dict[str, str]]:
    """One row per case-file key of a pipeline's Params: key, unit, default, range, doc.

    Angles are shown as their ``*_deg`` keys in degrees; a number without a unit is
    dimensionless ("1"); strings and switches have the unit "-".
    """
    from .cases import case_keys, params_type_hints

    hints = params_type_hints(pipe_cls.Params)
    rows = []
    for key, f in case_keys(pipe_cls.Params).items():
        meta = dict(f.metadata)
        tp = hints.get(f.name)
        angle = bool(meta.get("angle"))
        numeric = "float" in str(tp) or "int" in str(tp)
        unit = "deg" if angle else (meta.get("unit") or ("1" if numeric and tp is not bool
                                                           else "-"))
        lo_hi = _range_text(meta, tp)
        rows.append(dict(key=key, unit=unit, default=_default_text(f, angle), range=lo_hi,
                         doc=meta.get("doc") or ""))
    return rows


def cmd_show(args: argparse.Namespace) -> int:
    _import_pipelines(args)
    pipe = get_pipeline(args.pipeline)
    cls = type(pipe)
    print(f"pipeline {cls.name}: {cls.description}")
    print(f"[params] of a case file with pipeline = \"{cls.name}\" (SI units; angles as "
          "*_deg keys in degrees):")
    rows = parameter_rows(cls)
    head = dict(key="key", unit="unit", default="default", range="allowed", doc="meaning")
    width = {c: max(len(r[c]) for r in [head, *rows]) for c in ("key", "unit", "default",
                                                                  "range")}
    for r in [head, *rows]:
        print("  " + "  ".join(r[c].ljust(width[c]) for c in ("key", "unit", "default",
                                                              "range")) + "  " + r["doc"])
    return 0


def cmd_export(args: argparse.Namespace) -> int:
    import numpy as np

    from .cases import parse_params
    from .export import write_fold, write_vtk

    _import_pipelines(args)
    case = load_case(_resolve_case(args.case))
    pipe = get_pipeline(case.pipeline)  # a Pipeline: every one has a stack to export
    stack = pipe.stack(parse_params(pipe.Params, case.params))
    # the default is the (safe, one-component) case name inside the working folder
    out = Path(args.output) if args.output else Path.cwd() / f"{case.name}.{args.format}"
    if out.exists() and not args.force:
        raise RunExistsError(f"{out} exists; pass --force to overwrite it")
    theta = np.deg2rad(args.theta_deg)
    if args.format == "fold":
        write_fold(out, stack, theta, frames=args.frames)
    else:
        write_vtk(out, stack.state(theta))
    print(out)
    return 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    from .reproduce import headline_text, reproduce

    report = reproduce(out=Path(args.out), quick=args.quick, progress=not args.quiet,
                       cases_dir=Path(args.cases) if args.cases else _cases_dir())
    print(headline_text(report))
    print(report)
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from .bench import run_benchmarks

    print(run_benchmarks(Path(args.dir), smoke=args.smoke, only=args.only,
                         run=not args.no_run))
    return 0


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="spaced-origami", description=__doc__.splitlines()[0],
                                 epilog=EXIT_CODES,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    imp = argparse.ArgumentParser(add_help=False)
    imp.add_argument("--import-pipeline", action="append", default=[], metavar="MODULE:CLASS",
                     help="import MODULE and use its pipeline class CLASS (this imports and "
                          "RUNS that module's code; a case file itself can only name "
                          "registered pipelines)")
    ap.add_argument("-v", "--verbose", action="store_true", help="log progress to stderr")
    sub = ap.add_subparsers(dest="command", required=True)

    r = sub.add_parser("run", help="run a case file (or its [sweep])", parents=[imp],
                       epilog=EXIT_CODES, formatter_class=argparse.RawDescriptionHelpFormatter)
    r.add_argument("case", help="a case file (path), or the name of an example case "
                                "(e.g. basic_assembly; see `spaced-origami list`)")
    r.add_argument("--out", default="runs", help="output folder (default: runs)")
    r.add_argument("--force", action="store_true", help="overwrite an existing run")
    r.add_argument("--quick", action="store_true", help="coarse settings (tests, smoke runs)")
    r.add_argument("--quiet", action="store_true",
                   help="no progress bar (stages of a run, points of a sweep)")
    r.add_argument("--scheduler", default=None,
                   help="dask scheduler address tcp://host:port (or tls://, with the "
                        "dask security configured)")
    r.add_argument("--workers", type=int, default=None, help="local worker processes")
    r.add_argument("--yes", action="store_true",
                   help="run sweeps or meshes larger than the safety limits")
    r.set_defaults(func=cmd_run)

    ls = sub.add_parser("list", help="list pipelines and cases")
    ls.add_argument("--cases", default=None,
                    help="folder of case files (default: ./cases, else the package's cases)")
    ls.set_defaults(func=cmd_list)

    sh = sub.add_parser("show", help="a pipeline's parameters: unit, default, range, meaning",
                        parents=[imp])
    sh.add_argument("pipeline", help="a pipeline name (see `spaced-origami list`)")
    sh.set_defaults(func=cmd_show)

    ex = sub.add_parser("export", help="export the case's stack geometry (FOLD or VTK)",
                        parents=[imp])
    ex.add_argument("case")
    ex.add_argument("--format", choices=("fold", "vtk"), default="fold")
    ex.add_argument("--theta-deg", type=float, default=30.0, help="fold angle of the state")
    ex.add_argument("--frames", type=int, default=10, help="FOLD frames from 0 to theta")
    ex.add_argument("-o", "--output", default=None)
    ex.add_argument("--force", action="store_true")
    ex.set_defaults(func=cmd_export)

    rp = sub.add_parser("reproduce", help="run every case and report the paper's claims")
    rp.add_argument("--quick", action="store_true")
    rp.add_argument("--quiet", action="store_true")
    rp.add_argument("--out", default="runs/reproduce")
    rp.add_argument("--cases", default=None)
    rp.set_defaults(func=cmd_reproduce)

    b = sub.add_parser("bench", help="run benchmarks/ and rewrite benchmarks/RESULTS.md")
    b.add_argument("--dir", default="benchmarks")
    b.add_argument("--smoke", action="store_true", help="small sizes (CI)")
    b.add_argument("--only", nargs="+", default=None, help="areas to run, e.g. kinematics")
    b.add_argument("--no-run", action="store_true",
                   help="only reassemble RESULTS.md from benchmarks/results/*.md")
    b.set_defaults(func=cmd_bench)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s", stream=sys.stderr)
    try:
        return args.func(args)
    except ConvergenceError as exc:
        print(f"spaced-origami: error: {_one_line(exc)}", file=sys.stderr)
        return 3
    except (ValueError, FileExistsError) as exc:  # CaseError is a ValueError
        print(f"spaced-origami: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except MemoryError:
        print("spaced-origami: error: out of memory (reduce the grid, mesh or sweep)",
              file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. `spaced-origami list | head`
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:  # disk full, read-only folder, permission denied, ...
        where = f": {exc.filename}" if getattr(exc, "filename", None) else ""
        print(f"spaced-origami: error: {exc.strerror or _one_line(exc)}{where}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("spaced-origami: interrupted", file=sys.stderr)
        return 130


def _one_line(exc: BaseException) -> str:
    text = str(exc)
    return text.splitlines()[0] if text.strip() else type(exc).__name__


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
