"""Independent work on the other core: :func:`fork_call` runs a function in a forked child
process while the caller goes on, and hands back its value (or raises its exception).

A design review's stages are independent once the controller is designed (the full-model
analysis does not need the nominal one, nor the PDF the PNG figures), and each runs on one
core (:func:`acs.blas.single_threaded`); on a two-core machine running two of them at once
halves their wall time. A forked child starts with the parent's memory (models, plants,
figures built so far: nothing is rebuilt or sent), computes the same numbers the parent
would (same code, same libraries, same thread counts), and returns its value through a
pipe, between the two processes of one run only (nothing is written to a file).

The value crosses as a tree of builtins (:mod:`marshal`), not as :mod:`pickle`: frozen
dataclasses and enums of acs (rebuilt field by field, no constructor run), numpy arrays
(dtype, shape and bytes: exact bits), tuples, lists, dicts, paths and scalars; the reader
rebuilds only classes of :mod:`acs` and never calls anything it reads. A value with
anything else in it (a casadi function, a plant object) is not sent: the parent computes
it itself, serially. An exception of the child is re-raised in the parent (an acs or
builtin exception type with its message; otherwise a RuntimeError with its traceback).

Serial fallback (the function runs in the caller, when its value is asked for): no
``os.fork`` (Windows), a single CPU, other Python threads running (one of them could hold
a lock the child would then wait for forever), inside a forked child already, or
``ACS_PARALLEL=0``.
Results never depend on which path ran.
"""

from __future__ import annotations

import dataclasses
import enum
import importlib
import marshal
import os
import sys
import threading
import traceback
from collections.abc import Callable
from pathlib import PurePath
from typing import Generic, TypeVar

import numpy as np

T = TypeVar("T")

__all__ = ["Pending", "fork_call", "parallel_available"]


def parallel_available() -> bool:
    """Whether :func:`fork_call` forks (see the module docstring for when it does not)."""
    return (
        hasattr(os, "fork")
        and (os.cpu_count() or 1) > 1
        and threading.active_count() == 1  # no other Python thread may hold a lock
        and os.environ.get("ACS_PARALLEL", "1") != "0"
    )


class _NotSendable(TypeError):
    """A value :func:`_encode` does not carry."""


def _qualified(cls: type) -> str:
    return f"{cls.__module__}:{cls.__qualname__}"


def _class(name: str) -> type:
    module, _, qual = name.partition(":")
    if module != "builtins" and module.split(".")[0] != "acs":
        raise ValueError(f"forked result names a class outside acs: {name}")
    obj: object = importlib.import_module(module)
    for part in qual.split("."):
        obj = getattr(obj, part)
    if not isinstance(obj, type):
        raise ValueError(f"forked result names a non-class: {name}")
    return obj


def _encode(v: object) -> object:  # noqa: PLR0911 - one branch per kind
    """``v`` as a tree of builtins that :mod:`marshal` writes (see the module docstring)."""
    if isinstance(v, enum.Enum):  # before the scalars: a StrEnum is a str
        return ("e", _qualified(type(v)), _encode(v.value))
    if isinstance(v, np.generic):  # before the scalars: np.float64 is a float
        return ("s", v.dtype.str, v.tobytes())
    if v is None or type(v) in (bool, int, float, complex, str, bytes):
        return ("p", v)
    if isinstance(v, np.ndarray):
        if v.dtype.hasobject:
            raise _NotSendable("object array")
        return ("a", v.dtype.str, v.shape, np.ascontiguousarray(v).tobytes())
    if dataclasses.is_dataclass(v) and not isinstance(v, type):
        if not type(v).__module__.startswith("acs."):
            raise _NotSendable(_qualified(type(v)))
        state = (
            vars(v)
            if hasattr(v, "__dict__")
            else {f.name: getattr(v, f.name) for f in dataclasses.fields(v)}
        )
        return ("d", _qualified(type(v)), tuple((k, _encode(x)) for k, x in state.items()))
    if type(v) in (tuple, list):  # a named tuple is not sent (its type would be lost)
        return ("t" if isinstance(v, tuple) else "l", tuple(_encode(x) for x in v))
    if type(v) is dict:
        return ("m", tuple((_encode(k), _encode(x)) for k, x in v.items()))
    if isinstance(v, PurePath):
        return ("f", _qualified(type(v)).replace(":", "."), str(v))
    raise _NotSendable(_qualified(type(v)))


def _decode(t: object) -> object:  # noqa: PLR0911
    kind = t[0]  # type: ignore[index]
    if kind == "p":
        return t[1]  # type: ignore[index]
    if kind == "a":
        _, dtype, shape, raw = t  # type: ignore[misc]
        return np.frombuffer(raw, dtype=np.dtype(dtype)).reshape(shape).copy()
    if kind == "s":
        return np.frombuffer(t[2], dtype=np.dtype(t[1]))[0]  # type: ignore[index]
    if kind == "e":
        return _class(t[1])(_decode(t[2]))  # type: ignore[index]
    if kind == "d":
        cls = _class(t[1])  # type: ignore[index]
        if not dataclasses.is_dataclass(cls):
            raise ValueError(f"forked result: {t[1]} is not a dataclass")  # type: ignore[index]
        obj = object.__new__(cls)
        for k, x in t[2]:  # type: ignore[index]
            object.__setattr__(obj, k, _decode(x))
        return obj
    if kind in ("t", "l"):
        items = [_decode(x) for x in t[1]]  # type: ignore[index]
        return tuple(items) if kind == "t" else items
    if kind == "m":
        return {_decode(k): _decode(x) for k, x in t[1]}  # type: ignore[index]
    if kind == "f":
        import pathlib

        return getattr(pathlib, t[1].rsplit(".", 1)[1])(t[2])  # type: ignore[index]
    raise ValueError(f"forked result: unknown kind {kind!r}")


def _encode_error(exc: BaseException, text: str) -> object:
    cls = type(exc)
    try:
        args = (_encode(tuple(exc.args)), _encode(dict(getattr(exc, "__dict__", {}))))
    except _NotSendable:
        args = None
    ok = cls.__module__ == "builtins" or cls.__module__.split(".")[0] == "acs"
    return (_qualified(cls) if ok else "", args, text)


def _decode_error(t: object) -> BaseException:
    name, args, text = t  # type: ignore[misc]
    if name and args is not None:
        try:
            cls = _class(name)
            exc = cls.__new__(cls)
            exc.args = _decode(args[0])  # type: ignore[assignment]
            for k, x in _decode(args[1]).items():  # type: ignore[union-attr]
                setattr(exc, k, x)
            return exc
        except Exception:  # noqa: BLE001 - fall back to the text
            pass
    return RuntimeError(f"forked computation failed:\n{text}")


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
            os.environ["ACS_PARALLEL"] = "0"  # a child does not fork again
            code = 0
            try:
                assert self._fn is not None
                value = self._fn()
                try:
                    data = marshal.dumps(("ok", _encode(value)))
                except _NotSendable:
                    data = marshal.dumps(("serial", None))
            except BaseException as exc:  # noqa: BLE001 - handed to the parent
                data = marshal.dumps(("error", _encode_error(exc, traceback.format_exc())))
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
        if self._pid:
            with os.fdopen(self._fd, "rb") as f:
                data = f.read()
            _, status = os.waitpid(self._pid, 0)
            self._pid = 0
            if not data:
                self._fn = None
                raise RuntimeError(f"forked computation died without a result (status {status})")
            kind, tree = marshal.loads(data)
            if kind == "error":
                self._fn = None
                raise _decode_error(tree)
            if kind == "ok":
                self._value, self._done, self._fn = _decode(tree), True, None  # type: ignore[assignment]
                return self._value  # type: ignore[return-value]
            # "serial": the value cannot cross; computed here below
        assert self._fn is not None
        fn, self._fn = self._fn, None
        self._value, self._done = fn(), True
        return self._value

    def cancel(self) -> None:
        """End the child if its value was not collected (the caller failed meanwhile)."""
        if self._pid:
            import signal

            try:
                os.kill(self._pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            os.waitpid(self._pid, 0)
            os.close(self._fd)
            self._pid = 0
        self._fn = None


def fork_call(fn: Callable[[], T]) -> Pending[T]:
    """Start ``fn()`` in a forked child (or, see the module docstring, later in the caller);
    ``.result()`` waits for its value, ``.cancel()`` ends a child whose value is not
    wanted any more."""
    return Pending(fn)
