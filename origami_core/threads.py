"""Single-threaded BLAS for small sparse/dense factorisations.

SuperLU's supernodal kernels and LAPACK's (banded) Cholesky call BLAS on small
blocks; on a loaded 2-core machine OpenBLAS's busy-waiting thread pool made one
factorisation take 10-1000x longer than single-threaded (measured in the
mechanics and acoustics benchmarks).  One implementation for the suite, on
threadpoolctl (a limit costs ~20 us per call).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["blas_threads", "single_threaded_blas"]

_CONTROLLER = None  # threadpoolctl.ThreadpoolController, created on first use


@contextmanager
def blas_threads(n: int) -> Iterator[None]:
    """Limit the BLAS libraries numpy/scipy loaded to ``n`` threads inside the block
    (``n <= 0``: no limit)."""
    global _CONTROLLER
    if n <= 0:
        yield
        return
    if _CONTROLLER is None:
        from threadpoolctl import ThreadpoolController

        _CONTROLLER = ThreadpoolController()
    with _CONTROLLER.limit(limits=n, user_api="blas"):
        yield


def single_threaded_blas():
    """``blas_threads(1)``."""
    return blas_threads(1)
