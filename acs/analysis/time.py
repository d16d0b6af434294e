"""Time responses for the report: linear closed-loop steps, and arrays from elsewhere.

:func:`step_response` simulates the linear closed loop of a :class:`FeedbackLoop` for a step
of the reference of one sensor channel (the reference enters at the controller input,
``u = -K (y - r)`` for negative feedback). :func:`time_response` wraps arrays computed
elsewhere (e.g. by the nonlinear verification engine) so that both can be overlaid by
:func:`acs.plotting.plot_step` via a :class:`StepComparison`.
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from acs.analysis.freqresp import FloatArray
from acs.analysis.loop import FeedbackLoop
from acs.analysis.results import Result, array_field
from acs.errors import AcsInputError


@dataclass(frozen=True, kw_only=True)
class TimeResponse(Result):
    """Named time histories.

    Attributes
    ----------
    label : e.g. ``"linear"`` or ``"nonlinear"``.
    names : signal names, one per column of ``y``.
    t : (nt,) s.  y : (nt, len(names)).
    """

    label: str
    names: tuple[str, ...]
    t: FloatArray = array_field()
    y: FloatArray = array_field()

    def signal(self, name: str) -> FloatArray:
        if name not in self.names:
            raise KeyError(f"{self.label}: no signal {name!r}; have {list(self.names)}")
        return self.y[:, self.names.index(name)]


@dataclass(frozen=True, kw_only=True)
class StepComparison(Result):
    """Several responses to the same step, to overlay (the first is drawn dashed)."""

    title: str
    responses: tuple[TimeResponse, ...]

    def __post_init__(self) -> None:
        if not self.responses:
            raise AcsInputError("a step comparison needs at least one response")


def time_response(
    t: FloatArray, y: FloatArray, *, names: tuple[str, ...], label: str
) -> TimeResponse:
    """Validate and wrap arrays: ``t`` (nt,) increasing, ``y`` (nt, len(names)) finite."""
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    if y.ndim == 1:
        y = y[:, None]
    if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0):
        raise AcsInputError(f"{label}: t must be a 1-D increasing array, got shape {t.shape}")
    if y.shape != (t.size, len(names)):
        raise AcsInputError(
            f"{label}: y must have shape ({t.size}, {len(names)}) for signals {list(names)}, "
            f"got {y.shape}"
        )
    if not np.all(np.isfinite(y)):
        raise AcsInputError(f"{label}: y has non-finite values")
    return TimeResponse(label=label, names=tuple(names), t=t, y=y)


def step_response(
    loop: FeedbackLoop,
    *,
    reference: str,
    duration: float,
    amplitude: float = 1.0,
    n_points: int = 1000,
    label: str = "linear",
) -> TimeResponse:
    """Linear closed-loop response of the sensors to a reference step on ``reference``.

    Parameters
    ----------
    reference : sensor name whose reference steps by ``amplitude`` at ``t = 0``.
    duration : s.  n_points : samples (continuous loops; sampled loops use their period).
    """
    if reference not in loop.sensors:
        raise AcsInputError(f"step: no sensor {reference!r}; sensors: {list(loop.sensors)}")
    if not np.isfinite(duration) or duration <= 0.0:
        raise AcsInputError(f"step: duration must be > 0 s, got {duration}")
    cl = loop.closed_loop()
    t = (
        np.arange(0.0, duration + 0.5 * loop.dt, loop.dt)
        if loop.dt
        else np.linspace(0.0, duration, n_points)
    )
    U = np.zeros((len(loop.sensors), t.size))
    U[loop.sensors.index(reference)] = amplitude
    res = ct.forced_response(cl, T=t, U=U)
    y = np.asarray(res.outputs).reshape(len(loop.sensors), -1).T
    return TimeResponse(label=label, names=loop.sensors, t=np.asarray(res.time, float), y=y)


@dataclass(frozen=True, kw_only=True)
class StepInfo(Result):
    """``stepinfo`` of one response to a step from 0 to ``final`` (MATLAB's definitions, as
    :func:`control.step_info`).

    Attributes
    ----------
    final : the final value the response is referred to.
    rise_time : s, from 10 % to 90 % of ``final`` (None if 90 % is never reached).
    settling_time : s, the first time after which ``|y - final|`` stays within
        ``settle * |final|`` (None if it never does on the record).
    overshoot_percent : ``100 (max y - final) / final`` (>= 0).
    peak : ``max |y|``, at ``peak_time`` s.  settle : the band, relative.
    """

    final: float
    rise_time: float | None
    settling_time: float | None
    overshoot_percent: float
    peak: float
    peak_time: float
    settle: float


def step_info(
    t: FloatArray, y: FloatArray, *, final: float = 1.0, settle: float = 0.02
) -> StepInfo:
    """``stepinfo`` of ``y(t)`` (see :class:`StepInfo`), ``t[0]`` the step time.

    Rise and settling instants are interpolated linearly between samples (as
    :func:`control.step_info` does for the rise, and conservatively for settling: the
    sample after the last excursion)."""
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    if t.ndim != 1 or y.shape != t.shape or t.size < 2:
        raise AcsInputError(
            f"step_info: t and y must be 1-D of equal length, got {t.shape}, {y.shape}"
        )
    if final == 0.0 or not np.isfinite(final):
        raise AcsInputError(f"step_info: final must be finite and nonzero, got {final}")
    t = t - t[0]
    yn = y / final  # normalised: 0 -> 1

    def first(level: float) -> float | None:
        k = np.flatnonzero(yn >= level)
        if not k.size:
            return None
        i = int(k[0])
        if i == 0:
            return float(t[0])
        f = (level - yn[i - 1]) / (yn[i] - yn[i - 1])
        return float(t[i - 1] + f * (t[i] - t[i - 1]))

    lo, hi = first(0.1), first(0.9)
    rise = None if lo is None or hi is None else hi - lo
    out = np.flatnonzero(np.abs(yn - 1.0) > settle)
    if not out.size:
        settling: float | None = 0.0
    elif out[-1] == t.size - 1:
        settling = None
    else:
        settling = float(t[out[-1] + 1])
    ip = int(np.argmax(np.abs(y)))
    return StepInfo(
        final=float(final),
        rise_time=rise,
        settling_time=settling,
        overshoot_percent=float(max(0.0, 100.0 * (np.max(yn) - 1.0))),
        peak=float(np.abs(y[ip])),
        peak_time=float(t[ip]),
        settle=float(settle),
    )


def unit_step(
    response: TimeResponse, initial_error: FloatArray, *, label: str | None = None
) -> TimeResponse:
    """The attitude errors of ``response`` after a reference step, as unit step responses:
    ``y_i = 1 - e_i / e_i(0)`` with ``initial_error`` the signed error ``e_i(0)`` each starts
    from (signals starting at zero error are dropped)."""
    e0 = np.asarray(initial_error, float)
    if e0.shape != (len(response.names),):
        raise AcsInputError(
            f"unit_step: {len(response.names)} initial errors needed, got shape {e0.shape}"
        )
    keep = np.flatnonzero(np.abs(e0) > 0)
    y = 1.0 - response.y[:, keep] / e0[keep]
    return TimeResponse(
        label=label or response.label,
        names=tuple(response.names[i] for i in keep),
        t=response.t,
        y=y,
    )


__all__ = [
    "StepComparison",
    "StepInfo",
    "TimeResponse",
    "step_info",
    "step_response",
    "time_response",
    "unit_step",
]
