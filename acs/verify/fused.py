"""The fused sample loop for linear controllers: no Python work per sample.

For a :class:`~acs.hardware.controller.LinearController` (PD, PD + filters, LQG: anything with
a discrete ``StateSpace`` and the stock ``step``), everything the per-sample loop of
:mod:`acs.verify.simulator` does at a sample — star tracker (noise, output rate, latency by
nlerp in the attitude history), gyro, encoder, the measurement vector, ``u = C x_c + D y``,
``x_c+ = A x_c + B y``, wheel allocation and limits (or ideal torque), the zero-order-hold
input of every integrator step with the computational delay, the ETD interval, quaternion
normalisation and the drive command — is one casadi ``Function`` of the carried state
``(x, x_c, w_prev, q_held, attitude history)`` and the sample's pregenerated inputs
(reference, noise, disturbances, drive rates). :data:`CHUNK` samples are one call (an
unrolled loop: the ETD matrices enter by pointer, not copied per sample), compiled to C with
the interval when ``compile`` is set.

Between chunks, numpy checks what the per-sample loop checks at every sample, in the same
order: an invalid command, the relinearisation policy, a non-finite state, the rate limit.
A relinearisation at sample ``r`` inside a chunk discards the chunk from ``r`` on and
restarts there with the new linear part, so the trajectory is the per-sample one
(the same operations in C instead of numpy: equal to round-off, ~1e-15; tested).

Not fused (the per-sample loop runs): other controllers, encoder quantisation, the
``solve_ivp`` reference integrator, star-tracker latencies beyond :data:`MAX_HISTORY`
integrator steps.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca
import numpy as np

from acs.hardware.actuators import IdealTorque
from acs.hardware.controller import LinearController, command_names
from acs.hardware.sensors import SensorModel
from acs.keys import content_key
from acs.memo import Memo
from acs.model.attitude import FloatArray
from acs.sim.integrator import IntervalIntegrator
from acs.verify.failure import NONFINITE, command_message, rate_message
from acs.verify.record import RunRecord, loop_record
from acs.verify.schedule import LoopSetup, Schedule

#: samples per casadi call
CHUNK = 50
#: longest star-tracker latency handled, in integrator steps of attitude history
MAX_HISTORY = 64

#: the fused chunk functions, per plant object and configuration key (:mod:`acs.memo`)
_CHUNKS: Memo[ca.Function] = Memo("verify.fused_chunks", maxsize=16)


def fusable(controller: object, sens: SensorModel, integ: object, lat_idx: object) -> bool:
    """Whether :func:`fly_fused` can run this configuration: an interval (ETD) integrator,
    a :class:`~acs.hardware.controller.LinearController` with the stock ``step`` and
    ``step_vector``, no encoder quantisation, and star-tracker latencies within
    :data:`MAX_HISTORY` integrator steps."""
    if not isinstance(integ, IntervalIntegrator):
        return False
    if not isinstance(controller, LinearController):
        return False
    kind = type(controller)  # a subclass that steps differently (e.g. the C twin) is flown as is
    if (
        kind.step is not LinearController.step
        or kind.step_vector is not LinearController.step_vector
    ):
        return False
    enc = sens.suite.encoder
    if enc is not None and enc.resolution > 0.0:
        return False
    return lat_idx is None or _history_length(integ.n_steps, lat_idx) <= MAX_HISTORY


def _history_length(n_steps: int, lat_idx: tuple[np.ndarray, np.ndarray, FloatArray]) -> int:
    k = np.arange(lat_idx[0].size)
    return int(np.max(k * n_steps - lat_idx[0])) + 1


def _meas_vector(qr, wr, ar, qm, gm, phi_meas, phi_nom, h):  # noqa: ANN001, ANN202
    """:func:`acs.verify.postprocess.measurement_vector` in casadi (same operation order)."""
    rw, rx, ry, rz = (qr[i] for i in range(4))
    mw, mx, my, mz = (qm[i] for i in range(4))
    w = rw * mw + rx * mx + ry * my + rz * mz
    x = rw * mx - rx * mw - ry * mz + rz * my
    y = rw * my + rx * mz - ry * mw - rz * mx
    z = rw * mz - rx * my + ry * mx - rz * mw
    neg = w < 0.0
    w, x, y, z = (ca.if_else(neg, -v, v) for v in (w, x, y, z))
    s = ca.sqrt(x * x + y * y + z * z)
    k = ca.if_else(s > 1e-12, 2.0 * ca.atan2(s, w) / s, 2.0 / w)
    c00, c01, c02 = w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)
    c10, c11, c12 = 2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)
    c20, c21, c22 = 2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z
    ox, oy, oz = wr[0], wr[1], wr[2]
    ax, ay, az = ar[0], ar[1], ar[2]
    bx = c00 * ox + c10 * oy + c20 * oz
    by = c01 * ox + c11 * oy + c21 * oz
    bz = c02 * ox + c12 * oy + c22 * oz
    parts = [
        k * x, k * y, k * z, gm[0] - bx, gm[1] - by, gm[2] - bz, bx, by, bz,
        c00 * ax + c10 * ay + c20 * az,
        c01 * ax + c11 * ay + c21 * az,
        c02 * ax + c12 * ay + c22 * az,
    ]  # fmt: skip
    return ca.vertcat(*parts, phi_meas - phi_nom, h)


def _qmul(a, b):  # noqa: ANN001, ANN202
    aw, ax, ay, az = (a[i] for i in range(4))
    bw, bx, by, bz = (b[i] for i in range(4))
    return ca.vertcat(
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


class _Layout:
    """Offsets of the carried state, the per-sample input and the per-sample output."""

    def __init__(self, **sizes: int) -> None:
        self.sizes = sizes
        self.off: dict[str, slice] = {}
        i = 0
        for k, n in sizes.items():
            self.off[k] = slice(i, i + n)
            i += n
        self.n = i

    def split(self, v):  # noqa: ANN001, ANN201
        return {k: v[s] for k, s in self.off.items()}


@dataclass(frozen=True, kw_only=True)
class _Tables:
    """The controller's matrices widened to the whole measurement vector and the command
    (``mats = [A, B on y, C, D on y, torque rows, hinge rows]``), and what the fused loop
    needs to hand its final state back."""

    A: FloatArray
    B: FloatArray
    in_idx: np.ndarray
    mats: list[FloatArray]


def _tables(controller: LinearController, nm: int, nh: int) -> _Tables:
    mats, bind = controller.matrices, controller.binding
    A, B, C, D = (np.array(m) for m in (mats.A, mats.B, mats.C, mats.D))  # own, writable
    nc = A.shape[0]
    in_idx = bind.inputs
    Bf = np.zeros((nc, nm))
    Bf[:, in_idx] = B
    Tt, Th = np.zeros((3, C.shape[0])), np.zeros((nh, C.shape[0]))
    for i, j in bind.torque_rows:
        Tt[j, i] = 1.0
    for i, j in bind.hinge_rows:
        Th[j, i] = 1.0
    Df = np.zeros((C.shape[0], nm))
    Df[:, in_idx] = D
    return _Tables(A=A, B=B, in_idx=in_idx, mats=[A, Bf, C, Df, Tt, Th])


@dataclass(frozen=True, kw_only=True)
class _Fused:
    """The layouts of the carried state ``S``, the per-sample input ``P`` and output ``O``,
    the history length ``R``, and the built functions (``front``: one sample, ``chunk``:
    :data:`CHUNK` samples)."""

    S: _Layout
    P: _Layout
    O: _Layout
    R: int
    n_prev: int
    front: ca.Function
    chunk: ca.Function


def _build(setup: LoopSetup, tab: _Tables) -> _Fused:
    """The fused functions of this configuration (built once per plant and key)."""
    plant, integ, sens, actuators = setup.plant, setup.integ, setup.sens, setup.actuators
    PL, AL = plant.layout, setup.cl.layout
    n_steps, nh, nd, nm = integ.n_steps, PL.nh, AL.nd, len(setup.meas_names)
    n_prev = sum(seg.n for seg in integ.segments if seg.which == 0)
    nc, ny = tab.A.shape[0], tab.mats[2].shape[0]
    R = 0 if setup.lat_idx is None else _history_length(n_steps, setup.lat_idx)
    S = _Layout(x=AL.nx, xc=nc, wp=AL.nw, qh=4, ring=4 * R)
    P = _Layout(
        qr=4, wr=3, ar=3, stq=4, stn=1, sf=3, gb=3, ga=3, enc=nh, dist=3 * n_steps,
        rate=nd * n_steps, pcn=nd, e0=R, e1=R, lw=1 if R else 0,
    )  # fmt: skip
    O = _Layout(s=S.n, y=nm, T=3, H=nh, sat=2, wn=AL.nw)
    st, gy = sens.suite.star_tracker, sens.suite.gyro
    enc = sens.suite.encoder
    key = (
        integ.function.name(),
        integ.compiled,
        content_key(actuators),  # exact parameters (repr rounds)
        (st is not None, gy is not None, enc is not None),
        (R, nc, ny, n_prev, CHUNK),
        tuple(setup.meas_names),
        tuple(AL.drive_hinges),
    )
    mats = tab.mats
    front = _front(PL, AL, S, P, actuators, st is not None, gy, enc is not None, plant, n_prev,
                   n_steps, [m.shape for m in mats], R)  # fmt: skip
    chunk = _CHUNKS.get(  # one build per plant object and configuration
        key,
        lambda: _chunk_function(key, front, integ, S, P, n_steps, mats, R),
        owner=plant,
    )
    return _Fused(S=S, P=P, O=O, R=R, n_prev=n_prev, front=front, chunk=chunk)


def fly_fused(
    x0: FloatArray,
    sched: Schedule,
    setup: LoopSetup,
    *,
    fail: Callable[..., Exception],
) -> RunRecord:
    """The sample loop of :func:`acs.verify.sample_loop.fly_per_sample`, fused (module
    docstring). ``fail(message, t=..., x=...)`` builds the simulator's failure exception."""
    controller = setup.controller
    assert isinstance(controller, LinearController) and isinstance(setup.integ, IntervalIntegrator)
    PL = setup.plant.layout
    controller.check_signals(setup.meas_names, command_names(PL.hinge_names))
    tab = _tables(controller, len(setup.meas_names), PL.nh)
    fz = _build(setup, tab)
    Pm = _sample_inputs(sched, setup, fz)
    consts = [np.asfortranarray(m, dtype=float) for m in tab.mats]
    S = fz.S
    s = np.zeros(S.n)
    s[S.off["x"]] = x0
    s[S.off["qh"]] = x0[0:4]
    if fz.R:
        s[S.off["ring"]] = np.tile(x0[0:4], fz.R)
    Out = _run_chunks(s, Pm, consts, fz, sched, setup, fail)
    return _record(Out, fz, tab, sched, setup)


def _sample_inputs(sched: Schedule, setup: LoopSetup, fz: _Fused) -> FloatArray:
    """Per-sample inputs, padded to whole chunks with the last sample."""
    P, sens, lat_idx = fz.P, setup.sens, setup.lat_idx
    t, ref = sched.t, sched.ref
    n, n_steps, nh = t.size - 1, setup.integ.n_steps, setup.plant.layout.nh
    st, gy, enc = sens.suite.star_tracker, sens.suite.gyro, sens.suite.encoder
    n_pad = ((n + 1 + CHUNK - 1) // CHUNK) * CHUNK
    Pm = np.zeros((n_pad, P.n))
    rows = slice(0, n + 1)
    Pm[rows, P.off["qr"]] = ref.q
    Pm[rows, P.off["wr"]] = ref.omega
    Pm[rows, P.off["ar"]] = ref.alpha
    tables = sens.tables()
    Pm[rows, P.off["stq"]] = tables["st_q"] if st is not None else [1.0, 0.0, 0.0, 0.0]
    Pm[rows, P.off["stn"].start] = (np.arange(n + 1) % sens.every) == 0
    if gy is not None:
        Pm[rows, P.off["sf"]] = 1.0 + gy.scale_factor  # an input: no rebuild per gyro
        Pm[rows, P.off["gb"]] = tables["bias"]
        Pm[rows, P.off["ga"]] = tables["arw"]
    if enc is not None and nh:
        Pm[rows, P.off["enc"]] = tables["enc"]
    Pm[:n, P.off["dist"]] = sched.dist_mid.reshape(n, -1)
    Pm[:n, P.off["rate"]] = sched.rate_mid.reshape(n, -1)
    Pm[:n, P.off["pcn"]] = sched.phi_cmd[1:]
    if fz.R:
        assert lat_idx is not None
        k = np.arange(n + 1)
        Pm[k, P.off["e0"].start + k * n_steps - lat_idx[0]] = 1.0
        Pm[k, P.off["e1"].start + k * n_steps - lat_idx[1]] = 1.0
        Pm[rows, P.off["lw"].start] = lat_idx[2]
    Pm[n + 1 :] = Pm[n]
    return Pm


class _Call:
    """The chunk function bound to fixed buffers (one casadi call per :meth:`__call__`)."""

    def __init__(self, fz: _Fused, integ: IntervalIntegrator, consts: list[FloatArray]) -> None:
        buf, self._ev = fz.chunk.buffer()
        self.s_in = np.zeros(fz.S.n)
        self.p_in = np.zeros((CHUNK, fz.P.n))
        self.s_out = np.zeros(fz.S.n)
        self.o_out = np.zeros((CHUNK, fz.O.n))
        buf.set_arg(0, memoryview(self.s_in))
        buf.set_arg(1, memoryview(self.p_in))
        for i, m in enumerate(integ._mats + consts):
            buf.set_arg(2 + i, memoryview(m.reshape(-1, order="F")))
        buf.set_res(0, memoryview(self.s_out))
        buf.set_res(1, memoryview(self.o_out))
        self._buf = buf  # keeps the bound buffers alive

    def __call__(self, s: FloatArray, p: FloatArray) -> None:
        self.s_in[:] = s
        self.p_in[:] = p
        self._ev()


def _run_chunks(s, Pm, consts, fz: _Fused, sched: Schedule, setup: LoopSetup, fail):  # noqa: ANN001, ANN202
    """Call the chunk function chunk by chunk to the end of the run; between chunks, numpy
    checks what the per-sample loop checks at every sample (an invalid command, the
    relinearisation policy, a non-finite state, the rate limit) and a relinearisation
    restarts the chunk there. Returns the per-sample outputs ``(n + 1, O.n)``."""
    integ, settings, progress = setup.integ, setup.settings, setup.progress
    PL, S, O = setup.plant.layout, fz.S, fz.O
    t = sched.t
    n, n_pad, nh = t.size - 1, Pm.shape[0], PL.nh
    call = _Call(fz, integ, consts)
    Out = np.zeros((n_pad, O.n))
    u0 = PL.u.start
    watch = np.concatenate([np.arange(PL.s.start, PL.s.start + nh), np.arange(u0, u0 + 3 + nh)])
    thresholds = np.concatenate(
        [np.full(nh, settings.relinearise_angle), np.full(3 + nh, settings.relinearise_rate)]
    )
    rl2 = settings.rate_limit**2
    xs_ = S.off["x"]
    k = 0
    relin = True
    next_tick = max(1, n // 100)
    while k <= n:
        if relin:
            w_last = np.array(fz.front(s, Pm[k], *consts)[1]).ravel()
            integ.relinearise(s[xs_], w_last)
            relin = False
        call(s, Pm[k : k + CHUNK] if k + CHUNK <= n_pad else _pad(Pm[k:], CHUNK))
        m = min(CHUNK, n + 1 - k)  # valid samples in this chunk: k .. k + m - 1
        blk = call.o_out[:m]
        X_all = call.o_out[:, O.off["s"]][:, xs_]
        X = X_all[:m]
        x_next = np.vstack([X_all[1:], call.s_out[xs_][None, :]])[:m]
        n_int = min(m, n - k)  # samples integrated (the last sample is not)
        bad_cmd = ~np.isfinite(blk[:, O.off["T"]]).all(axis=1) | ~np.isfinite(
            blk[:, O.off["H"]]
        ).all(axis=1)
        with np.errstate(over="ignore", invalid="ignore"):
            dev = (np.abs(X[:, watch] - integ.x_lin[watch]) > thresholds).any(axis=1)
            nonfin, rate = _failures(x_next, m, n_int, u0, rl2)
        dev[0] = False
        dev[n_int:] = False  # no relinearisation at the last sample
        first = {
            name: (int(np.argmax(v)) if v.any() else m)
            for name, v in (("cmd", bad_cmd), ("relin", dev), ("nonfin", nonfin), ("rate", rate))
        }
        j = min(first.values())
        if j < m:
            kj = k + j
            if first["cmd"] == j:
                T, H = blk[j, O.off["T"]], blk[j, O.off["H"]]
                bad_T = not np.isfinite(T).all()
                msg = command_message(T) if bad_T else command_message(T, H, nh)
                raise fail(msg, t=float(t[kj]), x=X[j])
            if first["relin"] == j:
                Out[k:kj] = blk[:j]
                s = blk[j, O.off["s"]].copy()
                k = kj
                relin = True
                continue
            if first["nonfin"] == j:
                raise fail(NONFINITE, t=float(t[kj]), x=X[j])
            raise fail(rate_message(settings.rate_limit), t=float(t[kj + 1]), x=x_next[j])
        Out[k : k + m] = blk
        s = call.s_out.copy()
        k += m
        if progress is not None and k >= next_tick and k < n:
            progress(k / n)
            next_tick = k + max(1, n // 100)
    if progress is not None:
        progress(1.0)
    return Out[: n + 1]


def _record(
    Out: FloatArray, fz: _Fused, tab: _Tables, sched: Schedule, setup: LoopSetup
) -> RunRecord:
    """The :class:`RunRecord` of the fused run; the controller gets its final state."""
    S, O, AL = fz.S, fz.O, setup.cl.layout
    n = sched.t.size - 1
    xs_ = S.off["x"]
    Xr = Out[:, O.off["s"]][:, xs_]
    Y = Out[:, O.off["y"]]
    W_new = Out[:, O.off["wn"]]
    W_eff = Out[:, O.off["s"]][:, S.off["wp"]] if fz.n_prev else W_new.copy()
    if fz.n_prev:
        W_eff = W_eff.copy()
    W_eff[:, AL.T_ext] = sched.dist_t
    W_eff[:n, AL.phi_c_rate] = sched.rate_mid[:, 0]
    xc_n = Out[n, O.off["s"]][S.off["xc"]]
    setup.controller.restore_state(tab.A @ xc_n + tab.B @ Y[n][tab.in_idx])
    sat = Out[:, O.off["sat"]]
    return loop_record(
        sched, setup.sens, setup.meas_names, X=Xr, Y=Y, W_eff=W_eff, W_new=W_new,
        T_dem=Out[:, O.off["T"]], H_cmd=Out[:, O.off["H"]], tsat=sat[:, 0].copy(),
        msat=sat[:, 1].copy(),
    )  # fmt: skip


def _failures(
    x_next: FloatArray, m: int, n_int: int, u0: int, rl2: float
) -> tuple[np.ndarray, np.ndarray]:
    """Per sample of a chunk: the integrated state is non-finite / beyond the rate limit."""
    nonfin = np.zeros(m, bool)
    nonfin[:n_int] = ~np.isfinite(x_next[:n_int]).all(axis=1)
    om = x_next[:n_int, u0 : u0 + 3]
    rate = np.zeros(m, bool)
    rate[:n_int] = (om**2).sum(axis=1) > rl2
    return nonfin, rate


def _pad(a: FloatArray, rows: int) -> FloatArray:
    return np.vstack([a, np.repeat(a[-1:], rows - a.shape[0], axis=0)])


def _front(PL, AL, S, P, actuators, has_st, gy, has_enc, plant, n_prev, n_steps, shapes, R):  # noqa: ANN001, ANN202, PLR0913
    """``(s, p, A, B, C, D, Tt, Th) -> (out_rest, w_last, W, xc+, q_held+)``: measurement,
    control and actuators of one sample (SX), and the step inputs of the interval."""
    nh, nd, nwh = PL.nh, AL.nd, PL.n_wheels
    s = ca.SX.sym("s", S.n)
    p = ca.SX.sym("p", P.n)
    mats = [ca.SX.sym(f"c{i}", *sh) for i, sh in enumerate(shapes)]
    A, B, C, D, Tt, Th = mats
    sv, pv = S.split(s), P.split(p)
    x = sv["x"]
    if R:
        ring = ca.reshape(sv["ring"], 4, R)
        q0 = ca.mtimes(ring, pv["e0"])
        q1 = ca.mtimes(ring, pv["e1"])
        lw = pv["lw"]
        q1 = ca.if_else(ca.dot(q0, q1) < 0.0, -q1, q1)
        q = (1.0 - lw) * q0 + lw * q1
        q_del = q / ca.sqrt(ca.dot(q, q))
    else:
        q_del = x[0:4]
    if has_st:
        q_meas = ca.if_else(pv["stn"], _qmul(q_del, pv["stq"]), sv["qh"])
    else:
        q_meas = q_del
    u0, s0 = PL.u.start, PL.s.start
    om = x[u0 : u0 + 3]
    w_meas = pv["sf"] * om + pv["gb"] + pv["ga"] if gy is not None else om
    phi = x[s0 : s0 + nh]
    phi_meas = phi + pv["enc"] if has_enc and nh else phi
    phi_nom = [ca.SX(a.phi_ref) for a in plant.sc.hinged]
    for j, i in enumerate(AL.drive_hinges):
        phi_nom[i] = x[AL.phi_c][j]
    phi_nom_v = ca.vertcat(*phi_nom) if nh else ca.SX(0, 1)
    wheels = actuators.wheels
    h_now = x[PL.wheels] if wheels is not None else ca.SX(0, 1)
    y = _meas_vector(pv["qr"], pv["wr"], pv["ar"], q_meas, w_meas, phi_meas, phi_nom_v, h_now)
    xc = sv["xc"]
    u = ca.mtimes(C, xc) + ca.mtimes(D, y)
    xc_next = ca.mtimes(A, xc) + ca.mtimes(B, y)
    torque = ca.mtimes(Tt, u)
    hinge = ca.mtimes(Th, u) if nh else ca.SX(0, 1)
    if wheels is not None:
        tau = ca.mtimes(ca.DM(-wheels._pinv), torque)
        if wheels.null_gain:
            tau = tau + ca.mtimes(
                ca.DM(wheels._null), wheels.null_gain * (ca.DM(wheels.bias_momentum) - h_now)
            )
        peak = ca.mmax(ca.fabs(tau))
        tsat = peak > wheels.torque_limit
        tau = ca.if_else(tsat, tau * (wheels.torque_limit / peak), tau)
        stop = ca.logic_and(ca.fabs(h_now) >= wheels.momentum_limit, tau * h_now > 0.0)
        tau = ca.if_else(stop, ca.SX.zeros(nwh), tau)
        msat = ca.mmax(stop)
        T_bus, tau_w = ca.SX.zeros(3), tau
    else:
        ideal = actuators.torque if isinstance(actuators.torque, IdealTorque) else IdealTorque()
        if ideal.torque_limit is None:
            T_bus, tsat = torque, ca.SX(0)
        else:
            lim = ideal.torque_limit
            T_bus = ca.fmin(ca.fmax(torque, -lim), lim)
            tsat = ca.mmax(T_bus != torque)
        msat, tau_w = ca.SX(0), ca.SX(0, 1)
    w_new = ca.vertcat(T_bus, hinge, ca.SX.zeros(6), tau_w, ca.SX.zeros(nd))
    w_prev = sv["wp"]
    dist = ca.reshape(pv["dist"], 3, n_steps)
    rate = ca.reshape(pv["rate"], nd, n_steps)
    cols = []
    for j in range(n_steps):
        base = w_prev if j < n_prev else w_new
        cols.append(
            ca.vertcat(base[0 : 3 + nh], dist[:, j], base[6 + nh : 9 + nh + nwh], rate[:, j])
        )
    W = ca.horzcat(*cols)
    rest = ca.vertcat(y, torque, hinge, tsat, msat, w_new)
    return ca.Function(
        "acs_fused_front",
        [s, p, *mats],
        [rest, W[:, -1], W, xc_next, q_meas, w_new],
    )


def _chunk_function(key, front, integ, S, P, n_steps, ctrl_mats, R):  # noqa: ANN001, ANN202
    """The casadi ``Function`` of :data:`CHUNK` samples, unrolled: per sample ``front``
    (sensors, controller, allocation), the ETD interval and the quaternion normalisation;
    inputs the carried state, the chunk's per-sample inputs, the ETD and controller
    matrices; outputs the final state and the per-sample records. Compiled to C when the
    integrator is."""
    nx = S.sizes["x"]
    interval = integ.interval_function(compiled_form=integ.compiled)
    s0 = ca.MX.sym("s0", S.n)
    Pc = ca.MX.sym("P", P.n, CHUNK)
    etd = [ca.MX.sym(f"etd{i}", integ.nx, integ.nx) for i in range(len(integ._mats))]
    cm = [ca.MX.sym(f"ctrl{i}", *m.shape) for i, m in enumerate(ctrl_mats)]
    nd = P.sizes["pcn"]
    s = s0
    outs = []
    pcn = P.off["pcn"]
    for i in range(CHUNK):
        p = Pc[:, i]
        rest, _, W, xc_next, q_held, w_new = front(s, p, *cm)
        X = interval(s[S.off["x"]], W, *etd)
        xn = X[:, -1]
        q = xn[0:4]
        qn = q / ca.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
        x_next = ca.vertcat(qn, xn[4 : nx - nd], p[pcn])
        parts = [x_next, xc_next, w_new, q_held]
        if R:
            ring = ca.reshape(s[S.off["ring"]], 4, R)
            hist = [X[0:4, j] for j in range(n_steps - 1, -1, -1)]
            parts.append(ca.vec(ca.horzcat(*hist, ring)[:, :R]))
        outs.append(ca.vertcat(s, rest))
        s = ca.vertcat(*parts)
    tag = hashlib.sha256(repr(key).encode()).hexdigest()[:12]
    fun = ca.Function(f"acs_fused_{tag}", [s0, Pc, *etd, *cm], [s, ca.horzcat(*outs)])
    if integ.compiled:
        from acs.sim.compile import compile_function, vector_opt

        fun, _ = compile_function(fun, opt=vector_opt())
    return fun
