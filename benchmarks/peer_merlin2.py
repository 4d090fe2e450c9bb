"""Optional peer benchmark: our bar-and-hinge Newton iteration against MERLIN2 under GNU Octave.

    MERLIN2_DIR=/path/to/MERLIN2 python benchmarks/peer_merlin2.py [--cells 10 20] [--reps 5]

Both sides are timed in this one run, on this machine, on the same N4B5 Miura sheet
(a = b = 4 cm, gamma = 60 deg, n x n cells, 5 deg pre-fold):

* ours: the wall time of a short MGDCM path divided by its Newton iterations (tangent
  assembly + factorisation + solves, the path's overhead included);
* MERLIN2: one ``GlobalK_fast_ver`` call with the tangent (``[IF, K] = ...``) plus one
  sparse solve, best of ``--reps``; once as shipped and once with its sparse-assembly
  defect fixed in a patched copy (the shipped file applies ``bsxfun`` to sparse
  matrices, which Octave turns dense; the copy uses sparse products instead).

The MERLIN2 checkout is read from the environment variable ``MERLIN2_DIR`` (``MERLIN2_LABEL``,
optional, says which repository and commit it is) and copied
into a temporary folder; nothing of it is written into this repository.  Without
``MERLIN2_DIR`` or ``octave`` the script says "skipped", and the results file keeps the
external measurement quoted below, marked as such.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

# quoted, not measured by this script: issue 15 (a previous session's side-by-side run)
EXTERNAL = ("External measurement (not from this script): a previous session on this "
            "machine type (2-core Xeon, shared), 2026-12, MERLIN2 under GNU Octave side by "
            "side with bench_mechanics.py: ours 23-32x faster per Newton iteration at 10 x 10 "
            "cells and 64-72x at 20 x 20 against MERLIN2 as shipped; 11x and 6.4x against "
            "MERLIN2 with its sparse-assembly defect fixed (quoted in issue 15).")

# the shipped GlobalK_fast_ver.m's bsxfun-on-sparse expressions and their sparse forms
PATCHES = (
    (r"sum\(bsxfun\(@times,truss\.B,Fx\),1\)", "(truss.B'*Fx)'"),
    (r"sum\(bsxfun\(@times,Du,Fx\./truss\.L\),1\)", "(Du'*(Fx./truss.L))'"),
    (r"G'\*bsxfun\(@times,G,\(Fx\./truss\.L\)\)",
     "G'*(spdiags(Fx./truss.L,0,numel(Et),numel(Et))*G)"),
    (r"sum\(bsxfun\(@times,Jhe,Rspr\),2\)", "(Jhe*Rspr(:))"),
)

_DRIVER = """
addpath('{src}');
[Node, Panel, Bdry] = ConfigMiura({n}, {n}, 5, 0.04, 0.04, 60);
opt = struct('ModelType', 'N4B5', 'MaterCalib', 'manual', 'Abar', 1e-5, 'Kb', 1, 'Kf', 0.1);
Supp = [1, 1, 1, 1; 2, 1, 0, 1; size(Node, 1), 0, 0, 1];
[truss, angles, opt] = PrepareData(Node, Panel, Supp, [], opt);
nd = 3 * size(truss.Node, 1);
free = setdiff(1:nd, truss.FixedDofs);
U = zeros(nd, 1); F = zeros(nd, 1); F(end - 2) = -1;
best_k = inf; best_s = inf;
for r = 1:{reps} + 1
  tic; [IF, K] = GlobalK_fast_ver(U, truss.Node, truss, angles); tk = toc;
  tic; du = K(free, free) \\ F(free); ts = toc;
  if r > 1, best_k = min(best_k, tk); best_s = min(best_s, ts); end
end
printf('RESULT %d %d %.6g %.6g %d %.15g %.15g\\n', {n}, nd, best_k, best_s, issparse(K), ...
       full(sum(abs(K(:)))), norm(IF));
"""


def _octave(src: Path, n: int, reps: int, work: Path) -> dict[str, float]:
    script = work / f"driver_{n}.m"
    script.write_text(_DRIVER.format(src=src.as_posix(), n=n, reps=reps))
    out = subprocess.run(["octave", "--no-gui", "--quiet", "--no-window-system", str(script)],
                         capture_output=True, text=True, timeout=3600, cwd=work)
    line = next((x for x in out.stdout.splitlines() if x.startswith("RESULT")), None)
    if line is None:
        raise RuntimeError(f"octave driver failed (n = {n}): {out.stderr.strip()[-800:]}")
    _, _, nd, tk, ts, sparse, ksum, fnorm = line.split()
    return dict(n_dof=int(nd), assembly_s=float(tk), solve_s=float(ts),
                per_iteration_s=float(tk) + float(ts), sparse=bool(int(sparse)),
                K_abs_sum=float(ksum), IF_norm=float(fnorm))


def _patched_copy(src: Path, dst: Path) -> int:
    shutil.copytree(src, dst)
    f = next(dst.rglob("GlobalK_fast_ver.m"))
    text, count = f.read_text(), 0
    for pattern, repl in PATCHES:
        text, k = re.subn(pattern, lambda _m, r=repl: r, text)
        count += k
    f.write_text(text)
    return count


def _ours(n: int, reps: int) -> dict[str, float]:
    from origami_core import MiuraCell
    from origami_core.mechanics import mesh_sheet, mgdcm
    from origami_core.mechanics.folding import folding_supports

    cell = MiuraCell(0.04, 0.04, np.deg2rad(60))
    m = mesh_sheet(cell, 2 * n, 2 * n, theta=np.deg2rad(5.0))
    free, load_nodes = folding_supports(m)
    P = np.zeros((m.model.n_nodes, 3))
    P[load_nodes, 0] = -1.0
    P = P.ravel()
    best = np.inf
    for _ in range(reps):
        res = mgdcm(m.model, free, lambda x, dx: P, n_steps=10, lam0=0.005, tol=1e-6,
                    on_failure="stop")
        best = min(best, res.wall_s / res.stats["tangents"])
    return dict(n_dof=m.model.n_dof, per_iteration_s=best)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, nargs="+", default=[10, 20])
    ap.add_argument("--reps", type=int, default=5)
    args = ap.parse_args()
    merlin = os.environ.get("MERLIN2_DIR")
    octave = shutil.which("octave")
    if not merlin or not Path(merlin).is_dir() or octave is None:
        why = "MERLIN2_DIR is not set to a folder" if not merlin or not Path(merlin).is_dir() \
            else "GNU Octave is not on PATH"
        print(f"skipped: {why}; no MERLIN2 time is measured in this run.")
        print(EXTERNAL)
        return
    version = subprocess.run(["octave", "--version"], capture_output=True, text=True
                             ).stdout.splitlines()[0]
    label = os.environ.get("MERLIN2_LABEL", "")
    print(f"MERLIN2 checkout: {merlin}{f' ({label})' if label else ''}; {version}")
    print("ours: MGDCM path wall / Newton iterations (assembly, factorisation, solves and the "
          "path's overhead); MERLIN2: one GlobalK_fast_ver tangent + one sparse solve")
    print("| cells | our DOF | ours per Newton iteration | MERLIN2 DOF | MERLIN2 as shipped "
          "(assembly + solve) | ratio | MERLIN2 fixed | ratio |")
    print("|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        shipped = work / "shipped"
        shutil.copytree(merlin, shipped)
        n_patched = _patched_copy(Path(merlin), work / "fixed")
        print(f"(patched copy: {n_patched} bsxfun-on-sparse expressions replaced by sparse "
              "products)", file=sys.stderr)
        for n in args.cells:
            t0 = time.perf_counter()
            ours = _ours(n, args.reps)
            ms = _octave(shipped, n, args.reps, work)
            mf = _octave(work / "fixed", n, args.reps, work)
            same = abs(mf["K_abs_sum"] - ms["K_abs_sum"]) <= 1e-10 * ms["K_abs_sum"]
            if not same:
                raise RuntimeError(f"the patched MERLIN2 tangent differs from the shipped one "
                                   f"({mf['K_abs_sum']} vs {ms['K_abs_sum']})")
            print(f"| {n} x {n} | {ours['n_dof']} | {1e3 * ours['per_iteration_s']:.2f} ms | "
                  f"{ms['n_dof']} | {1e3 * ms['per_iteration_s']:.1f} ms "
                  f"({1e3 * ms['assembly_s']:.1f} + {1e3 * ms['solve_s']:.1f}) | "
                  f"{ms['per_iteration_s'] / ours['per_iteration_s']:.1f}x | "
                  f"{1e3 * mf['per_iteration_s']:.1f} ms | "
                  f"{mf['per_iteration_s'] / ours['per_iteration_s']:.1f}x |", flush=True)
            print(f"   ({time.perf_counter() - t0:.0f} s for this size; patched "
                  f"expressions: {n_patched})", file=sys.stderr)
    print(EXTERNAL)


if __name__ == "__main__":
    from _record import RESULTS, record

    _dir = os.environ.get("MERLIN2_DIR")
    _can = bool(_dir) and Path(_dir).is_dir() and shutil.which("octave") is not None
    # a skipped run never overwrites a measured results file
    with record("peer_merlin2", "MERLIN2 side by side (`benchmarks/peer_merlin2.py`)",
                smoke=not _can and (RESULTS / "peer_merlin2.md").is_file()):
        main()
