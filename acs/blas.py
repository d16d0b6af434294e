"""The BLAS thread count, set for a block of code: :func:`single_threaded`,
:func:`small_matrix_threads`.

numpy and scipy each load an OpenBLAS whose worker threads busy-wait between calls. acs's
small dense algebra (3x3 loops, modal sums over a few hundred frequencies, the ``nx x nx``
matrices of a simulation: 15 states for a hub and a hinged panel, 69 for the seed
satellite) never splits across threads, but the spinning threads take the second core from
the main thread. Measured on this project's 2-core machine: the flexible-mode assessment of
the seed satellite's full model took 22.0 CPU-s with two BLAS threads and 11.3 with one,
for less wall time (19.3 s against 22.9 s); 100 s of the hub + panel simulation took
2.4 CPU-s and 5.8 s of wall time with two threads, 0.21 CPU-s and 0.42 s with one (load
4-5). Inside these blocks every loaded BLAS runs one thread; outside, the count is what it
was (the user's ``OPENBLAS_NUM_THREADS`` or the library default), so the large
factorisations of model building keep their threads and their bits.

The limit is set through ``threadpoolctl`` (which finds the BLAS libraries numpy and scipy
loaded, whatever their build) and restored at the end of the block; nested blocks are
fine. casadi loads an OpenBLAS of its own (``libcasadi-tp-openblas``, for its linear
solvers) whose name threadpoolctl does not know: it is registered here as an OpenBLAS too.
Its thread spun beside every open-loop simulation (measured quiet, hub + panel, 1000 s:
3.2 CPU-s for 1.6 s of wall time; 1.2 CPU-s with ``OPENBLAS_NUM_THREADS=1``).

``ACS_SINGLE_BLAS=0`` turns it off (the blocks keep the library's threads: the previous
behaviour, for benchmarks).
"""

from __future__ import annotations

import os
from contextlib import AbstractContextManager, nullcontext

from threadpoolctl import OpenBLASController, register, threadpool_limits

__all__ = ["SMALL_ORDER", "CasadiOpenBLAS", "single_threaded", "small_matrix_threads"]

#: matrices up to this order run with one BLAS thread in :func:`small_matrix_threads`
SMALL_ORDER = 256


class CasadiOpenBLAS(OpenBLASController):
    """The OpenBLAS that casadi ships and loads for its linear solvers
    (``libcasadi-tp-openblas``), whose file name threadpoolctl does not match: controlled
    as any OpenBLAS (the same exported thread-count functions)."""

    filename_prefixes = ("libcasadi-tp-openblas",)


register(CasadiOpenBLAS)


def single_threaded() -> AbstractContextManager[object]:
    """Context: one thread in every loaded BLAS library, restored at the end."""
    if os.environ.get("ACS_SINGLE_BLAS", "1") == "0":
        return nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


def small_matrix_threads(n: int) -> AbstractContextManager[object]:
    """Context: :func:`single_threaded` while working on ``n x n`` matrices,
    ``n <= SMALL_ORDER`` (larger ones keep the library's thread count)."""
    return single_threaded() if n <= SMALL_ORDER else nullcontext()
