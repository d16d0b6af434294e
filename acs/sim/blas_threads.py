"""One BLAS thread for the small dense matrices of a simulation.

The open-loop integrator's linear algebra is on ``nx x nx`` matrices (15 states for a hub and a
hinged panel, 69 for the seed satellite): multithreaded OpenBLAS gains nothing there, and its
worker threads, which spin after each call, take the core from the main thread on a loaded
machine. Measured on the hub + hinged panel (tests/benchmarks/bench_basilisk.py, 2 cores,
load average 4-5): 100 s of simulation took 2.4 CPU-s and 5.8 s of wall time with two BLAS
threads, 0.21 CPU-s and 0.42 s with one. ``threadpoolctl`` sets the limit for the loaded BLAS
libraries (numpy's and scipy's) and restores it afterwards; without it nothing is changed.
"""

from __future__ import annotations

from contextlib import AbstractContextManager, nullcontext

#: matrices up to this order run with one BLAS thread (larger ones keep the library's count)
SMALL_ORDER = 256


def small_matrix_threads(n: int) -> AbstractContextManager[object]:
    """Context: one BLAS thread while working on ``n x n`` matrices, ``n <= SMALL_ORDER``."""
    if n > SMALL_ORDER:
        return nullcontext()
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # optional: the limit is a speed measure only
        return nullcontext()
    return threadpool_limits(limits=1, user_api="blas")
