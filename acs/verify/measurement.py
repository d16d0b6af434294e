"""The controller's measurement vector at one sample (scalar arithmetic: the per-sample loop
calls it once per sample; :mod:`acs.verify.fused` has its casadi twin, same operation order)."""

from __future__ import annotations

import math

import numpy as np

from acs.model.attitude import FloatArray

__all__ = ["measurement_vector"]


def measurement_vector(
    q_ref: FloatArray,
    omega_ref: FloatArray,
    alpha_ref: FloatArray,
    q_meas: FloatArray,
    omega_meas: FloatArray,
    phi_meas: FloatArray,
    phi_nom: FloatArray,
    h: FloatArray,
) -> FloatArray:
    """The controller's signal vector (order of :func:`acs.hardware.controller.measurement_names`).

    Scalar arithmetic: this runs once per sample.
    """
    rw, rx, ry, rz = q_ref.tolist()
    mw, mx, my, mz = q_meas.tolist()
    # q_err = conj(q_ref) (x) q_meas
    w = rw * mw + rx * mx + ry * my + rz * mz
    x = rw * mx - rx * mw - ry * mz + rz * my
    y = rw * my + rx * mz - ry * mw - rz * mx
    z = rw * mz - rx * my + ry * mx - rz * mw
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    s = math.sqrt(x * x + y * y + z * z)
    k = 2.0 * math.atan2(s, w) / s if s > 1e-12 else 2.0 / w
    # C(q_err) maps bus to reference axes; reference vectors to bus axes with C^T.
    c00, c01, c02 = w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)
    c10, c11, c12 = 2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)
    c20, c21, c22 = 2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z
    ox, oy, oz = omega_ref.tolist()
    ax, ay, az = alpha_ref.tolist()
    gx, gy, gz = omega_meas.tolist()
    bx = c00 * ox + c10 * oy + c20 * oz
    by = c01 * ox + c11 * oy + c21 * oz
    bz = c02 * ox + c12 * oy + c22 * oz
    nh = phi_meas.size
    out = np.empty(12 + nh + h.size)
    out[0:12] = (
        k * x,
        k * y,
        k * z,
        gx - bx,
        gy - by,
        gz - bz,
        bx,
        by,
        bz,
        c00 * ax + c10 * ay + c20 * az,
        c01 * ax + c11 * ay + c21 * az,
        c02 * ax + c12 * ay + c22 * az,
    )
    if nh:
        out[12 : 12 + nh] = phi_meas - phi_nom
    out[12 + nh :] = h
    return out
