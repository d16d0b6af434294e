"""Metrics of a closed-loop run (pure numerics on the sampled time series).

Definitions (all angles rad, times s; every time is a sample time of the run, so each is
resolved to one sample period ``dt``, as MATLAB's and python-control's ``stepinfo`` on data):

* **Manoeuvre**: for a slew the reference rotation (angle ``A``, unit axis ``a``) from the
  slew start ``t0`` to the slew end; for a hold the initial error ``e0`` (``A = |e0|``,
  ``a = -e0/|e0|``), ``t0 = 0`` and ending at ``t = 0``.
* **Final target** ``q_f``: a slew's target attitude, a hold's held attitude; for LVLH
  pointing the (moving) reference itself. The **error to the final target** is the rotation
  vector ``e_f = rotvec(q_f^-1 (x) q)`` (quaternions, never differences of angles); after a
  slew's end it equals the tracking error ``theta``.
* **Settling time** (``settling_time``): from the manoeuvre start ``t0`` until ``|e_f|``
  enters the settle band and stays in it to the end of the run: ``t_{k+1} - t0`` with ``k``
  the last sample at ``t >= t0`` outside the band (``0`` if none is; ``None`` if the last
  sample is outside). The band is stated or 2 % of ``A``; without a manoeuvre and a stated
  band, settling is not evaluated.
* **Tracking settling time** (``tracking_settling_time``): the same rule on the tracking
  error ``|theta|`` (to the moving reference), counted from the manoeuvre end.
* **Step response** along the manoeuvre axis, ``y(t) = A + e_f(t) . a`` (``0`` at the start,
  ``A`` on target), on the samples ``t >= t0``, as ``stepinfo``: **overshoot**
  ``max(0, max y - A) / A``; **rise time** ``t(y first >= 0.9 A) - t(y first >= 0.1 A)``
  (``None`` if ``y`` never reaches ``0.9 A``); **peak time** ``t(max |y|) - t0``.
* **APE / RPE** (ECSS-E-ST-60-10C, evaluated on the samples of the window
  ``[start, end of run]``): APE is the maximum of the error norm (and per axis); RPE is the
  maximum over consecutive windows of ``rpe_window`` s of ``|e(t) - mean_window(e)|``.
* **RMS** over the same window; **peak** over the whole run.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from acs.model.attitude import FloatArray
from acs.verify.result import Metrics, PointingStats
from acs.verify.scenario import MetricSettings


def pointing_stats(t: FloatArray, e: FloatArray, start: float, rpe_window: float) -> PointingStats:
    """:class:`PointingStats` of the error history ``e`` (n, 3)."""
    norm = np.linalg.norm(e, axis=1)
    win = t >= start - 1e-9
    if not np.any(win):
        win = np.zeros_like(win)
        win[-1] = True
    ew, tw = e[win], t[win]
    nw = norm[win]
    rpe = 0.0
    t0 = tw[0]
    n_win = max(1, int(np.floor((tw[-1] - t0) / rpe_window + 1e-9)))
    for i in range(n_win):
        lo = t0 + i * rpe_window
        hi = lo + rpe_window if i < n_win - 1 else np.inf
        sel = (tw >= lo - 1e-9) & (tw < hi - 1e-9) if i < n_win - 1 else tw >= lo - 1e-9
        if np.count_nonzero(sel) < 1:
            continue
        d = ew[sel] - ew[sel].mean(axis=0)
        rpe = max(rpe, float(np.max(np.linalg.norm(d, axis=1))))
    return PointingStats(
        peak=float(np.max(norm)),
        rms=float(np.sqrt(np.mean(nw**2))),
        ape=float(np.max(nw)),
        ape_axis=tuple(float(v) for v in np.max(np.abs(ew), axis=0)),  # type: ignore[arg-type]
        rpe=rpe,
    )


def settling_time(t: FloatArray, error: FloatArray, band: float, start: float) -> float | None:
    """Time from ``start`` until the norm of ``error`` (n, 3) enters ``band`` (rad) and
    stays in it to the last sample (the rule of the module docstring): ``t[k + 1] - start``
    with ``k`` the last sample at ``t >= start`` outside the band; ``0.0`` if none is;
    ``None`` if the last sample is outside."""
    norm = np.linalg.norm(error, axis=1)
    outside = (t >= start - 1e-9) & (norm > band)
    if not np.any(outside):
        return 0.0
    if outside[-1]:
        return None
    last = int(np.flatnonzero(outside)[-1])
    return float(t[last + 1] - start)


def step_response(
    t: FloatArray, e_final: FloatArray, *, angle: float, axis: FloatArray, start: float
) -> tuple[float | None, float | None, float | None]:
    """``(overshoot, rise_time, peak_time)`` of the response ``y = angle + e_final . axis``
    on the samples ``t >= start``, as ``stepinfo`` (see the module docstring; overshoot a
    fraction of ``angle``; all ``None`` when the run ends before ``start``)."""
    sel = t >= start - 1e-9
    ts = t[sel]
    if ts.size == 0:
        return None, None, None
    y = angle + e_final[sel] @ axis
    overshoot = max(0.0, float(np.max(y)) - angle) / angle
    lo, hi = y >= 0.1 * angle, y >= 0.9 * angle
    rise = float(ts[np.argmax(hi)] - ts[np.argmax(lo)]) if np.any(hi) else None
    peak_time = float(ts[int(np.argmax(np.abs(y)))] - start)
    return overshoot, rise, peak_time


def _saturation(t: FloatArray, flags: FloatArray, dt: float) -> tuple[float, float | None]:
    on = flags > 0.5
    if not np.any(on):
        return 0.0, None
    return float(np.count_nonzero(on) * dt), float(t[np.argmax(on)])


@dataclass(frozen=True, kw_only=True)
class Manoeuvre:
    """The commanded manoeuvre of a run, for the step-response metrics: its angle ``A``
    (rad), unit ``axis`` (``None`` without one), ``start`` ``t0`` and ``end`` (s)."""

    angle: float
    axis: FloatArray | None
    start: float
    end: float


@dataclass(frozen=True, kw_only=True)
class PointingSignals:
    """The pointing histories of a run: sample times ``t`` (s) and period ``dt``; tracking
    error ``theta`` and error to the final target ``target_error`` ``rotvec(q_f^-1 q)``
    (n, 3) rad; the pointing nodes' errors (n, 3) by name; the peak modal deflection
    ``(m, node id)`` per appendage."""

    t: FloatArray
    dt: float
    theta: FloatArray
    target_error: FloatArray
    nodes: Mapping[str, FloatArray] = field(default_factory=dict)
    deflection: Mapping[str, tuple[float, int]] = field(default_factory=dict)


@dataclass(frozen=True, kw_only=True)
class ActuationSignals:
    """The actuation histories of a run: body torque demand (n, 3) N m; wheel torque command,
    momentum and speed (n, n_wheels; ``None`` without wheels); drive torque and hinge
    tracking error per driven hinge (n,); saturation flags (n,) 0/1."""

    torque_demand: FloatArray
    torque_saturated: FloatArray
    momentum_saturated: FloatArray
    drive_saturated: FloatArray
    wheel_tau: FloatArray | None = None
    wheel_h: FloatArray | None = None
    wheel_speed: FloatArray | None = None
    drive_torque: Mapping[str, FloatArray] = field(default_factory=dict)
    hinge_tracking: Mapping[str, FloatArray] = field(default_factory=dict)


def compute_metrics(
    pointing: PointingSignals,
    manoeuvre: Manoeuvre,
    actuation: ActuationSignals,
    settings: MetricSettings,
) -> Metrics:
    """The :class:`Metrics` of a run from its sampled time series: settling and tracking
    settling times, step response (overshoot, rise and peak time), APE/RPE/RMS pointing
    statistics, torque, wheel and drive peaks and saturation times (definitions in the
    module docstring)."""
    band: float | None
    if settings.settle_band is not None:
        band = settings.settle_band
    elif manoeuvre.angle > 0.0:
        band = 0.02 * manoeuvre.angle
    else:
        band = None  # a hold without a manoeuvre: settling is not defined
    start = manoeuvre.end if settings.window_start is None else settings.window_start
    return Metrics(
        **_manoeuvre_metrics(pointing, manoeuvre, band),
        **_pointing_metrics(pointing, start, settings.rpe_window),
        **_actuation_metrics(pointing.t, pointing.dt, actuation),
    )


def _manoeuvre_metrics(p: PointingSignals, m: Manoeuvre, band: float | None) -> dict[str, Any]:
    """Settling and step-response metrics."""
    t = p.t
    settling = tracking = None
    if band is not None:
        settling = settling_time(t, p.target_error, band, m.start)
        tracking = settling_time(t, p.theta, band, m.end)
    overshoot = rise = peak_time = None
    if m.axis is not None and m.angle > 0.0:
        overshoot, rise, peak_time = step_response(
            t, p.target_error, angle=m.angle, axis=m.axis, start=m.start
        )
    return dict(
        manoeuvre_angle=float(m.angle),
        manoeuvre_axis=None if m.axis is None else tuple(float(v) for v in m.axis),
        manoeuvre_start=float(m.start),
        manoeuvre_end=float(m.end),
        settle_band=band,
        settling_time=settling,
        tracking_settling_time=tracking,
        overshoot=overshoot,
        rise_time=rise,
        peak_time=peak_time,
    )


def _pointing_metrics(p: PointingSignals, start: float, rpe_w: float) -> dict[str, Any]:
    """Bus and node pointing statistics over the window from ``start``."""
    return dict(
        bus=pointing_stats(p.t, p.theta, start, rpe_w),
        nodes={k: pointing_stats(p.t, v, start, rpe_w) for k, v in p.nodes.items()},
        window=(float(start), float(p.t[-1]), float(rpe_w)),
        peak_modal_deflection=dict(p.deflection),
    )


def _actuation_metrics(t: FloatArray, dt: float, a: ActuationSignals) -> dict[str, Any]:
    """Torque, wheel and drive peaks and RMS values; saturation times."""
    ts, tf = _saturation(t, a.torque_saturated, dt)
    ms, mf = _saturation(t, a.momentum_saturated, dt)
    ds, _ = _saturation(t, a.drive_saturated, dt)

    def rms(v: FloatArray) -> float:
        return float(np.sqrt(np.mean(v**2)))

    def peak(v: FloatArray | None) -> float | None:
        return None if v is None else float(np.max(np.abs(v)))

    T = a.torque_demand
    return dict(
        torque_peak=tuple(float(v) for v in np.max(np.abs(T), axis=0)),
        torque_rms=tuple(float(v) for v in np.sqrt(np.mean(T**2, axis=0))),
        wheel_torque_peak=peak(a.wheel_tau),
        wheel_torque_rms=None if a.wheel_tau is None else rms(a.wheel_tau),
        wheel_momentum_peak=peak(a.wheel_h),
        wheel_speed_peak=peak(a.wheel_speed),
        drive_torque_peak={k: float(np.max(np.abs(v))) for k, v in a.drive_torque.items()},
        drive_torque_rms={k: rms(v) for k, v in a.drive_torque.items()},
        torque_saturation_time=ts,
        torque_saturation_first=tf,
        momentum_saturation_time=ms,
        momentum_saturation_first=mf,
        drive_saturation_time=ds,
        hinge_tracking_peak={k: float(np.max(np.abs(v))) for k, v in a.hinge_tracking.items()},
    )
