"""Independent work on the other core: :func:`fork_call` runs a function in a forked child
process while the caller goes on, and hands back its value (or raises its exception).

A design review's stages are independent once the controller is designed (the full-model
analysis does not need the nominal one, nor the PDF the PNG figures), and each runs on one
core (:func:`acs.blas.single_threaded`); on a two-core machine running two of them at once
halves their wall time. A forked child starts with the parent's memory (models, plants,
figures built so far: nothing is rebuilt or sent), computes the same numbers the parent
would (same code, same libraries, same thread counts), and returns its value through a
pipe. That value is serialised with :mod:`pickle` between the two processes of one run
only: nothing is written to a file, and nothing read that this process did not make.

Serial fallback (the function runs in the caller, when its value is asked for): no
``os.fork`` (Windows), a single CPU, inside a forked child already, or ``ACS_PARALLEL=0``.
Results never depend on which path ran.
"""

from __future__ import annotations

import os
import pickle
import sys
import traceback
from collections.abc import Callable
from typing import Generic, TypeVar

T = TypeVar("T")

__all__ = ["Pending", "fork_call", "parallel_available"]

_IN_CHILD = [False]


def parallel_available() -> bool:
    """Whether :func:`fork_call` forks (see the module docstring for when it does not)."""
    return (
        hasattr(os, "fork")
        and not _IN_CHILD[0]
        and (os.cpu_count() or 1) > 1
        and os.environ.get("ACS_PARALLEL", "1") != "0"
    )


class Pending(Generic[T]):
    """The value of a :func:`fork_call`, once :meth:`result` is asked for."""

    def __init__(self, fn: Callable[[], T]) -> None:
        self._fn: Callable[[], T] | None = fn
        self._pid = 0
        self._fd = -1
        self._done = False
        self._value: T | None = None
        if parallel_available():
            self._start()

    def _start(self) -> None:
        r, w = os.pipe()
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:  # the child: compute, send, leave without running the parent's exits
            os.close(r)
            _IN_CHILD[0] = True
            code = 0
            try:
                assert self._fn is not None
                msg = (True, self._fn())
            except BaseException as exc:  # noqa: BLE001 - handed to the parent
                msg = (False, (exc, traceback.format_exc()))
            try:
                data = pickle.dumps(msg, protocol=pickle.HIGHEST_PROTOCOL)
            except Exception:  # noqa: BLE001 - an exception that does not pickle
                data = pickle.dumps((False, (None, traceback.format_exc())))
            try:
                with os.fdopen(w, "wb") as f:
                    f.write(data)
            except BaseException:  # noqa: BLE001
                code = 1
            os._exit(code)
        os.close(w)
        self._pid, self._fd = pid, r

    def result(self) -> T:
        """The function's value; its exception re-raised here if it raised."""
        if self._done:
            return self._value  # type: ignore[return-value]
        if not self._pid:  # serial fallback
            assert self._fn is not None
            fn, self._fn = self._fn, None
            self._value, self._done = fn(), True
            return self._value
        with os.fdopen(self._fd, "rb") as f:
            data = f.read()
        _, status = os.waitpid(self._pid, 0)
        self._fn, self._done = None, True
        if not data:
            raise RuntimeError(f"forked computation died without a result (status {status})")
        ok, value = pickle.loads(data)  # noqa: S301 - written by our own child, above
        if not ok:
            exc, text = value
            if isinstance(exc, BaseException):
                raise exc
            raise RuntimeError(f"forked computation failed:\n{text}")
        self._value = value
        return value


    def cancel(self) -> None:
        """End the child if its value was not collected (the caller failed meanwhile)."""
        if self._pid and not self._done:
            import signal

            try:
                os.kill(self._pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            os.waitpid(self._pid, 0)
            os.close(self._fd)
            self._done = True
        self._fn = None


def fork_call(fn: Callable[[], T]) -> Pending[T]:
    """Start ``fn()`` in a forked child (or, see the module docstring, later in the caller);
    ``.result()`` waits for its value, ``.cancel()`` ends a child whose value is not
    wanted any more."""
    return Pending(fn)
