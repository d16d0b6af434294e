"""Scenario specification: what a closed-loop verification run flies (pure data, SI units).

A :class:`Scenario` is read from TOML by :func:`acs.io.scenario_file.load_scenario` (format:
``docs/verification.md``). It holds the initial conditions, the attitude reference, hinge
profiles, disturbance torques and the duration; optionally the hardware (actuators, sensors)
and, for runs on a bare model, a PD controller; and the settings of the integrator, the
metrics and the pass/fail checks.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field

import numpy as np

from acs.errors import AcsInputError
from acs.hardware.actuators import ActuatorSet
from acs.hardware.sensors import SensorSuite
from acs.model.attitude import FloatArray
from acs.model.spec import Spacecraft
from acs.sim.integrator import IntegrationMethod
from acs.verify.reference import (
    AttitudeReference,
    Disturbance,
    HingeProfile,
    HoldReference,
    LvlhReference,
)


@dataclass(frozen=True, kw_only=True)
class InitialConditions:
    """Initial state. ``None`` / missing entries: ``quaternion`` and ``omega`` follow the
    reference at ``t = 0``; hinge angles and rates the drive command at ``t = 0`` (else
    ``phi_ref`` and rest);
    modal coordinates zero (undeformed); wheel momenta the wheels' bias momenta."""

    quaternion: FloatArray | None = None
    omega: FloatArray | None = None
    hinge_angles: dict[str, float] = field(default_factory=dict)
    hinge_rates: dict[str, float] = field(default_factory=dict)
    modal: dict[str, FloatArray] = field(default_factory=dict)
    modal_rates: dict[str, FloatArray] = field(default_factory=dict)
    wheel_momentum: FloatArray | None = None


@dataclass(frozen=True, kw_only=True)
class IntegratorSettings:
    """Plant integration (:mod:`acs.sim.integrator`).

    ``max_step`` (s): ETDRK4 step bound (``None``: one step per controller sample; the
    interval is split where a fractional delay requires). Relinearise when a hinge angle moved
    by ``relinearise_angle`` (rad) or a rate by ``relinearise_rate`` (rad/s) since the last
    linearisation. ``compile``: build the whole interval as C (a one-off build per
    configuration, cached; faster for long runs). The run stops with
    :class:`~acs.verify.simulator.SimulationFailure` if the body rate exceeds ``rate_limit``.

    ``method``: :class:`~acs.sim.integrator.IntegrationMethod` — ``ETDRK4`` (default),
    ``ETD2RK`` (half the cost per step, 2nd order in the nonlinear part), ``SOLVE_IVP`` (a
    reference for cross-checks and benchmarks, with ``scipy_method``, ``rtol``, ``atol``).
    """

    max_step: float | None = None
    method: IntegrationMethod = IntegrationMethod.ETDRK4
    scipy_method: str = "RK45"
    rtol: float = 1e-6
    atol: float = 1e-9
    relinearise_angle: float = float(np.deg2rad(2.0))
    relinearise_rate: float = 0.01
    compile: bool = False
    rate_limit: float = 1.0

    def __post_init__(self) -> None:
        if self.max_step is not None and not (np.isfinite(self.max_step) and self.max_step > 0):
            raise AcsInputError(f"integrator max_step must be > 0 s, got {self.max_step}")
        for key in ("relinearise_angle", "relinearise_rate", "rate_limit"):
            v = getattr(self, key)
            if not (np.isfinite(v) and v > 0):
                raise AcsInputError(f"integrator {key} must be > 0, got {v}")


@dataclass(frozen=True, kw_only=True)
class MetricSettings:
    """How the metrics are evaluated (:mod:`acs.verify.metrics`).

    ``settle_band`` (rad): settled when the bus pointing error stays within it (``None``: 2 %
    of the manoeuvre angle, or of the peak error for a hold). ``window_start`` (s): start of
    the APE/RPE/RMS window (``None``: end of the reference manoeuvre). ``rpe_window`` (s):
    length of the consecutive RPE windows. ``modal_nodes``: nodes (by appendage) where the
    peak elastic deflection is reported (missing appendage: all its nodes).
    """

    settle_band: float | None = None
    window_start: float | None = None
    rpe_window: float = 10.0
    modal_nodes: dict[str, tuple[int, ...]] = field(default_factory=dict)


@dataclass(frozen=True, kw_only=True)
class Checks:
    """Pass/fail requirements of a scenario (``None``: not checked). Angles in rad, times s."""

    max_settling_time: float | None = None
    max_overshoot: float | None = None  #: fraction of the manoeuvre angle
    max_ape: float | None = None
    max_rpe: float | None = None
    max_boresight_ape: float | None = None
    max_boresight_rpe: float | None = None
    allow_torque_saturation: bool = True
    allow_momentum_saturation: bool = True


@dataclass(frozen=True, kw_only=True)
class PDSpec:
    """The scenario's own controller for runs on a bare model: the PD law of
    :func:`acs.design.pid.pd_controller` at ``sample_period`` (s), gains from the locked
    inertia at t = 0. ``zeta``: the damping ratio (the file's ``damping`` key)."""

    bandwidth_hz: float
    zeta: float
    sample_period: float
    feedforward: bool = False


@dataclass(frozen=True, kw_only=True)
class Scenario:
    """One verification scenario: duration (s), attitude reference, hinge profiles,
    disturbances, initial conditions, noise seed, optional hardware and PD controller, and
    the integrator, metric and check settings.

    ``delay`` is the computational delay as a fraction of the sample period, in [0, 1];
    ``None``: from the design (or 0).

    Raises
    ------
    AcsInputError
        Invalid content (e.g. ``duration`` not > 0, ``delay`` outside [0, 1], two profiles
        for one hinge), naming :attr:`source`.
    """

    name: str
    duration: float
    reference: AttitudeReference = field(default_factory=HoldReference)
    hinge_profiles: tuple[HingeProfile, ...] = ()
    disturbances: tuple[Disturbance, ...] = ()
    initial: InitialConditions = field(default_factory=InitialConditions)
    gravity_gradient: bool = False
    seed: int = 0
    actuators: ActuatorSet | None = None
    sensors: SensorSuite | None = None
    controller: PDSpec | None = None
    delay: float | None = None
    integrator: IntegratorSettings = field(default_factory=IntegratorSettings)
    metrics: MetricSettings = field(default_factory=MetricSettings)
    checks: Checks = field(default_factory=Checks)
    description: str = ""
    source: str = "scenario"
    warnings: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not (np.isfinite(self.duration) and self.duration > 0.0):
            raise AcsInputError(f"duration must be > 0 s, got {self.duration}", where=self.source)
        if self.delay is not None and not 0.0 <= self.delay <= 1.0:
            raise AcsInputError(
                f"delay must be a fraction of the sample period in [0, 1], got {self.delay}",
                where=self.source,
            )
        names = [p.hinge for p in self.hinge_profiles]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise AcsInputError(f"more than one hinge profile for {dup}", where=self.source)


def did_you_mean(word: str, candidates: list[str]) -> str:
    close = difflib.get_close_matches(word, candidates, n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def check_scenario(sc: Spacecraft, scenario: Scenario, actuators: ActuatorSet) -> None:
    """Check the scenario against the model and the hardware (names, sizes, orbit); errors
    name the scenario file."""
    where = scenario.source
    hinges = [a.name for a in sc.hinged]
    for prof in scenario.hinge_profiles:
        if prof.hinge not in hinges:
            raise AcsInputError(
                f"hinge_profile: no hinged appendage {prof.hinge!r} in model {sc.name!r}"
                f"{did_you_mean(prof.hinge, hinges)}; hinged: {hinges}",
                where=where,
            )
        if actuators.drive(prof.hinge) is None:
            raise AcsInputError(
                f"hinge_profile {prof.hinge!r} needs a drive: add [actuators.drive.{prof.hinge}]",
                where=where,
            )
    for d in actuators.drives:
        if d.hinge not in hinges:
            raise AcsInputError(
                f"actuators.drive: no hinged appendage {d.hinge!r} in model {sc.name!r}"
                f"{did_you_mean(d.hinge, hinges)}; hinged: {hinges}",
                where=where,
            )
    if (
        scenario.gravity_gradient or isinstance(scenario.reference, LvlhReference)
    ) and sc.orbit is None:
        raise AcsInputError(
            f"gravity gradient / LVLH pointing need an [orbit] in model {sc.name!r}", where=where
        )
    names = [a.name for a in sc.appendages]
    init = scenario.initial
    for table, key in ((init.hinge_angles, "hinge_angles"), (init.hinge_rates, "hinge_rates")):
        for h in table:
            if h not in hinges:
                raise AcsInputError(
                    f"initial.{key}: no hinged appendage {h!r}"
                    f"{did_you_mean(h, hinges)}; hinged: {hinges}",
                    where=where,
                )
    for table, key in ((init.modal, "modal"), (init.modal_rates, "modal_rates")):
        for a, v in table.items():
            if a not in names:
                raise AcsInputError(
                    f"initial.{key}: no appendage {a!r}{did_you_mean(a, names)}", where=where
                )
            n = sc.appendage(a).n_modes
            if np.size(v) != n:
                raise AcsInputError(
                    f"initial.{key}.{a}: needs {n} values, got {np.size(v)}", where=where
                )
    for a, ids in scenario.metrics.modal_nodes.items():
        if a not in names:
            raise AcsInputError(
                f"metrics.modal_nodes: no appendage {a!r}{did_you_mean(a, names)}", where=where
            )
        have = set(getattr(sc.appendage(a).modes, "node_ids", np.array([])).tolist())
        bad = [i for i in ids if i not in have]
        if bad:
            raise AcsInputError(
                f"metrics.modal_nodes.{a}: nodes {bad} are not in the modal data", where=where
            )
    wheels = actuators.wheels
    if init.wheel_momentum is not None:
        if wheels is None:
            raise AcsInputError(
                "initial.wheel_momentum_Nms given but there are no reaction "
                "wheels ([actuators.wheels])",
                where=where,
            )
        if np.size(init.wheel_momentum) != wheels.n:
            raise AcsInputError(
                f"initial.wheel_momentum_Nms: needs {wheels.n} values, got "
                f"{np.size(init.wheel_momentum)}",
                where=where,
            )
