"""Plates that move (issue 14.3): the cloak ratio with rigid, limp and flexural plates.

Paper geometry (``acoustic_cloak``: 3 mm plates, 8 mm holes at 5 cm, a = b = 5 cm
panels), transfer-impedance model, ppw 10, 300 Hz, 45 deg Gaussian beam.  The
triangle is derived once for rigid plates (the paper's design assumption); only
the plates' motion and material change, so the bare object is solved once.
Prints m_s, f_r, ell_eff at 300 Hz and s_cloak / s_object for every material x motion.

Usage: ``python benchmarks/bench_plates.py [--smoke]`` (smoke: ppw 6, acrylic only,
prints only); the full run rewrites ``benchmarks/results/acoustics-plates.md``.
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import replace

from _record import record

from acoustics.cloak import derive_design
from acoustics.evaluate import ObjectCache, point_ratio
from acoustics.params import CloakParams
from acoustics.plates import PLATE_MATERIALS, effective_inertance, plate_dynamics


def main(smoke: bool) -> None:
    p = CloakParams()
    opts = p.options(quick=False, **(dict(ppw=6.0) if smoke else {}))
    layout = p.layout()
    t0 = time.perf_counter()
    base = derive_design(p.spec())
    pm = base.plates
    print(f"load {os.getloadavg()[0]:.2f}; design {time.perf_counter() - t0:.1f} s; "
          f"holes ell = {pm.ell:.4f} m (unit-cell FEM), porosity {pm.porosity:.4f}, "
          f"crack ell = {pm.crack_ell:.4f} m; ppw {opts.ppw:g}, {p.frequency:g} Hz, "
          f"45 deg")
    cache = ObjectCache()
    rows = [("acrylic", "rigid")]
    mats = ["acrylic"] if smoke else list(PLATE_MATERIALS)
    rows += [(m, mo) for mo in ("limp", "flexural") for m in mats]
    print(f"{'material':<11} {'motion':<9} {'m_s kg/m2':>9} {'f_r Hz':>8} "
          f"{'ell_eff m':>9} {'s_object':>9} {'s_cloak':>8} {'ratio':>7} {'wall s':>6}")
    for mat, motion in rows:
        spec = replace(base.spec, plate_material=mat, plate_motion=motion)
        design = replace(base, spec=spec)  # the triangle and the stack do not depend on it
        dyn = plate_dynamics(mat, motion, spec.t, spec.a, spec.b, spec.porosity)
        ell = effective_inertance(pm.ell, dyn, p.frequency)
        t = time.perf_counter()
        r = point_ratio(design, layout, "impedance", p.frequency, opts, p.obs_step, cache)
        ms = PLATE_MATERIALS[mat].mass_per_area(spec.t)
        fr = dyn.resonance_hz if dyn is not None else float("nan")
        print(f"{mat:<11} {motion:<9} {ms:9.3f} {fr:8.0f} {ell.real:9.4f} "
              f"{r['s_object']:9.4f} {r['s_cloak']:8.4f} {r['ratio']:7.4f} "
              f"{time.perf_counter() - t:6.1f}")
    print(f"load {os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true")
    a = ap.parse_args()
    with record("acoustics-plates", "Plates that move: cloak ratio against material and motion",
                a.smoke):
        main(a.smoke)
