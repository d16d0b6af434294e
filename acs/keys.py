"""Content keys for caches: a hashable value that equals another exactly when the two objects
hold the same data (no pickle: dataclasses, enums, numpy arrays, numbers, strings, sequences
and mappings, recursively; floats by their exact bits)."""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Hashable, Mapping
from typing import Any

import numpy as np


def content_key(value: Any) -> Hashable:
    """A hashable key of ``value``'s content: equal keys exactly when the data are equal.

    Handles ``None``, numbers (floats by their exact bits), strings, bytes, enums, numpy
    arrays (dtype, shape and bytes), dataclass instances (field by field), mappings and
    lists/tuples, recursively; a type tag is part of the key.

    Raises
    ------
    TypeError
        For any other type, so that an unknown object never silently shares a key.
    """
    if value is None or isinstance(value, bool | int | str | bytes):
        return (type(value).__name__, value)
    if isinstance(value, float | np.floating):
        return ("float", float(value).hex())
    if isinstance(value, complex | np.complexfloating):
        return ("complex", complex(value).real.hex(), complex(value).imag.hex())
    if isinstance(value, np.integer | np.bool_):
        return (type(value).__name__, value.item())
    if isinstance(value, enum.Enum):
        return (type(value).__qualname__, value.name)
    if isinstance(value, np.ndarray):
        a = np.ascontiguousarray(value)
        return ("ndarray", a.dtype.str, a.shape, a.tobytes())
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return (
            type(value).__qualname__,
            tuple((f.name, content_key(getattr(value, f.name))) for f in dataclasses.fields(value)),
        )
    if isinstance(value, Mapping):
        return ("map", tuple(sorted((repr(k), content_key(v)) for k, v in value.items())))
    if isinstance(value, list | tuple):
        return (type(value).__name__, tuple(content_key(v) for v in value))
    raise TypeError(f"no content key for {type(value).__name__}: {value!r}")


__all__ = ["content_key"]
