"""Result of a closed-loop run: named time series, metrics, events (pure data).

Columns (one row per controller sample, SI units; the full list with units is in
``SimulationResult.names`` / ``units``): ``t``; true attitude error ``theta_x..`` (rad, bus
axes, rotation vector of ``q_ref^-1 q``) and its norm ``pointing_error``; error to the final
target ``target_error_x..`` (rad, rotation vector of ``q_f^-1 q``, :mod:`acs.verify.metrics`)
and its norm ``target_error``; body rates
``omega_x..`` and rate error ``omega_err_x..``; quaternions ``quat_*``, ``quat_ref_*``;
total angular momentum about the system centre of mass ``H_x..`` (N m s, inertial axes,
wheels included);
per hinge ``<h>_phi``, ``<h>_phi_dot``, ``<h>_phi_cmd``, ``<h>_M_e``; every modal coordinate
``<app>_qK`` and rate ``<app>_qK_dot``; pointing nodes ``<app>_<name>_x..`` and
``<app>_<name>_error`` (elastic and hinge rotation included); wheels ``wheel<i>_h``,
``wheel<i>_speed``, ``wheel<i>_tau_cmd`` (motor torque after the limits), ``wheel<i>_tau``
(net, after friction); commands ``T_cmd_x..`` (controller demand), ``T_act_x..`` (torque the
actuators deliver), ``<h>_M_e_cmd``; disturbances ``Td_x..``; the controller's measured
inputs ``meas_<signal>``; saturation flags ``torque_saturated``, ``momentum_saturated``,
``drive_saturated`` (0/1).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from acs.model.attitude import FloatArray


@dataclass(frozen=True, kw_only=True)
class Event:
    """Something a designer must know about: saturation, hinge stop, unsettled response."""

    t: float
    kind: str
    message: str


@dataclass(frozen=True, kw_only=True)
class PointingStats:
    """Statistics of one pointing error over the evaluation window (rad).

    ``ape``: maximum of the error norm over the window (absolute performance error);
    ``ape_axis``: per-axis maxima of ``|e_i|``; ``rpe``: maximum over consecutive windows of
    ``rpe_window`` s of ``|e(t) - mean_window(e)|`` (relative performance error); ``rms``:
    RMS of the norm; ``peak``: maximum of the norm over the whole run.
    """

    peak: float
    rms: float
    ape: float
    ape_axis: tuple[float, float, float]
    rpe: float


@dataclass(frozen=True, kw_only=True)
class Metrics:
    """What designers quote (SI units; times in s, angles in rad; definitions in
    :mod:`acs.verify.metrics`).

    ``manoeuvre_angle``, ``manoeuvre_axis`` (unit, ``None`` without a manoeuvre),
    ``manoeuvre_start`` and ``manoeuvre_end``: the slew (or a hold's initial error, from and
    to ``t = 0``). ``settling_time`` counts from ``manoeuvre_start`` until the error to the
    final target enters ``settle_band`` and stays; ``tracking_settling_time`` from
    ``manoeuvre_end`` on the tracking error (both ``None``: not settled within the run, or
    not evaluated when ``settle_band`` is ``None``: a hold without a manoeuvre).
    ``overshoot`` (a fraction of ``manoeuvre_angle``), ``rise_time`` (10-90 %) and
    ``peak_time`` (from ``manoeuvre_start``) of the response along the manoeuvre axis, as
    ``stepinfo`` (``None`` without a manoeuvre; ``rise_time`` also when 90 % is never
    reached). ``window`` states the APE/RPE/RMS evaluation: ``(start, end, rpe_window)``.
    """

    manoeuvre_angle: float
    manoeuvre_axis: tuple[float, float, float] | None
    manoeuvre_start: float
    manoeuvre_end: float
    settle_band: float | None
    settling_time: float | None
    tracking_settling_time: float | None
    overshoot: float | None
    rise_time: float | None
    peak_time: float | None
    bus: PointingStats
    nodes: dict[str, PointingStats]
    window: tuple[float, float, float]
    peak_modal_deflection: dict[str, tuple[float, int]]  #: app -> (m, node id)
    torque_peak: tuple[float, float, float]
    torque_rms: tuple[float, float, float]
    wheel_torque_peak: float | None
    wheel_torque_rms: float | None
    wheel_momentum_peak: float | None
    wheel_speed_peak: float | None
    drive_torque_peak: dict[str, float]
    drive_torque_rms: dict[str, float]
    torque_saturation_time: float
    torque_saturation_first: float | None
    momentum_saturation_time: float
    momentum_saturation_first: float | None
    drive_saturation_time: float
    hinge_tracking_peak: dict[str, float]

    def to_dict(self) -> dict[str, object]:
        return asdict(self)


@dataclass(frozen=True, kw_only=True)
class CheckResult:
    name: str
    passed: bool
    value: float | bool | None
    limit: float | bool
    message: str


@dataclass(frozen=True, kw_only=True)
class SimulationResult:
    """A closed-loop run: ``data[:, names.index(col)]`` is column ``col`` (one row per sample).

    ``info`` records how it was produced (sample period, delay, discretisation, integrator
    step, relinearisations, wall time, seed...).
    """

    scenario: str
    model: str
    controller: str
    names: tuple[str, ...]
    units: tuple[str, ...]
    data: FloatArray
    metrics: Metrics
    checks: tuple[CheckResult, ...] = ()
    events: tuple[Event, ...] = ()
    warnings: tuple[str, ...] = ()
    info: dict[str, object] = field(default_factory=dict)

    @property
    def t(self) -> FloatArray:
        return self.data[:, 0]

    def column(self, name: str) -> FloatArray:
        try:
            return self.data[:, self.names.index(name)]
        except ValueError:
            from acs.errors import AcsInputError

            raise AcsInputError(f"no result column {name!r}") from None

    def columns(self, prefix: str) -> FloatArray:
        """All columns whose name starts with ``prefix`` (n_samples x k)."""
        idx = [i for i, n in enumerate(self.names) if n.startswith(prefix)]
        return self.data[:, idx]

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def summary(self) -> dict[str, object]:
        """JSON-ready summary: metrics, checks, events, warnings, info."""

        def clean(v: object) -> object:
            if isinstance(v, dict):
                return {k: clean(x) for k, x in v.items()}
            if isinstance(v, list | tuple):
                return [clean(x) for x in v]
            if isinstance(v, np.generic):
                return v.item()
            if isinstance(v, float) and not np.isfinite(v):
                return None
            return v

        return clean(
            {
                "scenario": self.scenario,
                "model": self.model,
                "controller": self.controller,
                "passed": self.passed,
                "metrics": self.metrics.to_dict(),
                "checks": [asdict(c) for c in self.checks],
                "events": [asdict(e) for e in self.events],
                "warnings": list(self.warnings),
                "info": self.info,
            }
        )  # type: ignore[return-value]
