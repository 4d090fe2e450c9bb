"""Frequency sweeps on one assembled system (mesh and matrices built once).

The matrices of :class:`~acoustics.solve.HelmholtzSystem` do not depend on the
frequency (``A(k) = K + J - k^2 M``, the PML stretch is frequency-independent,
the media enter through fixed contrast matrices), so a sweep meshes for its
highest frequency, sets the PML strength for its lowest, assembles once and
then, per frequency, only evaluates the right-hand sides (all incidence
angles at once), factorises ``A(k)`` and applies an observation matrix: no
field is sampled that the outputs do not use.

A residual-certified reduced basis (greedy over the band) was tried: on these
scenes, 8 to 12 wavelengths across, it needed 17 of 21 factorisations to reach
a residual of 1e-6, so the sweep factorises at every frequency.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.sparse.linalg import splu

from origami_core.threads import single_threaded_blas

from .solve import HelmholtzSystem

__all__ = ["SweepResult", "sweep"]

CArray = NDArray[np.complex128]


@dataclass
class SweepResult:
    """``observe @ u`` per (frequency, right-hand side) and the solver statistics."""

    ks: NDArray[np.float64]
    values: CArray  # (n_k, n_rhs, n_obs)
    residual: NDArray[np.float64]  # (n_k, n_rhs) relative residual of the direct solves
    n_factorisations: int
    wall_time: float
    rhs_time: float
    factor_time: float


def sweep(system: HelmholtzSystem, ks: Sequence[float],
          backgrounds: Callable[[float], list], observe) -> SweepResult:
    """Solve at every wavenumber of ``ks`` [rad/m] for each field of ``backgrounds(k)``.

    ``observe`` is a sparse (n_obs, ndof) matrix applied to each solution (e.g.
    :func:`acoustics.sampling.probe_matrix` on the observation region).
    """
    t0 = time.perf_counter()
    ks = np.asarray(ks, float)
    if np.any(ks <= 0):
        raise ValueError(f"wavenumbers must be > 0, got min {ks.min():g}")
    o = system.opts
    vals, res = [], []
    t_rhs = t_fac = 0.0
    for k in ks:  # one factorisation per frequency, all right-hand sides at once
        t = time.perf_counter()
        b = system.rhs(k, backgrounds(k))
        t_rhs += time.perf_counter() - t
        t = time.perf_counter()
        A = system.matrix(k)
        with single_threaded_blas():
            lu = splu(A, permc_spec=o.permc_spec, diag_pivot_thresh=o.diag_pivot_thresh,
                      options=dict(SymmetricMode=o.symmetric_mode))
            u = lu.solve(b)
        t_fac += time.perf_counter() - t
        bn = np.linalg.norm(b, axis=0)
        res.append(np.linalg.norm(A @ u - b, axis=0) / np.where(bn > 0, bn, 1.0))
        vals.append(np.asarray(observe @ u).T)
    res = np.array(res)
    if not np.all(np.isfinite(res)) or not all(np.all(np.isfinite(v)) for v in vals):
        raise FloatingPointError("non-finite values in the frequency sweep")
    return SweepResult(ks, np.array(vals), res, int(ks.size), time.perf_counter() - t0,
                       t_rhs, t_fac)
