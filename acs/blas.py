"""The BLAS thread count, set for a block of code: :func:`single_threaded`.

numpy and scipy each ship an OpenBLAS whose worker threads busy-wait between calls. The
small-matrix work of a loop analysis (3x3 loops, modal sums over a few hundred
frequencies) never splits across threads, but the spinning threads take a second core:
the flexible-mode assessment of the seed satellite's full model costs twice the CPU time
with two BLAS threads as with one, for the same wall time. Inside :func:`single_threaded`
both libraries run one thread; outside, the count is what it was (the user's
``OPENBLAS_NUM_THREADS`` or the library default), so the large factorisations of model
building keep their threads and their bits.

``ACS_SINGLE_BLAS=0`` turns it off (the blocks keep the library's threads: the previous
behaviour, for benchmarks). Found by the libraries' own exported setters
(``scipy_openblas_set_num_threads64_``, ``scipy_openblas_set_num_threads``...) in the
shared objects numpy and scipy load; where none is found (another BLAS, a static build)
the block runs unchanged.
"""

from __future__ import annotations

import contextlib
import ctypes
import glob
import os
import threading
from collections.abc import Iterator

from acs.memo import Memo

__all__ = ["single_threaded"]


class _Depth:
    """How many :func:`single_threaded` blocks are open (the outermost one restores)."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.n = 0


_STATE = _Depth()
_FOUND: Memo[list] = Memo("blas.libraries", maxsize=1)
_NAMES = (
    ("scipy_openblas_get_num_threads64_", "scipy_openblas_set_num_threads64_"),
    ("scipy_openblas_get_num_threads", "scipy_openblas_set_num_threads"),
    ("openblas_get_num_threads64_", "openblas_set_num_threads64_"),
    ("openblas_get_num_threads", "openblas_set_num_threads"),
)


def _libraries() -> list[tuple[ctypes._CFuncPtr, ctypes._CFuncPtr]]:
    """The ``(get, set)`` thread-count functions of every OpenBLAS found (looked up once)."""
    return _FOUND.get("openblas", _find)


def _find() -> list[tuple[ctypes._CFuncPtr, ctypes._CFuncPtr]]:
    found = []
    try:
        import numpy
        import scipy

        dirs = [
            os.path.join(os.path.dirname(os.path.dirname(m.__file__)), f"{m.__name__}.libs")
            for m in (numpy, scipy)
        ]
        paths = sorted({p for d in dirs for p in glob.glob(os.path.join(d, "*openblas*.so*"))})
        for p in paths:
            lib = ctypes.CDLL(p)
            for g, s in _NAMES:
                if hasattr(lib, g) and hasattr(lib, s):
                    get, set_ = getattr(lib, g), getattr(lib, s)
                    get.restype, set_.argtypes = ctypes.c_int, [ctypes.c_int]
                    found.append((get, set_))
                    break
    except OSError:
        found = []
    return found


@contextlib.contextmanager
def single_threaded() -> Iterator[None]:
    """Run the block with one BLAS thread in every OpenBLAS found (nested blocks and
    threads share one setting: the outermost block restores the previous counts)."""
    libs = _libraries() if os.environ.get("ACS_SINGLE_BLAS", "1") != "0" else []
    with _STATE.lock:
        _STATE.n += 1
        before = [get() for get, _ in libs] if _STATE.n == 1 else None
        if before is not None:
            for _, set_ in libs:
                set_(1)
    try:
        yield
    finally:
        with _STATE.lock:
            _STATE.n -= 1
            if before is not None:
                for (_, set_), n in zip(libs, before, strict=True):
                    set_(n)
