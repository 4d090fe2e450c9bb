"""Run SuperLU with single-threaded BLAS.

SuperLU's supernodal kernels call BLAS on small blocks; with OpenBLAS's thread
pool on a shared two-core machine the busy-waiting threads made one
factorisation take anywhere between 0.03 s and 2.4 s (same matrix, same fill).
:func:`single_threaded_blas` sets the OpenBLAS libraries that numpy/scipy
loaded to one thread for the duration of a block and restores them; it is a
no-op where no OpenBLAS is found (other BLAS builds, other platforms).
"""

from __future__ import annotations

import ctypes
import glob
import os
from contextlib import contextmanager
from functools import lru_cache

__all__ = ["single_threaded_blas"]


@lru_cache(maxsize=1)
def _libs() -> tuple[tuple[object, object], ...]:
    import numpy
    import scipy

    found = []
    paths = []
    for pkg in (numpy, scipy):
        base = os.path.dirname(os.path.dirname(pkg.__file__))
        paths += glob.glob(os.path.join(base, f"{pkg.__name__}.libs", "*openblas*.so*"))
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        names = (("scipy_openblas_get_num_threads64_", "scipy_openblas_set_num_threads64_"),
                 ("scipy_openblas_get_num_threads", "scipy_openblas_set_num_threads"),
                 ("openblas_get_num_threads", "openblas_set_num_threads"))
        for get, set_ in names:
            g, s = getattr(lib, get, None), getattr(lib, set_, None)
            if g is not None and s is not None:
                g.restype = ctypes.c_int
                s.argtypes = [ctypes.c_int]
                found.append((g, s))
                break
    return tuple(found)


@contextmanager
def single_threaded_blas():
    """Context manager: OpenBLAS limited to one thread inside the block."""
    libs = _libs()
    old = [g() for g, _ in libs]
    try:
        for _, s in libs:
            s(1)
        yield
    finally:
        for (_, s), n in zip(libs, old, strict=True):
            s(n)
