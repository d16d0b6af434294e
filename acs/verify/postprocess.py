"""From the sampled run to a :class:`~acs.verify.result.SimulationResult`: the columns of the
result (attitude, hinges, modal coordinates and pointing nodes with the elastic rotation,
wheels and torques, the loop's records), then metrics, events and checks (vectorised;
nothing here runs inside the loop).

The pieces live by concept: the measurement vector in :mod:`acs.verify.measurement`, the
run record and the loops' failure messages in :mod:`acs.verify.record`, the compiled
per-sample evaluation in :mod:`acs.verify.rowwise`, metrics in :mod:`acs.verify.metrics`,
events and checks in :mod:`acs.verify.checks`; this module assembles them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from acs.hardware.actuators import ActuatorSet
from acs.model.attitude import (
    FloatArray,
    from_dcm,
    from_rotvec,
    qconj,
    qmul,
    rotate_inverse,
    to_rotvec,
)
from acs.model.nonlinear import NonlinearPlant
from acs.model.spec import NodalModes, Spacecraft
from acs.verify.checks import evaluate_checks, saturation_events, settling_events
from acs.verify.dynamics import ClosedLoopDynamics
from acs.verify.metrics import ActuationSignals, Manoeuvre, PointingSignals, compute_metrics
from acs.verify.record import RunRecord
from acs.verify.reference import SlewReference
from acs.verify.result import Event, SimulationResult
from acs.verify.rowwise import rowwise
from acs.verify.scenario import Scenario

__all__ = ["build_result", "final_target_error"]


def final_target_error(scenario: Scenario, q_ref: FloatArray, q: FloatArray) -> FloatArray:
    """Error to the final target, ``rotvec(q_f^-1 (x) q)`` (n, 3) rad (target axes): ``q_f``
    is a slew's target attitude; a hold's (or LVLH pointing's) target is its reference
    ``q_ref`` (n, 4) itself (:mod:`acs.verify.metrics`)."""
    ref = scenario.reference
    q_f = ref.q_target if isinstance(ref, SlewReference) else q_ref
    return to_rotvec(qmul(qconj(q_f), q))


def _hinge_quat(axis: FloatArray, phi: FloatArray) -> FloatArray:
    return from_rotvec(phi[:, None] * axis[None, :])


class _Columns:
    """The result's columns ``(name, unit, data)`` in the order they are added."""

    def __init__(self, t: FloatArray) -> None:
        self.n = t.size
        self.cols: list[tuple[str, str, FloatArray]] = [("t", "s", t)]

    def add(self, names: list[str] | tuple[str, ...], unit: str, data: FloatArray) -> None:
        data = np.asarray(data).reshape(self.n, -1)
        for i, nm in enumerate(names):
            self.cols.append((nm, unit, data[:, i]))


@dataclass(frozen=True, kw_only=True)
class _Attitude:
    q: FloatArray  # (n, 4) true attitude
    omega: FloatArray  # (n, 3) body rate
    theta: FloatArray  # (n, 3) tracking error
    target_error: FloatArray  # (n, 3) error to the final target


@dataclass(frozen=True, kw_only=True)
class _Hinges:
    phi_nom: FloatArray  # (n, nh) commanded (driven) or reference angles
    drive_sat: FloatArray  # (n,) 1 where a drive is at its torque limit
    drive_torque: dict[str, FloatArray] = field(default_factory=dict)
    tracking: dict[str, FloatArray] = field(default_factory=dict)
    events: tuple[Event, ...] = ()


@dataclass(frozen=True, kw_only=True)
class _Flexible:
    node_err: dict[str, FloatArray] = field(default_factory=dict)
    deflection: dict[str, tuple[float, int]] = field(default_factory=dict)


@dataclass(frozen=True, kw_only=True)
class _Wheels:
    tau: FloatArray | None = None
    h: FloatArray | None = None
    speed: FloatArray | None = None


def build_result(
    rec: RunRecord,
    *,
    sc: Spacecraft,
    plant: NonlinearPlant,
    cl: ClosedLoopDynamics,
    actuators: ActuatorSet,
    scenario: Scenario,
    controller_name: str,
    info: dict[str, object],
) -> SimulationResult:
    """The :class:`SimulationResult` of the recorded run ``rec``: its columns (attitude,
    hinges, modal coordinates, pointing nodes with the elastic rotation, wheels, torques),
    then its metrics, events and requirement checks."""
    cols = _Columns(rec.t)
    att = _attitude_columns(cols, rec, plant, scenario)
    # Plant inputs in effect at the samples (drive torques, net wheel torques).
    WP = rowwise(cl.f_input, rec.X, rec.W_eff)
    hinges = _hinge_columns(cols, rec, plant, actuators, WP)
    flex = _flexible_columns(cols, rec, plant, scenario, att.q, hinges.phi_nom)
    wheels = _wheel_columns(cols, rec, plant, cl, actuators, WP, att.omega)
    _record_columns(cols, rec, hinges.drive_sat)
    angle, axis, end = rec.manoeuvre
    ref = scenario.reference
    metrics = compute_metrics(
        PointingSignals(
            t=rec.t,
            dt=rec.dt,
            theta=att.theta,
            target_error=att.target_error,
            nodes=flex.node_err,
            deflection=flex.deflection,
        ),
        Manoeuvre(
            angle=angle,
            axis=axis,
            start=ref.start if isinstance(ref, SlewReference) else 0.0,
            end=end,
        ),
        ActuationSignals(
            torque_demand=rec.T_dem,
            wheel_tau=wheels.tau,
            wheel_h=wheels.h,
            wheel_speed=wheels.speed,
            drive_torque=hinges.drive_torque,
            hinge_tracking=hinges.tracking,
            torque_saturated=rec.tsat,
            momentum_saturated=rec.msat,
            drive_saturated=hinges.drive_sat,
        ),
        scenario.metrics,
    )
    events = (
        list(hinges.events)
        + saturation_events(metrics, actuators.wheels is not None)
        + settling_events(metrics, float(rec.t[-1]))
    )
    warnings = tuple(scenario.warnings) + tuple(e.message for e in events if e.kind != "info")
    return SimulationResult(
        scenario=scenario.name,
        model=sc.name,
        controller=controller_name,
        names=tuple(c[0] for c in cols.cols),
        units=tuple(c[1] for c in cols.cols),
        data=np.column_stack([c[2] for c in cols.cols]),
        metrics=metrics,
        checks=evaluate_checks(scenario, metrics),
        events=tuple(events),
        warnings=warnings,
        info=info,
    )


def _attitude_columns(
    cols: _Columns, rec: RunRecord, plant: NonlinearPlant, scenario: Scenario
) -> _Attitude:
    """Attitude and rate errors, quaternions, the total angular momentum."""
    PL, X, add = plant.layout, rec.X, cols.add
    q = X[:, PL.quat]
    omega = X[:, PL.u.start : PL.u.start + 3]
    q_err = qmul(qconj(rec.q_ref), q)
    theta = to_rotvec(q_err)
    add(["theta_x", "theta_y", "theta_z"], "rad", theta)
    add(["pointing_error"], "rad", np.linalg.norm(theta, axis=1))
    target_error = final_target_error(scenario, rec.q_ref, q)
    add(["target_error_x", "target_error_y", "target_error_z"], "rad", target_error)
    add(["target_error"], "rad", np.linalg.norm(target_error, axis=1))
    add(["omega_x", "omega_y", "omega_z"], "rad/s", omega)
    add(
        ["omega_err_x", "omega_err_y", "omega_err_z"],
        "rad/s",
        omega - rotate_inverse(q_err, rec.omega_ref),
    )
    add(["quat_w", "quat_x", "quat_y", "quat_z"], "1", q)
    add(["quat_ref_w", "quat_ref_x", "quat_ref_y", "quat_ref_z"], "1", rec.q_ref)
    # Total angular momentum (bus + appendages + wheels) about the system CoM, inertial axes.
    H = rowwise(plant.f_momentum, X[:, : PL.nx])
    add(["H_x", "H_y", "H_z"], "N m s", H)
    return _Attitude(q=q, omega=omega, theta=theta, target_error=target_error)


def _hinge_columns(
    cols: _Columns, rec: RunRecord, plant: NonlinearPlant, actuators: ActuatorSet, WP: FloatArray
) -> _Hinges:
    """Hinge angles, rates, commands and drive torques; drive saturation; hinge stops."""
    PL, X, t = plant.layout, rec.X, rec.t
    n = t.size
    hinge_apps = [p.spec for p in plant.parts if p.spec.hinged]
    phi_nom = np.zeros((n, PL.nh))
    drive_torque: dict[str, FloatArray] = {}
    tracking: dict[str, FloatArray] = {}
    drive_sat = np.zeros(n)
    events: list[Event] = []
    for i, h in enumerate(PL.hinge_names):
        phi = X[:, PL.s.start + i]
        if h in rec.drive_names:
            phi_nom[:, i] = rec.phi_cmd[:, rec.drive_names.index(h)]
        else:
            phi_nom[:, i] = hinge_apps[i].phi_ref
        M_e = WP[:, 3 + i]
        cols.add([f"{h}_phi"], "rad", phi)
        cols.add([f"{h}_phi_dot"], "rad/s", X[:, PL.u.start + 3 + i])
        cols.add([f"{h}_phi_cmd"], "rad", phi_nom[:, i])
        cols.add([f"{h}_M_e"], "N m", M_e)
        drive = actuators.drive(h)
        if drive is not None:
            drive_torque[h] = M_e
            tracking[h] = phi - phi_nom[:, i]
            drive_sat = np.maximum(drive_sat, np.abs(M_e) >= drive.torque_limit * (1 - 1e-12))
        lim = hinge_apps[i].phi_limits
        if lim is not None:
            out = (phi < lim[0]) | (phi > lim[1])
            if np.any(out):
                events.append(_hinge_stop(h, lim, t, phi, int(np.argmax(out))))
    return _Hinges(
        phi_nom=phi_nom,
        drive_torque=drive_torque,
        tracking=tracking,
        drive_sat=drive_sat,
        events=tuple(events),
    )


def _hinge_stop(h: str, lim: tuple[float, float], t: FloatArray, phi: FloatArray, k: int) -> Event:
    return Event(
        t=float(t[k]),
        kind="hinge_stop",
        message=(
            f"hinge {h!r} beyond its angle limits "
            f"{np.rad2deg(lim).tolist()} deg at t = {t[k]:.4g} s "
            f"(phi = {np.rad2deg(phi[k]):.4g} deg); the plant has no "
            "mechanical stop, results past this point are not physical"
        ),
    )


def _flexible_columns(
    cols: _Columns,
    rec: RunRecord,
    plant: NonlinearPlant,
    scenario: Scenario,
    q: FloatArray,
    phi_nom: FloatArray,
) -> _Flexible:
    """Modal coordinates and rates, peak deflections, pointing-node errors."""
    PL, X, add = plant.layout, rec.X, cols.add
    n = X.shape[0]
    flex = _Flexible()
    ih = 0
    for k, part in enumerate(plant.parts):
        app = part.spec
        sl = PL.modal_slice(k)
        qm = X[:, PL.s.start + sl.start : PL.s.start + sl.stop]
        qd = X[:, PL.u.start + 3 + sl.start : PL.u.start + 3 + sl.stop]
        nm = [f"{app.name}_q{j + 1}" for j in range(sl.stop - sl.start)]
        add(nm, "kg^0.5 m", qm)
        add([f"{s}_dot" for s in nm], "kg^0.5 m/s", qd)
        q_app = from_dcm(app.C_b0)
        if app.hinged:
            q_act = qmul(_hinge_quat(app.axis, X[:, PL.s.start + ih]), q_app)
            q_nom = qmul(_hinge_quat(app.axis, phi_nom[:, ih]), q_app)
            ih += 1
        else:
            q_act = q_nom = np.broadcast_to(q_app, (n, 4))
        if isinstance(app.modes, NodalModes) and qm.shape[1]:
            _nodes(cols, flex, rec, part, scenario, qm, q, q_act, q_nom)
    return flex


def _nodes(cols, flex, rec, part, scenario, qm, q, q_act, q_nom) -> None:  # noqa: ANN001
    """Peak deflection over the selected nodes and the pointing nodes' errors of one
    appendage with nodal modes (``q_act``/``q_nom``: its actual / nominal mounting)."""
    app = part.spec
    modes = app.modes
    sel_ids = scenario.metrics.modal_nodes.get(app.name)
    idx = (
        np.arange(modes.node_ids.size)
        if sel_ids is None
        else np.array([int(np.flatnonzero(modes.node_ids == i)[0]) for i in sel_ids])
    )
    u = np.einsum("iak,tk->tia", modes.phi_t[idx][:, :, part.keep], qm, optimize=True)
    mag = np.linalg.norm(u, axis=2)
    j = int(np.argmax(np.max(mag, axis=0)))
    flex.deflection[app.name] = (float(np.max(mag)), int(modes.node_ids[idx[j]]))
    for out_name, node in app.pointing_nodes.items():
        i = int(np.flatnonzero(modes.node_ids == node)[0])
        th_el = qm @ modes.phi_r[i][:, part.keep].T  # appendage axes
        q_node = qmul(qmul(q, q_act), from_rotvec(th_el))
        # error rotation, reference (bus) axes: q_IR^-1 q_IN q_BN_nom^-1
        e = to_rotvec(qmul(qmul(qconj(rec.q_ref), q_node), qconj(q_nom)))
        key = f"{app.name}_{out_name}"
        flex.node_err[key] = e
        cols.add([f"{key}_x", f"{key}_y", f"{key}_z"], "rad", e)
        cols.add([f"{key}_error"], "rad", np.linalg.norm(e, axis=1))


def _wheel_columns(
    cols: _Columns,
    rec: RunRecord,
    plant: NonlinearPlant,
    cl: ClosedLoopDynamics,
    actuators: ActuatorSet,
    WP: FloatArray,
    omega: FloatArray,
) -> _Wheels:
    """Wheel momentum, speed and torques; body torque demanded, delivered and disturbing."""
    PL, AL, add = plant.layout, cl.layout, cols.add
    wheels = actuators.wheels
    out = _Wheels()
    if wheels is not None:
        wheel_h = rec.X[:, PL.wheels]
        wheel_speed = wheels.speed(wheel_h, omega)
        tau_cmd = rec.W_new[:, AL.tau]
        tau_net = WP[:, 9 + PL.nh :]
        nw = wheels.n
        add([f"wheel{i + 1}_h" for i in range(nw)], "N m s", wheel_h)
        add([f"wheel{i + 1}_speed" for i in range(nw)], "rad/s", wheel_speed)
        add([f"wheel{i + 1}_tau_cmd" for i in range(nw)], "N m", tau_cmd)
        add([f"wheel{i + 1}_tau" for i in range(nw)], "N m", tau_net)
        T_act = -tau_net @ wheels.axes.T
        out = _Wheels(tau=tau_cmd, h=wheel_h, speed=wheel_speed)
    else:
        T_act = rec.W_eff[:, AL.T_bus]
    add(["T_cmd_x", "T_cmd_y", "T_cmd_z"], "N m", rec.T_dem)
    add(["T_act_x", "T_act_y", "T_act_z"], "N m", T_act)
    if PL.nh:
        add([f"{h}_M_e_cmd" for h in PL.hinge_names], "N m", rec.H_cmd)
    add(["Td_x", "Td_y", "Td_z"], "N m", rec.W_eff[:, AL.T_ext])
    return out


def _record_columns(cols: _Columns, rec: RunRecord, drive_sat: FloatArray) -> None:
    """What the controller measured, the gyro bias, the saturation flags."""
    cols.add([f"meas_{s}" for s in rec.meas_names], "SI", rec.Y)
    cols.add(["gyro_bias_x", "gyro_bias_y", "gyro_bias_z"], "rad/s", rec.gyro_bias)
    cols.add(["torque_saturated"], "1", rec.tsat)
    cols.add(["momentum_saturated"], "1", rec.msat)
    cols.add(["drive_saturated"], "1", drive_sat)
