"""Second-order jets: values with exact first and second derivatives (numpy only).

A :class:`Jet` carries ``v`` (any shape ``X``), ``d`` (``(n,) + X``: first derivatives along
``n`` coordinates) and ``dd`` (``(n, n) + X``; ``None`` for a first-order jet, whose
results are first order too: :meth:`Jet.first`). Bilinear operations follow the product rule,
so polynomial and rotation-matrix expressions get exact derivatives. This is what the
analytic linearisation (:mod:`acs.model.linear_analytic`) uses to write the docs/dynamics.md §5
quantities and their derivatives once, in numpy, independently of casadi.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Jet:
    v: np.ndarray
    d: np.ndarray
    dd: np.ndarray | None

    @staticmethod
    def const(value: np.ndarray, n: int, *, first_order: bool = False) -> Jet:
        v = np.array(value, dtype=float)  # a copy: callers fill derivatives in place
        dd = None if first_order else np.zeros((n, n) + v.shape)
        return Jet(v, np.zeros((n,) + v.shape), dd)

    def first(self) -> Jet:
        """The same jet without second derivatives (shared arrays)."""
        return Jet(self.v, self.d, None)

    @property
    def n(self) -> int:
        return self.d.shape[0]

    def __add__(self, other: Jet) -> Jet:
        dd = None if self.dd is None or other.dd is None else self.dd + other.dd
        return Jet(self.v + other.v, self.d + other.d, dd)

    def __sub__(self, other: Jet) -> Jet:
        dd = None if self.dd is None or other.dd is None else self.dd - other.dd
        return Jet(self.v - other.v, self.d - other.d, dd)

    def scale(self, a: float) -> Jet:
        return Jet(a * self.v, a * self.d, None if self.dd is None else a * self.dd)

    @property
    def T(self) -> Jet:
        dd = None if self.dd is None else np.swapaxes(self.dd, -1, -2)
        return Jet(np.swapaxes(self.v, -1, -2), np.swapaxes(self.d, -1, -2), dd)

    def __matmul__(self, other: Jet) -> Jet:
        return bilinear(np.matmul, self, other)


def bilinear(op: Callable[[np.ndarray, np.ndarray], np.ndarray], a: Jet, b: Jet) -> Jet:
    """``op(a, b)`` for a bilinear, broadcasting ``op`` (matmul, cross, multiply)."""
    v = op(a.v, b.v)
    d = op(a.d, b.v[None]) + op(a.v[None], b.d)
    if a.dd is None or b.dd is None:
        return Jet(v, d, None)
    dd = (
        op(a.dd, b.v[None, None])
        + op(a.d[:, None], b.d[None, :])
        + op(a.d[None, :], b.d[:, None])
        + op(a.v[None, None], b.dd)
    )
    return Jet(v, d, dd)


def cross(a: Jet, b: Jet) -> Jet:
    """Cross product of vector jets (last axis of length 3)."""
    return bilinear(lambda x, y: np.cross(x, y, axis=-1), a, b)


def dot(a: Jet, b: Jet) -> Jet:
    """Dot product of vector jets."""
    return bilinear(lambda x, y: np.sum(x * y, axis=-1), a, b)


def outer(a: Jet, b: Jet) -> Jet:
    """``a b^T`` of vector jets."""
    return bilinear(lambda x, y: x[..., :, None] * y[..., None, :], a, b)


def times_identity(a: Jet) -> Jet:
    """Scalar jet times the 3x3 identity."""
    eye = np.eye(3)
    dd = None if a.dd is None else a.dd[..., None, None] * eye
    return Jet(a.v[..., None, None] * eye, a.d[..., None, None] * eye, dd)
