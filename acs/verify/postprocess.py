"""From the sampled run to a :class:`~acs.verify.result.SimulationResult`: columns, pointing
of the appendage nodes (elastic rotation included), modal deflections, metrics, events and
checks (vectorised; nothing here runs inside the loop except :func:`measurement_vector`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from acs.hardware.actuators import ActuatorSet
from acs.memo import Memo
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
from acs.verify.dynamics import ClosedLoopDynamics
from acs.verify.metrics import compute_metrics
from acs.verify.reference import SlewReference
from acs.verify.result import CheckResult, Event, SimulationResult
from acs.verify.scenario import Scenario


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


#: rows per call of :func:`rowwise`
BLOCK = 500
#: ``f.map(BLOCK)`` compiled, per casadi function object (:mod:`acs.memo`)
_BLOCKS: Memo[ca.Function] = Memo("verify.rowwise_blocks", maxsize=16)


def rowwise(f: ca.Function, *args: FloatArray) -> FloatArray:
    """``f`` (first output, a column) at every row of ``args`` (each ``(n, size)``).

    ``f`` mapped over :data:`BLOCK` rows is compiled to C once (:mod:`acs.sim.compile`, cached
    on disk; in casadi's virtual machine without a compiler) and called per block, the last
    block padded: evaluating the plant's momentum at every sample costs milliseconds."""

    def make() -> ca.Function:
        from acs.sim.compile import compile_function

        return compile_function(f.map(BLOCK), opt="-O2")[0]

    fm = _BLOCKS.get(BLOCK, make, owner=f)
    n = args[0].shape[0]
    n_pad = -(-n // BLOCK) * BLOCK
    ins = []
    for a in args:
        a_pad = np.zeros((n_pad, a.shape[1]))
        a_pad[:n] = a
        if n_pad > n and n:
            a_pad[n:] = a[-1]
        ins.append(a_pad)
    out = np.zeros((n_pad, f.size1_out(0)))
    buf, ev = fm.buffer()
    for j in range(0, n_pad, BLOCK):
        for i, a in enumerate(ins):
            buf.set_arg(i, memoryview(a[j : j + BLOCK]))
        buf.set_res(0, memoryview(out[j : j + BLOCK]))
        ev()
    return out[:n]


@dataclass(frozen=True, kw_only=True)
class RunRecord:
    """What the loop recorded at every sample (module :mod:`acs.verify.simulator`)."""

    t: FloatArray
    dt: float
    X: FloatArray  # augmented states
    Y: FloatArray  # measurement vectors
    W_eff: FloatArray  # inputs in effect just after t_k (disturbance at t_k)
    W_new: FloatArray  # inputs computed at t_k (applied after the delay)
    T_dem: FloatArray
    H_cmd: FloatArray
    tsat: FloatArray
    msat: FloatArray
    gyro_bias: FloatArray
    q_ref: FloatArray
    omega_ref: FloatArray
    meas_names: tuple[str, ...]
    phi_cmd: FloatArray
    drive_names: tuple[str, ...]
    manoeuvre: tuple[float, FloatArray | None, float]


def loop_record(sched, sens, meas_names: tuple[str, ...], **arrays: FloatArray) -> RunRecord:  # noqa: ANN001
    """The :class:`RunRecord` of a sample loop: its arrays (``X, Y, W_eff, W_new, T_dem,
    H_cmd, tsat, msat``) with what the schedule and the sensors already know."""
    t = sched.t
    n = t.size - 1
    return RunRecord(
        t=t,
        dt=float(t[1] - t[0]) if n else 0.0,
        gyro_bias=sens.gyro_biases(n + 1),
        q_ref=sched.ref.q,
        omega_ref=sched.ref.omega,
        meas_names=meas_names,
        phi_cmd=sched.phi_cmd,
        drive_names=sched.drive_names,
        manoeuvre=(0.0, None, 0.0),
        **arrays,
    )


#: failure messages of the sample loops (per-sample and fused: the same words)
NONFINITE = "the plant state became non-finite (integrator failure)"


def rate_message(limit: float) -> str:
    return f"body rate exceeds the rate limit {limit:g} rad/s (unstable loop or integrator failure)"


def command_message(torque: object, hinge: object | None = None, nh: int = 0) -> str:
    if hinge is None:
        return f"controller returned an invalid torque command {torque!r} (need 3 finite values)"
    return f"controller returned an invalid hinge torque command {hinge!r} (need {nh})"


def final_target_error(scenario: Scenario, q_ref: FloatArray, q: FloatArray) -> FloatArray:
    """Error to the final target, ``rotvec(q_f^-1 (x) q)`` (n, 3) rad (target axes): ``q_f``
    is a slew's target attitude; a hold's (or LVLH pointing's) target is its reference
    ``q_ref`` (n, 4) itself (:mod:`acs.verify.metrics`)."""
    ref = scenario.reference
    q_f = ref.q_target if isinstance(ref, SlewReference) else q_ref
    return to_rotvec(qmul(qconj(q_f), q))


def _hinge_quat(axis: FloatArray, phi: FloatArray) -> FloatArray:
    return from_rotvec(phi[:, None] * axis[None, :])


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
    PL, AL = plant.layout, cl.layout
    t, X = rec.t, rec.X
    n = t.size
    cols: list[tuple[str, str, FloatArray]] = [("t", "s", t)]

    def add(names: list[str] | tuple[str, ...], unit: str, data: FloatArray) -> None:
        data = np.asarray(data).reshape(n, -1)
        for i, nm in enumerate(names):
            cols.append((nm, unit, data[:, i]))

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

    # Plant inputs in effect at the samples (drive torques, net wheel torques).
    WP = rowwise(cl.f_input, X, rec.W_eff)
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
        add([f"{h}_phi"], "rad", phi)
        add([f"{h}_phi_dot"], "rad/s", X[:, PL.u.start + 3 + i])
        add([f"{h}_phi_cmd"], "rad", phi_nom[:, i])
        add([f"{h}_M_e"], "N m", M_e)
        drive = actuators.drive(h)
        if drive is not None:
            drive_torque[h] = M_e
            tracking[h] = phi - phi_nom[:, i]
            drive_sat = np.maximum(drive_sat, np.abs(M_e) >= drive.torque_limit * (1 - 1e-12))
        lim = hinge_apps[i].phi_limits
        if lim is not None:
            out = (phi < lim[0]) | (phi > lim[1])
            if np.any(out):
                k = int(np.argmax(out))
                events.append(
                    Event(
                        t=float(t[k]),
                        kind="hinge_stop",
                        message=(
                            f"hinge {h!r} beyond its angle limits "
                            f"{np.rad2deg(lim).tolist()} deg at t = {t[k]:.4g} s "
                            f"(phi = {np.rad2deg(phi[k]):.4g} deg); the plant has no "
                            "mechanical stop, results past this point are not physical"
                        ),
                    )
                )

    # Modal coordinates, deflections, pointing nodes.
    node_err: dict[str, FloatArray] = {}
    deflection: dict[str, tuple[float, int]] = {}
    ih = 0
    for k, part in enumerate(plant.parts):
        app = part.spec
        sl = PL.modal_slice(k)
        qm = X[:, PL.s.start + sl.start : PL.s.start + sl.stop]
        qd = X[:, PL.u.start + 3 + sl.start : PL.u.start + 3 + sl.stop]
        nm = [f"{app.name}_q{j + 1}" for j in range(sl.stop - sl.start)]
        add(nm, "kg^0.5 m", qm)
        add([f"{s}_dot" for s in nm], "kg^0.5 m/s", qd)
        modes = app.modes
        q_app = from_dcm(app.C_b0)
        if app.hinged:
            q_act = qmul(_hinge_quat(app.axis, X[:, PL.s.start + ih]), q_app)
            q_nom = qmul(_hinge_quat(app.axis, phi_nom[:, ih]), q_app)
            ih += 1
        else:
            q_act = q_nom = np.broadcast_to(q_app, (n, 4))
        if isinstance(modes, NodalModes) and qm.shape[1]:
            sel_ids = scenario.metrics.modal_nodes.get(app.name)
            idx = (
                np.arange(modes.node_ids.size)
                if sel_ids is None
                else np.array([int(np.flatnonzero(modes.node_ids == i)[0]) for i in sel_ids])
            )
            u = np.einsum("iak,tk->tia", modes.phi_t[idx][:, :, part.keep], qm, optimize=True)
            mag = np.linalg.norm(u, axis=2)
            j = int(np.argmax(np.max(mag, axis=0)))
            deflection[app.name] = (float(np.max(mag)), int(modes.node_ids[idx[j]]))
            for out_name, node in app.pointing_nodes.items():
                i = int(np.flatnonzero(modes.node_ids == node)[0])
                th_el = qm @ modes.phi_r[i][:, part.keep].T  # appendage axes
                q_node = qmul(qmul(q, q_act), from_rotvec(th_el))
                # error rotation, reference (bus) axes: q_IR^-1 q_IN q_BN_nom^-1
                e = to_rotvec(qmul(qmul(qconj(rec.q_ref), q_node), qconj(q_nom)))
                key = f"{app.name}_{out_name}"
                node_err[key] = e
                add([f"{key}_x", f"{key}_y", f"{key}_z"], "rad", e)
                add([f"{key}_error"], "rad", np.linalg.norm(e, axis=1))

    wheels = actuators.wheels
    wheel_tau = wheel_h = wheel_speed = None
    if wheels is not None:
        wheel_h = X[:, PL.wheels]
        wheel_speed = wheels.speed(wheel_h, omega)
        tau_cmd = rec.W_new[:, AL.tau]
        tau_net = WP[:, 9 + PL.nh :]
        nw = wheels.n
        add([f"wheel{i + 1}_h" for i in range(nw)], "N m s", wheel_h)
        add([f"wheel{i + 1}_speed" for i in range(nw)], "rad/s", wheel_speed)
        add([f"wheel{i + 1}_tau_cmd" for i in range(nw)], "N m", tau_cmd)
        add([f"wheel{i + 1}_tau" for i in range(nw)], "N m", tau_net)
        T_act = -tau_net @ wheels.axes.T
        wheel_tau = tau_cmd
    else:
        T_act = rec.W_eff[:, AL.T_bus]
    add(["T_cmd_x", "T_cmd_y", "T_cmd_z"], "N m", rec.T_dem)
    add(["T_act_x", "T_act_y", "T_act_z"], "N m", T_act)
    if PL.nh:
        add([f"{h}_M_e_cmd" for h in PL.hinge_names], "N m", rec.H_cmd)
    add(["Td_x", "Td_y", "Td_z"], "N m", rec.W_eff[:, AL.T_ext])
    add([f"meas_{s}" for s in rec.meas_names], "SI", rec.Y)
    add(["gyro_bias_x", "gyro_bias_y", "gyro_bias_z"], "rad/s", rec.gyro_bias)
    add(["torque_saturated"], "1", rec.tsat)
    add(["momentum_saturated"], "1", rec.msat)
    add(["drive_saturated"], "1", drive_sat)

    angle, axis, end = rec.manoeuvre
    ref = scenario.reference
    metrics = compute_metrics(
        t=t,
        dt=rec.dt,
        theta=theta,
        target_error=target_error,
        manoeuvre_angle=angle,
        manoeuvre_axis=axis,
        manoeuvre_start=ref.start if isinstance(ref, SlewReference) else 0.0,
        manoeuvre_end=end,
        settings=scenario.metrics,
        nodes=node_err,
        deflection=deflection,
        torque_demand=rec.T_dem,
        wheel_tau=wheel_tau,
        wheel_h=wheel_h,
        wheel_speed=wheel_speed,
        drive_torque=drive_torque,
        hinge_tracking=tracking,
        torque_saturated=rec.tsat,
        momentum_saturated=rec.msat,
        drive_saturated=drive_sat,
    )
    events += _saturation_events(metrics, wheels is not None)
    if metrics.settling_time is None and metrics.settle_band is not None:
        events.append(
            Event(
                t=float(t[-1]),
                kind="not_settled",
                message=(
                    f"the bus error to the final target is outside the settle band "
                    f"{np.rad2deg(metrics.settle_band):.3g} deg at the end of the run"
                ),
            )
        )
    checks = evaluate_checks(scenario, metrics)
    names = tuple(c[0] for c in cols)
    units = tuple(c[1] for c in cols)
    data = np.column_stack([c[2] for c in cols])
    warnings = tuple(scenario.warnings) + tuple(e.message for e in events if e.kind != "info")
    return SimulationResult(
        scenario=scenario.name,
        model=sc.name,
        controller=controller_name,
        names=names,
        units=units,
        data=data,
        metrics=metrics,
        checks=checks,
        events=tuple(events),
        warnings=warnings,
        info=info,
    )


def _saturation_events(m, has_wheels: bool) -> list[Event]:  # noqa: ANN001
    out = []
    if m.torque_saturation_first is not None:
        what = "wheel motor torque limit" if has_wheels else "torque limit"
        out.append(
            Event(
                t=m.torque_saturation_first,
                kind="torque_saturation",
                message=(
                    f"{what} reached at t = {m.torque_saturation_first:.4g} s; saturated for "
                    f"{m.torque_saturation_time:.4g} s in total"
                ),
            )
        )
    if m.momentum_saturation_first is not None:
        out.append(
            Event(
                t=m.momentum_saturation_first,
                kind="momentum_saturation",
                message=(
                    f"wheel momentum limit reached at t = {m.momentum_saturation_first:.4g} s "
                    f"(torque withheld for {m.momentum_saturation_time:.4g} s in total): the "
                    "wheels cannot absorb more momentum"
                ),
            )
        )
    if m.drive_saturation_time > 0:
        out.append(
            Event(
                t=0.0,
                kind="drive_saturation",
                message=(f"hinge drive torque limit active for {m.drive_saturation_time:.4g} s"),
            )
        )
    return out


def evaluate_checks(scenario: Scenario, m) -> tuple[CheckResult, ...]:  # noqa: ANN001
    c = scenario.checks
    out: list[CheckResult] = []

    def limit(
        name: str, value: float | None, lim: float | None, unit: str, scale: float = 1.0
    ) -> None:
        if lim is None:
            return
        ok = value is not None and value <= lim
        shown = "not reached" if value is None else f"{value * scale:.4g} {unit}"
        out.append(
            CheckResult(
                name=name,
                passed=bool(ok),
                value=value,
                limit=lim,
                message=(f"{name}: {shown} (limit {lim * scale:.4g} {unit})"),
            )
        )

    deg = 180.0 / np.pi
    limit("settling_time", m.settling_time, c.max_settling_time, "s")
    limit("overshoot", m.overshoot, c.max_overshoot, "%", 100.0)
    limit("ape", m.bus.ape, c.max_ape, "deg", deg)
    limit("rpe", m.bus.rpe, c.max_rpe, "deg", deg)
    for key, st in m.nodes.items():
        limit(f"{key}_ape", st.ape, c.max_boresight_ape, "deg", deg)
        limit(f"{key}_rpe", st.rpe, c.max_boresight_rpe, "deg", deg)
    if not c.allow_torque_saturation:
        ok = m.torque_saturation_time == 0.0
        out.append(
            CheckResult(
                name="torque_saturation",
                passed=ok,
                value=m.torque_saturation_time,
                limit=False,
                message=(f"torque saturation: {m.torque_saturation_time:.4g} s (none allowed)"),
            )
        )
    if not c.allow_momentum_saturation:
        ok = m.momentum_saturation_time == 0.0
        out.append(
            CheckResult(
                name="momentum_saturation",
                passed=ok,
                value=m.momentum_saturation_time,
                limit=False,
                message=(f"momentum saturation: {m.momentum_saturation_time:.4g} s (none allowed)"),
            )
        )
    return tuple(out)
