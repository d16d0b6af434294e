"""The one place where acs keeps results between calls: bounded, named, explicit memos.

Building the nonlinear plant's casadi functions, compiling an integration interval to C or
linearising around a chart costs seconds; a design review or a campaign asks for the same
object many times. Every such reuse goes through a :class:`Memo` declared at module level
(``_PLANTS = Memo("verify.plants", maxsize=8)``) and nowhere else: no module-level dict,
no ``functools.lru_cache``, nothing written into another object's ``__dict__``
(``tests/test_memo.py`` scans ``acs/`` for them).

Keys
    A memo entry is found by a hashable ``key`` that describes the *content* it was made
    from: numbers, strings, enums, tuples, or :func:`acs.keys.content_key` of dataclasses
    and arrays (exact bits, no pickle). Objects whose content has no key (a spacecraft
    model with its meshes, a casadi ``Function``, a plant object) are passed as the
    ``owner``: the entry belongs to that very object, is found only for it (identity,
    checked on every hit, never ``id()`` alone) and is dropped when the owner is
    garbage-collected (a weak reference; an owner that cannot be weakly referenced is held
    until the entry is evicted).
Bounds
    Each memo keeps at most ``maxsize`` entries and evicts the least recently used one.
    A value that refers to its owner keeps the owner alive until it is evicted, so the
    bound is also the memory bound.
Clearing
    :meth:`Memo.clear` empties one memo, :func:`clear` every memo of the process (tests that
    must start cold, a long session that changed models). Results never depend on whether
    an entry was found: a memo only saves time.
Disk tier
    Compiled C code is also kept across processes, under ``$ACS_CACHE_DIR`` (default
    ``~/.cache/acs``), keyed by the SHA-256 of the generated source
    (:mod:`acs.sim.compile`); an in-process memo in front of it saves the code generation
    needed to look it up. Deleting that folder is always safe.

Thread safety: lookups and insertions hold a lock; ``make`` runs outside it (two threads
missing at once both build, the last one is kept).

See ``docs/performance.md`` for the memos acs declares and their sizes.
"""

from __future__ import annotations

import functools
import threading
import weakref
from collections import OrderedDict
from collections.abc import Callable, Hashable
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from acs.keys import content_key

V = TypeVar("V")

__all__ = ["Memo", "MemoInfo", "clear", "memoised", "memos"]

#: every Memo made in this process (the registry of :func:`memos` and :func:`clear`)
_REGISTRY: list[Memo[Any]] = []


@dataclass(frozen=True, kw_only=True)
class MemoInfo:
    """Counters of one memo (since it was made or last cleared)."""

    name: str
    size: int
    maxsize: int
    hits: int
    misses: int


class _Entry:
    __slots__ = ("owner", "value")

    def __init__(self, owner: Callable[[], object] | None, value: object) -> None:
        self.owner = owner  # returns the owner object (weakref, or a strong holder)
        self.value = value


class Memo(Generic[V]):
    """A named, bounded, thread-safe memo: values found by a content key (and optionally an
    owner object), least recently used evicted first (keys, owners and bounds in the
    module docstring).

    Parameters
    ----------
    name
        Dotted name, for :func:`memos` and messages (``"verify.plants"``).
    maxsize
        Largest number of entries kept (least recently used evicted first); >= 1.
    """

    def __init__(self, name: str, *, maxsize: int) -> None:
        if maxsize < 1:
            raise ValueError(f"memo {name!r}: maxsize must be >= 1, got {maxsize}")
        self.name = name
        self.maxsize = int(maxsize)
        self._entries: OrderedDict[Hashable, _Entry] = OrderedDict()
        self._lock = threading.RLock()
        self._hits = 0
        self._misses = 0
        _REGISTRY.append(self)

    def get(
        self,
        key: Hashable,
        make: Callable[[], V],
        *,
        owner: object | None = None,
        keep: Callable[[V], bool] | None = None,
    ) -> V:
        """The value stored under ``key`` (for ``owner``), else ``make()``, stored and returned.

        ``key`` must be hashable and describe content (see the module docstring); ``owner`` is an
        object the value belongs to, matched by identity; ``keep(value)`` false: a made
        value is returned without being stored (e.g. a compilation that fell back)."""
        full = key if owner is None else (id(owner), key)
        with self._lock:
            entry = self._entries.get(full)
            if entry is not None and (owner is None or entry.owner() is owner):  # type: ignore[misc]
                self._entries.move_to_end(full)
                self._hits += 1
                return entry.value  # type: ignore[return-value]
            self._misses += 1
        value = make()
        if keep is None or keep(value):
            self._store(full, owner, value)
        return value

    def _store(self, full: Hashable, owner: object | None, value: object) -> None:
        holder: Callable[[], object] | None = None
        if owner is not None:
            try:
                holder = weakref.ref(owner, functools.partial(_drop, weakref.ref(self), full))
            except TypeError:  # not weakly referenceable: held until evicted
                holder = functools.partial(_identity, owner)
        with self._lock:
            self._entries[full] = _Entry(holder, value)
            self._entries.move_to_end(full)
            while len(self._entries) > self.maxsize:
                self._entries.popitem(last=False)

    def _discard(self, full: Hashable) -> None:
        with self._lock:
            entry = self._entries.get(full)
            if entry is not None and entry.owner is not None and entry.owner() is None:
                del self._entries[full]

    def clear(self) -> None:
        """Drop every entry and reset the counters."""
        with self._lock:
            self._entries.clear()
            self._hits = self._misses = 0

    def __len__(self) -> int:
        return len(self._entries)

    @property
    def info(self) -> MemoInfo:
        return MemoInfo(
            name=self.name,
            size=len(self._entries),
            maxsize=self.maxsize,
            hits=self._hits,
            misses=self._misses,
        )

    def __repr__(self) -> str:
        i = self.info
        return f"Memo({i.name!r}, {i.size}/{i.maxsize} entries, {i.hits} hits, {i.misses} misses)"


def _identity(obj: object) -> object:
    return obj


def _drop(memo_ref: weakref.ref[Memo[Any]], full: Hashable, _dead: object) -> None:
    """Weak-reference callback: the owner of ``full`` is gone."""
    memo = memo_ref()
    if memo is not None:
        memo._discard(full)


def memoised(name: str, *, maxsize: int) -> Callable[[Callable[..., V]], Callable[..., V]]:
    """Decorator: memoise a function of content-keyed arguments (:func:`acs.keys.content_key`
    of ``(args, kwargs)``) in a :class:`Memo` named ``name``. The wrapper has ``memo`` and
    ``cache_clear()`` (as :func:`functools.lru_cache` has)."""

    def decorate(fn: Callable[..., V]) -> Callable[..., V]:
        memo: Memo[V] = Memo(name, maxsize=maxsize)

        @functools.wraps(fn)
        def wrapper(*args: Any, **kwargs: Any) -> V:
            key = content_key((args, dict(sorted(kwargs.items()))))
            return memo.get(key, lambda: fn(*args, **kwargs))

        wrapper.memo = memo  # type: ignore[attr-defined]
        wrapper.cache_clear = memo.clear  # type: ignore[attr-defined]
        return wrapper

    return decorate


def memos() -> tuple[Memo[Any], ...]:
    """Every memo of the process, in creation order."""
    return tuple(_REGISTRY)


def clear() -> None:
    """Empty every memo of the process (the disk tier under ``$ACS_CACHE_DIR`` is kept)."""
    for memo in _REGISTRY:
        memo.clear()
