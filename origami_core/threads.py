"""One BLAS thread limit for the suite, held across nested blocks.

SuperLU's supernodal kernels, LAPACK's (banded) Cholesky and the hinge tangent's
matrix product call BLAS on small blocks; on a loaded 2-core machine OpenBLAS's
busy-waiting thread pool made one factorisation take 10-1000x longer than
single-threaded (a 162 x 162 Cholesky 240 ms instead of 0.1 ms; measured in the
mechanics and acoustics benchmarks).  The limit is set through threadpoolctl, which
costs 10-20 us per call, so :func:`blas_threads` sets it only in the outermost block:
a solver holds it once around a whole Newton or MGDCM run (or a pool of workers) and
the many nested blocks of the assembly and factorisation calls inside cost nothing.
The limit is process-wide; the nesting depth is counted under a lock, so blocks
entered from several threads keep it until the last one leaves.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import AbstractContextManager, contextmanager

__all__ = ["blas_threads", "single_threaded_blas"]

_CONTROLLER = None  # threadpoolctl.ThreadpoolController, created on first use
_LOCK = threading.Lock()
_DEPTH = 0  # number of blas_threads blocks open (in any thread)
_LIMITER = None  # the threadpoolctl limit set by the outermost block


@contextmanager
def blas_threads(n: int = 1) -> Iterator[None]:
    """Limit the BLAS libraries numpy/scipy loaded to ``n`` threads inside the block.

    ``n <= 0``: no limit.  Inside an enclosing ``blas_threads`` block the limit already
    set is kept (the outermost ``n`` wins) and entering costs a lock, not a
    threadpoolctl call.
    """
    global _CONTROLLER, _DEPTH, _LIMITER
    if n <= 0:
        yield
        return
    with _LOCK:
        if _DEPTH == 0:
            if _CONTROLLER is None:
                from threadpoolctl import ThreadpoolController

                _CONTROLLER = ThreadpoolController()
            _LIMITER = _CONTROLLER.limit(limits=n, user_api="blas")
        _DEPTH += 1
    try:
        yield
    finally:
        with _LOCK:
            _DEPTH -= 1
            if _DEPTH == 0:
                _LIMITER.restore_original_limits()
                _LIMITER = None


def single_threaded_blas() -> AbstractContextManager[None]:
    """``blas_threads(1)``: single-threaded BLAS inside the block."""
    return blas_threads(1)
