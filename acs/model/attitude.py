"""Quaternion helpers (numpy, vectorised over leading axes).

Conventions (as in :mod:`acs.model.nonlinear`; shared by the plant, the I/O and the
verification engine): unit quaternions scalar first, ``q_IB`` maps bus components to
inertial ones, ``v_I = C(q_IB) v_B``; composition
``q_IC = q_IB (x) q_BC``. Rotation vectors are ``angle * axis``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])


def qmul(a: FloatArray, b: FloatArray) -> FloatArray:
    """Hamilton product ``a (x) b`` (scalar first), broadcasting over leading axes."""
    aw, ax, ay, az = np.moveaxis(np.asarray(a, float), -1, 0)
    bw, bx, by, bz = np.moveaxis(np.asarray(b, float), -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def qmul4(a: FloatArray, b: FloatArray) -> FloatArray:
    """:func:`qmul` of two single quaternions (scalar arithmetic: for per-sample use)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ]
    )


def qconj(q: FloatArray) -> FloatArray:
    """Conjugate (inverse of a unit quaternion)."""
    out = np.array(q, dtype=float, copy=True)
    out[..., 1:] *= -1.0
    return out


def normalise(q: FloatArray) -> FloatArray:
    q = np.asarray(q, dtype=float)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def from_rotvec(v: FloatArray) -> FloatArray:
    """Quaternion of the rotation ``v = angle * axis`` (rad)."""
    v = np.asarray(v, dtype=float)
    angle = np.linalg.norm(v, axis=-1, keepdims=True)
    half = 0.5 * angle
    # sin(a/2)/a, with its series near zero
    k = np.where(
        angle > 1e-8, np.sin(half) / np.where(angle > 1e-8, angle, 1.0), 0.5 - angle**2 / 48.0
    )
    return np.concatenate([np.cos(half), k * v], axis=-1)


def to_rotvec(q: FloatArray) -> FloatArray:
    """Rotation vector (rad) of a unit quaternion, on the short way (angle <= pi)."""
    q = np.asarray(q, dtype=float)
    sign = np.where(q[..., :1] < 0.0, -1.0, 1.0)
    w = sign * q[..., :1]
    v = sign * q[..., 1:]
    s = np.linalg.norm(v, axis=-1, keepdims=True)
    angle = 2.0 * np.arctan2(s, w)
    k = np.where(s > 1e-12, angle / np.where(s > 1e-12, s, 1.0), 2.0 / np.maximum(w, 1e-300))
    return k * v


def to_dcm(q: FloatArray) -> FloatArray:
    """``C(q)`` with ``v_I = C v_B`` (shape (..., 3, 3))."""
    w, x, y, z = np.moveaxis(normalise(q), -1, 0)
    return np.stack(
        [
            np.stack([w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z], -1),
        ],
        axis=-2,
    )


def from_dcm(C: FloatArray) -> FloatArray:
    """Scalar-first quaternion (w >= 0) of a rotation matrix (Shepperd's method)."""
    C = np.asarray(C, dtype=float)
    tr = np.trace(C)
    k = int(np.argmax([tr, C[0, 0], C[1, 1], C[2, 2]]))
    if k == 0:
        w = 0.5 * np.sqrt(1.0 + tr)
        q = np.array(
            [
                w,
                (C[2, 1] - C[1, 2]) / (4 * w),
                (C[0, 2] - C[2, 0]) / (4 * w),
                (C[1, 0] - C[0, 1]) / (4 * w),
            ]
        )
    else:
        i = k - 1
        j, m = (i + 1) % 3, (i + 2) % 3
        v = np.zeros(3)
        v[i] = 0.5 * np.sqrt(1.0 + C[i, i] - C[j, j] - C[m, m])
        w = (C[m, j] - C[j, m]) / (4 * v[i])
        v[j] = (C[j, i] + C[i, j]) / (4 * v[i])
        v[m] = (C[m, i] + C[i, m]) / (4 * v[i])
        q = np.concatenate([[w], v])
    return q if q[0] >= 0 else -q


def rotate(q: FloatArray, v: FloatArray) -> FloatArray:
    """``C(q) v`` (bus -> inertial for ``q_IB``), broadcasting."""
    qv = np.concatenate([np.zeros(np.shape(v)[:-1] + (1,)), v], axis=-1)
    return qmul(qmul(q, qv), qconj(q))[..., 1:]


def rotate_inverse(q: FloatArray, v: FloatArray) -> FloatArray:
    """``C(q)^T v`` (inertial -> bus for ``q_IB``)."""
    return rotate(qconj(q), v)


def nlerp(q0: FloatArray, q1: FloatArray, s: float) -> FloatArray:
    """Normalised linear interpolation (``s`` in [0, 1]) of two quaternions, short way."""
    if float(q0 @ q1) < 0.0:
        q1 = -q1
    q = (1.0 - s) * q0 + s * q1
    return q / np.sqrt(q @ q)
