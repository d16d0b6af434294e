"""Verification scenario files (TOML, ``schema_version = 1``) and run outputs.

:func:`load_scenario` reads a scenario (format: ``docs/verification.md``) into a validated
:class:`acs.verify.scenario.Scenario`, converting the units of the file (``_deg``, ``_arcsec``,
``_deg_s``, ``_rpm``, ...) to SI. Every error is a :class:`ScenarioError` naming the file and
the field and echoing the value; unknown keys are errors with a did-you-mean.

Quaternions: scalar first; one whose norm differs from 1 by at most ``QUAT_NORMALISE_TOL``
(1e-3) is normalised (by more than 1e-9 with a warning in ``Scenario.warnings``), any
other is an error. Axis vectors are normalised (they only give a direction).

The ``[actuators]`` and ``[sensors]`` tables are read by :mod:`acs.io.hardware_file`
(:func:`parse_actuators`, :func:`parse_sensors`); a run's CSV, NPZ and JSON outputs are
written by :func:`acs.io.result_file.write_result`. Both are re-exported here.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np

from acs.errors import AcsInputError, ModelError
from acs.io.hardware_file import parse_actuators, parse_sensors
from acs.io.result_file import write_result
from acs.io.scenario_keys import reject_renamed
from acs.io.toml_schema import Table, show, type_name
from acs.model.attitude import IDENTITY, from_rotvec, qmul
from acs.sim.integrator import IntegrationMethod
from acs.verify.reference import (
    ConstantTorque,
    HarmonicTorque,
    HingeProfile,
    HoldReference,
    LvlhReference,
    SlewProfile,
    SlewReference,
)
from acs.verify.scenario import (
    Checks,
    InitialConditions,
    IntegratorSettings,
    MetricSettings,
    PDSpec,
    Scenario,
)

__all__ = [
    "SCHEMA_VERSION",
    "ScenarioError",
    "load_scenario",
    "parse_actuators",
    "parse_scenario",
    "parse_sensors",
    "write_result",
]

SCHEMA_VERSION = 1
QUAT_NORMALISE_TOL = 1e-3
DEG = np.pi / 180.0

_TOP = (
    "schema_version",
    "name",
    "description",
    "duration_s",
    "seed",
    "gravity_gradient",
    "delay_samples",
    "initial",
    "reference",
    "hinge_profile",
    "disturbance",
    "controller",
    "actuators",
    "sensors",
    "integrator",
    "metrics",
    "checks",
)


class ScenarioError(AcsInputError):
    """Invalid scenario file content."""


def load_scenario(path: Path, *, orbit: object | None = None) -> Scenario:
    """Read a scenario file.

    ``orbit`` (an :class:`acs.model.spec.Orbit`) is needed for LVLH references and orbit-rate
    hinge tracking; without it such a scenario is an error naming the field.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError("scenario file not found", where=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"cannot read the scenario file ({exc})", where=str(path)) from None
    try:
        doc = tomllib.loads(text)
    except (ValueError, RecursionError) as exc:
        raise ScenarioError(f"not valid TOML ({exc})", where=str(path)) from None
    return parse_scenario(doc, where=str(path), orbit=orbit)


def parse_scenario(doc: object, *, where: str, orbit: object | None = None) -> Scenario:
    """Build a :class:`Scenario` from a parsed TOML document (``where`` prefixes errors)."""
    warnings: list[str] = []
    try:
        return _parse(doc, where=where, orbit=orbit, warnings=warnings)
    except ScenarioError:
        raise
    except (ModelError, AcsInputError) as exc:
        raise ScenarioError(exc.detail, where=exc.where or where) from None


# --------------------------------------------------------------------------- helpers
def _boolean(t: Table, key: str, default: bool) -> bool:
    if key not in t.data:
        return default
    v = t.data[key]
    if not isinstance(v, bool):
        raise t.error(f"{t.name(key)} must be true or false, got {type_name(v)} {show(v)}")
    return v


def _quaternion(t: Table, key: str, warnings: list[str]) -> np.ndarray:
    q = t.array(key, (4,))
    norm = float(np.linalg.norm(q))
    dev = abs(norm - 1.0)
    if dev > QUAT_NORMALISE_TOL:
        raise t.error(
            f"{t.name(key)} must be a unit quaternion (scalar first), got {show(q)} "
            f"with norm {norm:.6g}"
        )
    if dev > 1e-9:
        warnings.append(f"{t.where}: {t.name(key)} had norm {norm:.9g}; normalised")
    return q / norm


def _axis(t: Table, key: str) -> np.ndarray:
    a = t.array(key, (3,))
    n = float(np.linalg.norm(a))
    if n < 1e-12:
        raise t.error(f"{t.name(key)} must be a non-zero vector, got {show(a)}")
    return a / n


def _named_numbers(t: Table, key: str, scale: float) -> dict[str, float]:
    if key not in t.data:
        return {}
    sub = t.table(key)
    return {k: sub.number(k) * scale for k in sub.data}


def _named_arrays(t: Table, key: str) -> dict[str, np.ndarray]:
    if key not in t.data:
        return {}
    sub = t.table(key)
    return {k: sub.array(k, (None,)) for k in sub.data}


# --------------------------------------------------------------------------- sections
def _parse(doc: object, *, where: str, orbit: object | None, warnings: list[str]) -> Scenario:
    top = Table.of(doc, where=where, name="scenario")
    if not top.has("schema_version"):
        raise ScenarioError(
            f"missing required key 'schema_version' (this acs reads {SCHEMA_VERSION})", where=where
        )
    version = top.data["schema_version"]
    if isinstance(version, bool) or not isinstance(version, int) or version != SCHEMA_VERSION:
        raise ScenarioError(
            f"unsupported schema_version {show(version)} (this acs reads {SCHEMA_VERSION})",
            where=where,
        )
    top.check_keys(_TOP, required=("name", "duration_s"))
    name = top.string("name")
    if not name.strip():
        raise top.error(f"name must be a non-empty string, got {name!r}")
    duration = top.number("duration_s", positive=True)
    seed = top.integer("seed", default=0, low=0, high=2**63 - 1)
    delay = top.number("delay_samples") if top.has("delay_samples") else None
    if delay is not None and not 0.0 <= delay <= 1.0:
        raise top.error(f"delay_samples must be in [0, 1], got {show(delay)}")
    gg = _boolean(top, "gravity_gradient", False)
    if gg and orbit is None:
        raise top.error("gravity_gradient = true needs a model with an [orbit]")

    def section(key: str) -> Table | None:
        return Table.of(top.data[key], where=f"{where}: {key}", name=key) if top.has(key) else None

    reference, slew_q0 = _reference(section("reference"), orbit, warnings, where)
    initial = _initial(section("initial"), warnings)
    profiles = tuple(
        _hinge_profile(e, i, where, orbit) for i, e in enumerate(top.table_list("hinge_profile"))
    )
    dists = tuple(_disturbance(e, i, where) for i, e in enumerate(top.table_list("disturbance")))
    controller = _controller(section("controller"))
    act, sens = section("actuators"), section("sensors")
    actuators = parse_actuators(act) if act is not None else None
    sensors = parse_sensors(sens) if sens is not None else None
    integrator = _integrator(section("integrator"))
    metrics = _metrics(section("metrics"), duration)
    checks = _checks(section("checks"))
    del slew_q0
    return Scenario(
        name=name,
        description=top.optional_string("description") or "",
        duration=duration,
        reference=reference,
        hinge_profiles=profiles,
        disturbances=dists,
        initial=initial,
        gravity_gradient=gg,
        seed=seed,
        actuators=actuators,
        sensors=sensors,
        controller=controller,
        delay=delay,
        integrator=integrator,
        metrics=metrics,
        checks=checks,
        source=where,
        warnings=tuple(warnings),
    )


def _reference(t: Table | None, orbit: object | None, warnings: list[str], where: str):  # noqa: ANN202
    if t is None:
        return HoldReference(), None
    kind = t.string("kind", choices=("hold", "slew", "lvlh"))
    if kind == "hold":
        t.check_keys(("kind", "quaternion"))
        q = _quaternion(t, "quaternion", warnings) if t.has("quaternion") else IDENTITY.copy()
        return HoldReference(q=q), None
    if kind == "lvlh":
        t.check_keys(("kind", "offset_quaternion"))
        if orbit is None:
            raise t.error("kind = 'lvlh' needs a model with an [orbit]")
        qo = (
            _quaternion(t, "offset_quaternion", warnings)
            if t.has("offset_quaternion")
            else IDENTITY.copy()
        )
        return LvlhReference(orbit=orbit, q_offset=qo), None  # type: ignore[arg-type]
    t.check_keys(
        (
            "kind",
            "start_quaternion",
            "target_quaternion",
            "axis",
            "angle_deg",
            "start_s",
            "duration_s",
            "profile",
            "coast_fraction",
        ),
        required=("duration_s",),
    )
    q0 = (
        _quaternion(t, "start_quaternion", warnings)
        if t.has("start_quaternion")
        else IDENTITY.copy()
    )
    key = t.exactly_one(("target_quaternion", "angle_deg"))
    if key == "target_quaternion":
        if t.has("axis"):
            raise t.error("give target_quaternion or axis + angle_deg, not both")
        q1 = _quaternion(t, "target_quaternion", warnings)
    else:
        if not t.has("axis"):
            raise t.error("angle_deg needs an axis (start-attitude axes)")
        q1 = qmul(q0, from_rotvec(_axis(t, "axis") * t.number("angle_deg") * DEG))
    profile = SlewProfile(
        t.string("profile", default="bang_bang", choices=[p.value for p in SlewProfile])
    )
    duration = t.number("duration_s", positive=True)
    with np.errstate(all="ignore"):  # the profile's acceleration ~ angle / T^2
        finite = bool(np.isfinite(8.0 * np.pi / np.float64(duration) ** 2))
    if not finite:
        raise t.error(
            f"{t.name('duration_s')} = {duration:g} s is too short: the slew's angular "
            "acceleration (~ angle / duration^2) overflows double precision"
        )
    return SlewReference(
        q_start=q0,
        q_target=q1,
        start=t.number("start_s", default=0.0, nonnegative=True),
        duration=duration,
        profile=profile,
        coast_fraction=t.number("coast_fraction", default=0.0, nonnegative=True, below=1.0),
    ), q0


def _initial(t: Table | None, warnings: list[str]) -> InitialConditions:
    if t is None:
        return InitialConditions()
    reject_renamed(t)
    t.check_keys(
        (
            "quaternion",
            "omega_deg_s",
            "hinge_angles_deg",
            "hinge_rates_deg_s",
            "modal",
            "modal_rates",
            "wheel_momentum_Nms",
        )
    )
    return InitialConditions(
        quaternion=_quaternion(t, "quaternion", warnings) if t.has("quaternion") else None,
        omega=t.array("omega_deg_s", (3,)) * DEG if t.has("omega_deg_s") else None,
        hinge_angles=_named_numbers(t, "hinge_angles_deg", DEG),
        hinge_rates=_named_numbers(t, "hinge_rates_deg_s", DEG),
        modal=_named_arrays(t, "modal"),
        modal_rates=_named_arrays(t, "modal_rates"),
        wheel_momentum=t.array("wheel_momentum_Nms", (None,))
        if t.has("wheel_momentum_Nms")
        else None,
    )


def _hinge_profile(entry: object, i: int, where: str, orbit: object | None) -> HingeProfile:
    t = Table.of(entry, where=f"{where}: hinge_profile[{i}]", name=f"hinge_profile[{i}]")
    t.check_keys(
        ("hinge", "angle_deg", "rate_deg_s", "track_orbit_rate", "start_s", "target_angle_deg"),
        required=("hinge",),
    )
    hinge = t.string("hinge")
    t = Table(t.data, f"{where}: hinge_profile {hinge!r}")
    if t.has("rate_deg_s") and t.has("track_orbit_rate"):
        raise t.error("give rate_deg_s or track_orbit_rate, not both")
    rate = t.number("rate_deg_s", default=0.0) * DEG
    if _boolean(t, "track_orbit_rate", False):
        if orbit is None:
            raise t.error("track_orbit_rate = true needs a model with an [orbit]")
        rate = float(orbit.mean_motion)  # type: ignore[attr-defined]
    a1 = t.number("target_angle_deg") * DEG if t.has("target_angle_deg") else None
    if a1 is not None and rate == 0.0:
        raise t.error("target_angle_deg needs a non-zero rate_deg_s (or track_orbit_rate)")
    return HingeProfile(
        hinge=hinge,
        angle0=t.number("angle_deg", default=0.0) * DEG,
        rate=rate,
        start=t.number("start_s", default=0.0, nonnegative=True),
        angle1=a1,
    )


def _disturbance(entry: object, i: int, where: str):  # noqa: ANN202
    t = Table.of(entry, where=f"{where}: disturbance[{i}]", name=f"disturbance[{i}]")
    kind = t.string("kind", choices=("constant", "step", "harmonic"))
    start = t.number("start_s", default=0.0, nonnegative=True)
    end = t.number("end_s", default=np.inf) if t.has("end_s") else np.inf
    if end <= start:
        raise t.error(f"end_s must be > start_s, got {end} <= {start}")
    if kind in ("constant", "step"):
        t.check_keys(("kind", "torque_Nm", "start_s", "end_s"), required=("torque_Nm",))
        if kind == "step" and not t.has("start_s"):
            raise t.error("a step disturbance needs start_s")
        return ConstantTorque(torque=t.array("torque_Nm", (3,)), start=start, end=end)
    t.check_keys(
        ("kind", "amplitude_Nm", "freq_hz", "phase_deg", "start_s", "end_s"),
        required=("amplitude_Nm", "freq_hz"),
    )
    return HarmonicTorque(
        amplitude=t.array("amplitude_Nm", (3,)),
        freq_hz=t.number("freq_hz", positive=True),
        phase=t.number("phase_deg", default=0.0) * DEG,
        start=start,
        end=end,
    )


def _controller(t: Table | None) -> PDSpec | None:
    if t is None:
        return None
    t.check_keys(
        ("kind", "bandwidth_hz", "damping", "sample_period_s", "feedforward"),
        required=("kind", "bandwidth_hz", "damping", "sample_period_s"),
    )
    t.string("kind", choices=("pd",))
    dt = t.number("sample_period_s", positive=True)
    bw = t.number("bandwidth_hz", positive=True)
    if bw >= 0.5 / dt:
        raise t.error(f"bandwidth_hz must be below the Nyquist frequency {0.5 / dt:g} Hz, got {bw}")
    return PDSpec(
        bandwidth_hz=bw,
        zeta=t.number("damping", positive=True),  # the file keeps its `damping` key
        sample_period=dt,
        feedforward=_boolean(t, "feedforward", False),
    )


def _integrator(t: Table | None) -> IntegratorSettings:
    if t is None:
        return IntegratorSettings()
    t.check_keys(
        (
            "max_step_s",
            "relinearise_angle_deg",
            "relinearise_rate_deg_s",
            "compile",
            "rate_limit_deg_s",
            "method",
            "scipy_method",
            "rtol",
            "atol",
        )
    )
    d = IntegratorSettings()
    method = IntegrationMethod(
        t.string("method", default="etdrk4", choices=[m.value for m in IntegrationMethod])
    )
    for key in ("scipy_method", "rtol", "atol"):
        if t.has(key) and method is not IntegrationMethod.SOLVE_IVP:
            raise t.error(f"{t.name(key)} applies to method = 'solve_ivp' only")
    return IntegratorSettings(
        method=method,
        scipy_method=t.string(
            "scipy_method",
            default="RK45",
            choices=("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA"),
        ),
        rtol=t.number("rtol", default=1e-6, positive=True),
        atol=t.number("atol", default=1e-9, positive=True),
        max_step=t.number("max_step_s", positive=True) if t.has("max_step_s") else None,
        relinearise_angle=t.number("relinearise_angle_deg", positive=True) * DEG
        if t.has("relinearise_angle_deg")
        else d.relinearise_angle,
        relinearise_rate=t.number("relinearise_rate_deg_s", positive=True) * DEG
        if t.has("relinearise_rate_deg_s")
        else d.relinearise_rate,
        compile=_boolean(t, "compile", False),
        rate_limit=t.number("rate_limit_deg_s", positive=True) * DEG
        if t.has("rate_limit_deg_s")
        else d.rate_limit,
    )


#: At most this many RPE windows over a scenario (each is a pass over its samples): a
#: window of 1e-300 s would otherwise run for ever.
MAX_RPE_WINDOWS = 10_000


def _metrics(t: Table | None, duration: float) -> MetricSettings:
    if t is None:
        return MetricSettings()
    w = t.number("rpe_window_s", default=10.0, positive=True)
    if duration / w > MAX_RPE_WINDOWS:
        raise t.error(
            f"{t.name('rpe_window_s')} = {w:g} s would make {duration / w:.3g} RPE windows "
            f"over duration_s = {duration:g} s (at most {MAX_RPE_WINDOWS})"
        )
    t.check_keys(("settle_band_deg", "window_start_s", "rpe_window_s", "modal_nodes"))
    nodes: dict[str, tuple[int, ...]] = {}
    if t.has("modal_nodes"):
        mt = t.table("modal_nodes")
        for app, ids in mt.data.items():
            if (
                not isinstance(ids, list)
                or not ids
                or any(isinstance(i, bool) or not isinstance(i, int) for i in ids)
            ):
                raise mt.error(
                    f"{mt.name(app)} must be a non-empty array of node ids, got {show(ids)}"
                )
            nodes[app] = tuple(int(i) for i in ids)
    return MetricSettings(
        settle_band=t.number("settle_band_deg", positive=True) * DEG
        if t.has("settle_band_deg")
        else None,
        window_start=t.number("window_start_s", nonnegative=True)
        if t.has("window_start_s")
        else None,
        rpe_window=w,
        modal_nodes=nodes,
    )


def _checks(t: Table | None) -> Checks:
    if t is None:
        return Checks()
    keys = {
        "max_settling_time_s": 1.0,
        "max_overshoot_percent": 0.01,
        "max_ape_deg": DEG,
        "max_rpe_deg": DEG,
        "max_boresight_ape_deg": DEG,
        "max_boresight_rpe_deg": DEG,
    }
    t.check_keys((*keys, "allow_torque_saturation", "allow_momentum_saturation"))
    vals = {k: (t.number(k, positive=True) * s if t.has(k) else None) for k, s in keys.items()}
    return Checks(
        max_settling_time=vals["max_settling_time_s"],
        max_overshoot=vals["max_overshoot_percent"],
        max_ape=vals["max_ape_deg"],
        max_rpe=vals["max_rpe_deg"],
        max_boresight_ape=vals["max_boresight_ape_deg"],
        max_boresight_rpe=vals["max_boresight_rpe_deg"],
        allow_torque_saturation=_boolean(t, "allow_torque_saturation", True),
        allow_momentum_saturation=_boolean(t, "allow_momentum_saturation", True),
    )
