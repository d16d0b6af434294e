"""A plant and a controller connected by named signals, and the loops broken in it.

Conventions
-----------
* The plant ``P`` maps actuator commands ``u`` (e.g. ``T_x, T_y, T_z``) to sensor outputs
  ``y`` (e.g. ``theta_x, theta_y, theta_z``); the controller ``K`` maps ``y`` to ``u``. Signals
  are matched by name (python-control labels); the controller's outputs must be plant inputs
  and its inputs plant outputs, unless ``actuators=``/``sensors=`` say which, in order.
* ``Feedback.NEGATIVE`` (the default, python-control's ``feedback`` convention): the loop
  closes as ``u = -K y``. ``Feedback.POSITIVE``: ``u = +K y`` (the sign is inside ``K``).
* Loop transfer functions are always returned in the negative-feedback convention, i.e. the
  closed loop is ``(I + L)^-1``: at the plant input ``L_i = K P``, at the plant output
  ``L_o = P K`` (with a ``-`` for ``Feedback.POSITIVE``).
* A pure actuation delay ``delay`` (s) sits at the plant input, and each sensor may report
  its output late by its own latency (``sensor_delays``, s, by sensor name). Both are exact in
  every frequency response (``exp(-s tau)``, or ``z^-m`` for a discrete plant) and, for
  continuous-time loops, replaced by a Pade approximant of order ``pade_order`` only to
  compute closed-loop poles.
* Sampled loops: when the controller is discrete and the plant continuous, the plant is
  sampled with a zero-order hold at the controller period together with both delays, of any
  length, fractional samples included (:mod:`acs.analysis.sampling`: exact at the sampling
  instants). The continuous plant is kept (:attr:`FeedbackLoop.continuous`): its poles are the
  physical modes, which :meth:`FeedbackLoop.modes` reports with their folded frequencies.

Loop-at-a-time: the SISO loop seen when channel ``i`` alone is broken and the others stay
closed is ``l_i = L_ii - L_ir (I + L_rr)^-1 L_ri`` (``r``: the other channels).
"""

from __future__ import annotations

import enum
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import control as ct
import numpy as np

from acs.analysis.freqresp import (
    ComplexArray,
    FloatArray,
    ModalResponse,
    PlantMode,
    select_channels,
)
from acs.analysis.results import Result
from acs.analysis.sampling import folded_frequency, pole_image, sample_with_delays
from acs.errors import AcsInputError


class Feedback(enum.Enum):
    NEGATIVE = "negative"  #: u = -K y
    POSITIVE = "positive"  #: u = +K y


class LoopPoint(enum.Enum):
    INPUT = "input"  #: broken at the plant input (actuator side): L = K P
    OUTPUT = "output"  #: broken at the plant output (sensor side): L = P K


@dataclass(frozen=True, kw_only=True)
class Stability(Result):
    """Closed-loop stability from the closed-loop poles.

    Attributes
    ----------
    stable : every pole strictly inside the stability region (by ``tol``).
    discrete : poles are ``z``-plane (stability: ``|z| < 1``) rather than ``s``-plane.
    abscissa : max real part (continuous, 1/s) or spectral radius (discrete).
    unstable_poles : poles on or outside the boundary, each ``[re, im]`` in the export.
    poles : all closed-loop poles.
    tol : the margin used: ``Re s < -tol`` or ``|z| < 1 - tol``.
    delay_model : how a continuous delay entered the poles (``"pade<n>"``, ``"exact"``, ``"none"``).
    """

    stable: bool
    discrete: bool
    abscissa: float
    unstable_poles: tuple[complex, ...]
    poles: tuple[complex, ...]
    tol: float
    delay_model: str


def _loop_signals(
    plant: ct.StateSpace,
    controller: ct.StateSpace,
    actuators: tuple[str, ...] | None,
    sensors: tuple[str, ...] | None,
    name: str,
) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The loop's actuator and sensor names, checked against both systems' signals."""
    if not isinstance(plant, ct.StateSpace) or not isinstance(controller, ct.StateSpace):
        raise AcsInputError(
            "plant and controller must be control.StateSpace objects, got "
            f"{type(plant).__name__} and {type(controller).__name__}"
        )
    actuators = tuple(actuators or controller.output_labels)
    sensors = tuple(sensors or controller.input_labels)
    if len(actuators) != controller.noutputs or len(sensors) != controller.ninputs:
        raise AcsInputError(
            f"controller {controller.name!r} has {controller.ninputs} inputs and "
            f"{controller.noutputs} outputs, got sensors {list(sensors)} and actuators "
            f"{list(actuators)}"
        )
    for kind, names, have in (
        ("input", actuators, plant.input_labels),
        ("output", sensors, plant.output_labels),
    ):
        missing = [n for n in names if n not in have]
        if missing:
            raise AcsInputError(
                f"loop {name!r}: plant {plant.name!r} has no {kind} {missing[0]!r} "
                f"(controller {controller.name!r} uses {list(names)}); plant {kind}s: "
                f"{list(have)}"
            )
    return actuators, sensors


def _checked_delays(
    name: str,
    delay: float,
    sensor_delays: Mapping[str, float] | None,
    sensors: tuple[str, ...],
    pade_order: int,
) -> dict[str, float]:
    """The per-sensor latencies, after checking them, the loop delay and the Pade order."""
    if not np.isfinite(delay) or delay < 0.0:
        raise AcsInputError(f"loop {name!r}: delay must be >= 0 s, got {delay}")
    lat = dict(sensor_delays or {})
    for k, v in lat.items():
        if k not in sensors:
            raise AcsInputError(
                f"loop {name!r}: sensor delay for {k!r}, which is not a loop sensor; "
                f"sensors: {list(sensors)}"
            )
        if not np.isfinite(float(v)) or float(v) < 0.0:
            raise AcsInputError(f"loop {name!r}: sensor delay of {k!r} must be >= 0 s, got {v}")
    if int(pade_order) < 1:
        raise AcsInputError(f"loop {name!r}: pade_order must be >= 1, got {pade_order}")
    return lat


def _check_timebases(name: str, dt_p: float, dt_k: float) -> None:
    """A discrete plant needs a discrete controller of the same period."""
    if dt_p and not dt_k:
        raise AcsInputError(
            f"loop {name!r}: discrete plant (dt = {dt_p} s) with a continuous controller; "
            "discretise the controller first"
        )
    if dt_p and dt_k and abs(dt_p - dt_k) > 1e-12 * dt_k:
        raise AcsInputError(
            f"loop {name!r}: plant period {dt_p} s differs from controller period {dt_k} s"
        )


def _sampled_with_delays(
    P: ct.StateSpace, dt: float, delay: float, sensor_delays: tuple[float, ...]
) -> ct.StateSpace:
    """The ZOH image of the continuous ``P`` at period ``dt``, delays as extra states."""
    actuators, sensors = tuple(P.input_labels), tuple(P.output_labels)
    A, B, C, D = _matrices(P)
    Ad, Bd, Cd, Dd, names = sample_with_delays(
        A,
        B,
        C,
        D,
        dt,
        input_delay=delay,
        output_delays=sensor_delays,
        input_names=actuators,
        output_names=sensors,
        state_names=P.state_labels if P.nstates else (),
    )
    return ct.ss(
        Ad,
        Bd,
        Cd,
        Dd,
        dt,
        inputs=list(actuators),
        outputs=list(sensors),
        states=list(names) if names else None,
        name=f"{P.name}_sampled",
    )


def _timebase(sys: ct.StateSpace) -> float:
    if sys.dt is True:
        raise AcsInputError(f"system {sys.name!r} is discrete with an unspecified sample period")
    return 0.0 if sys.dt in (None, 0) else float(sys.dt)


def _matrices(sys: ct.StateSpace) -> tuple[np.ndarray, ...]:
    n = sys.nstates
    A = np.asarray(sys.A, float).reshape(n, n)
    B = np.asarray(sys.B, float).reshape(n, sys.ninputs)
    C = np.asarray(sys.C, float).reshape(sys.noutputs, n)
    D = np.asarray(sys.D, float).reshape(sys.noutputs, sys.ninputs)
    return A, B, C, D


def _delay_block(n_ch: int, delay: float, dt: float, pade_order: int) -> ct.StateSpace | None:
    """Per-channel delay as a state-space block (``z^-m`` exact, or a Pade approximant)."""
    if delay == 0.0:
        return None
    if dt:
        m = int(round(delay / dt))
        A = np.zeros((m, m))
        A[1:, :-1] = np.eye(m - 1)
        B = np.zeros((m, 1))
        B[0, 0] = 1.0
        C = np.zeros((1, m))
        C[0, -1] = 1.0
        one = ct.ss(A, B, C, 0.0, dt)
    else:
        num, den = ct.pade(delay, pade_order)
        one = ct.ss(ct.tf(num, den))
    return ct.append(*([one] * n_ch)) if n_ch > 1 else one


class FeedbackLoop:
    """Plant and controller in feedback, with fast loop frequency responses.

    Parameters
    ----------
    plant : ``StateSpace`` (continuous or discrete) with named signals.
    controller : ``StateSpace`` from sensor names to actuator names.
    actuators, sensors : the plant input/output names of the loop, in the controller's output/
        input order (default: the controller's own signal names).
    feedback : :class:`Feedback` sign convention of ``controller``.
    delay : pure delay at the plant input, s (>= 0; any length when a continuous plant is
        sampled here, a whole number of periods for a discrete plant).
    sensor_delays : latency of each named sensor, s (same rules; unnamed sensors: none).
    mode_shares : ``(omega rad/s, e_K, e_D)`` of physical modes whose frequency dispersion
        moves only a share of their stiffness/damping (see :class:`PlantMode`); a mode takes
        the shares listed at its natural frequency (to 1e-6 relative), else ``(1, 1)``.
    pade_order : order of the Pade approximant used for closed-loop poles (continuous delay).
    name : label of the loop in results.
    """

    def __init__(
        self,
        plant: ct.StateSpace,
        controller: ct.StateSpace,
        *,
        actuators: tuple[str, ...] | None = None,
        sensors: tuple[str, ...] | None = None,
        feedback: Feedback = Feedback.NEGATIVE,
        delay: float = 0.0,
        sensor_delays: Mapping[str, float] | None = None,
        mode_shares: Sequence[tuple[float, float, float]] = (),
        pade_order: int = 8,
        name: str = "loop",
    ) -> None:
        actuators, sensors = _loop_signals(plant, controller, actuators, sensors, name)
        delay = float(delay)
        lat = _checked_delays(name, delay, sensor_delays, sensors, pade_order)
        dt_p, dt_k = _timebase(plant), _timebase(controller)
        _check_timebases(name, dt_p, dt_k)
        P = select_channels(plant, actuators, sensors)
        self.sampling = "none"
        self.continuous: ct.StateSpace | None = None if dt_p else P
        self.dt = dt_k or dt_p
        self.sensor_delays = tuple(float(lat.get(n, 0.0)) for n in sensors)
        self.mode_shares = tuple((float(w), float(a), float(b)) for w, a, b in mode_shares)
        self.delay = delay
        if dt_p:
            for what, d in (("delay", delay), *(("sensor delay", x) for x in self.sensor_delays)):
                m = d / self.dt
                if abs(m - round(m)) > 1e-9 * max(1.0, m):
                    raise AcsInputError(
                        f"loop {name!r}: a discrete plant's {what} must be a multiple of the "
                        f"period {self.dt} s, got {d} s (give the continuous plant instead)"
                    )
        self.embedded_delays = bool(dt_k and not dt_p)
        if self.embedded_delays:
            P = _sampled_with_delays(P, dt_k, delay, self.sensor_delays)
            self.sampling = "zoh"
        self.name = name
        self.plant = P
        self.controller = controller
        self.actuators = actuators
        self.sensors = sensors
        self.feedback = feedback
        self.pade_order = int(pade_order)
        self.P = ModalResponse.from_statespace(P)
        self.Pc = (
            None if self.continuous is None else ModalResponse.from_statespace(self.continuous)
        )
        self.K = ModalResponse.from_statespace(controller)
        self._sign = -1.0 if feedback is Feedback.NEGATIVE else 1.0

    @property
    def total_delays(self) -> FloatArray:
        """Delay from a command to each sensor's reading, s (actuation + sensor latency)."""
        return self.delay + np.asarray(self.sensor_delays, dtype=float)

    def modes(self, *, zeta_max: float = 0.3) -> tuple[PlantMode, ...]:
        """Lightly damped plant modes. With the continuous plant known (a continuous loop, or
        one sampled here) they are its physical modes: ``omega``/``zeta`` of the continuous
        pole, ``index`` into :attr:`Pc`, and for a sampled loop the folded frequency at which
        each shows in the sampled loop (``aliased`` above the Nyquist frequency). A discrete
        plant given as such only has the ``log(z)/dt`` images (``physical = False``)."""
        if self.Pc is None:
            return tuple(replace(m, physical=False) for m in self.P.modes(zeta_max=zeta_max))
        out = []
        for m in self.Pc.modes(zeta_max=zeta_max):
            near = [x for x in self.mode_shares if abs(x[0] - m.omega) <= 1e-2 * m.omega]
            if near:  # the undamped coupled frequency: within the damping's shift of |s|
                _, e_k, e_d = min(near, key=lambda x: abs(x[0] - m.omega))
                m = replace(m, stiffness_share=e_k, damping_share=e_d)
            wd = m.omega * np.sqrt(max(0.0, 1.0 - m.zeta * m.zeta))
            if not self.dt:
                out.append(replace(m, folded_omega=wd))
                continue
            out.append(
                replace(
                    m,
                    folded_omega=float(folded_frequency(wd, self.dt)),
                    aliased=bool(wd > np.pi / self.dt),
                )
            )
        return tuple(out)

    @property
    def sign(self) -> float:
        """``-1`` for negative feedback (``u = -K y``), ``+1`` for positive."""
        return self._sign

    # ------------------------------------------------------------------ frequency domain
    def channels(self, at: LoopPoint) -> tuple[str, ...]:
        """Signal names of the loop channels at ``at``."""
        return self.actuators if at is LoopPoint.INPUT else self.sensors

    def variable(self, omega: FloatArray) -> ComplexArray:
        return self.P.variable(omega)

    def delay_factor(self, omega: FloatArray) -> ComplexArray:
        """Delay factors applied to :attr:`P`'s response, ``(nw, ny, 1)``: ``exp(-j omega
        D_i)`` per sensor row (exact for both time bases), ones when the delays are inside
        the sampled plant already."""
        w = np.atleast_1d(np.asarray(omega, float))
        if self.embedded_delays:
            return np.ones((w.size, len(self.sensors), 1), complex)
        return np.exp(-1j * w[:, None, None] * self.total_delays[None, :, None])

    def responses(
        self, omega: FloatArray, *, plant: PlantEvaluator | None = None
    ) -> tuple[ComplexArray, ComplexArray]:
        """``P`` (incl. delays) and ``K`` at ``omega``: shapes ``(nw, ny, nu)``, ``(nw, nu, ny)``.
        ``plant`` replaces :attr:`P` (e.g. a perturbed one, :meth:`moved_mode`)."""
        w = np.atleast_1d(np.asarray(omega, float))
        Pw = (plant or self.P).frequency_response(w) * self.delay_factor(w)
        return Pw, self.K.frequency_response(w)

    def mode_image(
        self, index: int, omega: FloatArray, *, pole: complex | None = None
    ) -> ComplexArray:
        """Contribution of the physical mode ``index`` of :attr:`Pc` (its pole pair,
        optionally moved to the continuous ``pole`` with its numerator kept,
        :meth:`ModalResponse.moved_pair`) to the plant response :attr:`P` (delays included)
        at ``omega``: the sampled image (:func:`acs.analysis.sampling.pole_image`) or the
        continuous pair times its delays."""
        if self.Pc is None:
            raise ValueError(f"loop {self.name!r}: the continuous plant is not known")
        w = np.atleast_1d(np.asarray(omega, float))
        Pc = self.Pc
        if pole is None:
            j, p, R = Pc.partner(index), Pc.poles[index], Pc.residues[index]
        else:
            j, p, R = Pc.moved_pair(index, pole)
        if not self.dt:
            return Pc.pair_response(index, 1j * w, pole=pole) * self.delay_factor(w)
        z = np.exp(1j * w * self.dt)
        d = self.total_delays
        return pole_image(p, R, z, self.dt, d) + pole_image(np.conj(p), np.conj(R), z, self.dt, d)

    def moved_mode(self, index: int, pole: complex) -> PlantEvaluator:
        """The plant :attr:`P` with physical mode ``index`` moved to the continuous ``pole``
        (mode shape kept; see :meth:`mode_image`)."""
        if self.Pc is None:
            return self.P.with_pole(index, pole)
        return _MovedMode(self, {index: complex(pole)})

    def moved_modes(self, poles: Mapping[int, complex]) -> PlantEvaluator:
        """The plant :attr:`P` with several physical modes moved at once (index -> pole)."""
        return _MovedMode(self, {int(i): complex(p) for i, p in poles.items()})

    def loop_response(
        self, omega: FloatArray, at: LoopPoint, *, plant: ModalResponse | None = None
    ) -> ComplexArray:
        """``L(j omega)`` at ``at`` in the negative-feedback convention, ``(nw, n, n)``.

        ``plant`` replaces the plant evaluator (e.g. a perturbed one); the delay is applied.
        """
        Pw, Kw = self.responses(omega, plant=plant)
        L = Kw @ Pw if at is LoopPoint.INPUT else Pw @ Kw
        return -self._sign * L

    def channel_response(
        self,
        omega: FloatArray,
        at: LoopPoint,
        channel: int,
        *,
        plant: ModalResponse | None = None,
    ) -> ComplexArray:
        """Loop-at-a-time SISO loop ``l_i(j omega)`` of ``channel`` (others closed), ``(nw,)``."""
        return loop_at_a_time(self.loop_response(omega, at, plant=plant), channel)

    # ------------------------------------------------------------------ time domain
    def closed_loop(self) -> ct.StateSpace:
        """Closed loop (states: plant, [delay], controller) with inputs ``r`` added to the
        controller input (``u = sign K (y - r)`` for negative feedback) and outputs ``y``."""
        A, B, C, D = self._closed_loop_matrices()
        return ct.ss(A, B, C, D, self.dt if self.dt else 0, name=f"{self.name}_cl")

    def _plant_with_delay(self) -> ct.StateSpace:
        if self.embedded_delays:
            return self.plant
        P = self.plant
        blk = _delay_block(len(self.actuators), self.delay, self.dt, self.pade_order)
        if blk is not None:
            P = ct.series(blk, P)
        if any(self.sensor_delays):
            outs = [
                _delay_block(1, d, self.dt, self.pade_order)
                or ct.ss([], [], [], [[1.0]], self.dt if self.dt else 0)
                for d in self.sensor_delays
            ]
            P = ct.series(P, ct.append(*outs) if len(outs) > 1 else outs[0])
        return P

    def _closed_loop_matrices(
        self, *, open_channel: tuple[LoopPoint, int] | None = None
    ) -> tuple[np.ndarray, ...]:
        Ap, Bp, Cp, Dp = _matrices(self._plant_with_delay())
        Ak, Bk, Ck, Dk = _matrices(self.controller)
        s = self._sign
        nu, ny = Bp.shape[1], Cp.shape[0]
        # Masks open one channel (controller output at the input, its input at the output).
        Mu, My = np.eye(nu), np.eye(ny)
        if open_channel is not None:
            at, j = open_channel
            (Mu if at is LoopPoint.INPUT else My)[j, j] = 0.0
        E = np.linalg.inv(np.eye(nu) - s * Mu @ Dk @ My @ Dp)
        # u = Up x_p + Uk x_k + Ur r, with the reference subtracted at the controller input.
        Up = s * E @ Mu @ Dk @ My @ Cp
        Uk = s * E @ Mu @ Ck
        Ur = -s * E @ Mu @ Dk @ My
        BkM = Bk @ My
        A = np.block([[Ap + Bp @ Up, Bp @ Uk], [BkM @ (Cp + Dp @ Up), Ak + BkM @ Dp @ Uk]])
        B = np.vstack([Bp @ Ur, BkM @ (Dp @ Ur - np.eye(ny))])
        C = np.hstack([Cp + Dp @ Up, Dp @ Uk])
        D = Dp @ Ur
        return A, B, C, D

    def closed_loop_poles(self) -> ComplexArray:
        A = self._closed_loop_matrices()[0]
        return np.linalg.eigvals(A) if A.size else np.zeros(0, complex)

    def partial_loop_poles(self, at: LoopPoint, channel: int) -> ComplexArray:
        """Poles with ``channel`` at ``at`` open and the other loops closed: the poles of the
        loop-at-a-time function ``l_channel`` besides the open-loop ones."""
        A = self._closed_loop_matrices(open_channel=(at, channel))[0]
        return np.linalg.eigvals(A) if A.size else np.zeros(0, complex)

    def stability(self, *, tol: float = 1e-9) -> Stability:
        """Closed-loop stability: ``Re s < -tol max(1, |s|)``, or ``|z| < 1 - tol``."""
        p = self.closed_loop_poles()
        if self.dt:
            bad = np.abs(p) >= 1.0 - tol
            absc = float(np.max(np.abs(p))) if p.size else 0.0
        else:
            bad = p.real >= -tol * np.maximum(1.0, np.abs(p))
            absc = float(np.max(p.real)) if p.size else -np.inf
        if self.delay == 0.0 and not any(self.sensor_delays):
            model = "none"
        else:
            model = "exact" if self.dt else f"pade{self.pade_order}"
        order = np.argsort(-np.abs(p) if self.dt else -p.real)
        return Stability(
            stable=not bool(np.any(bad)),
            discrete=bool(self.dt),
            abscissa=absc,
            unstable_poles=tuple(complex(x) for x in p[bad]),
            poles=tuple(complex(x) for x in p[order]),
            tol=tol,
            delay_model=model,
        )


class PlantEvaluator:
    """What a loop needs of a plant: its response at frequencies (rad/s)."""

    def frequency_response(self, omega: FloatArray) -> ComplexArray:  # pragma: no cover
        raise NotImplementedError


class _MovedMode(PlantEvaluator):
    """:attr:`FeedbackLoop.P` with one physical mode moved (:meth:`FeedbackLoop.moved_mode`)."""

    def __init__(self, loop: FeedbackLoop, poles: dict[int, complex]) -> None:
        self._loop, self._poles = loop, poles

    def frequency_response(self, omega: FloatArray) -> ComplexArray:
        w = np.atleast_1d(np.asarray(omega, float))
        lp = self._loop
        out = lp.P.frequency_response(w)
        if not self._poles:
            return out
        Pc = lp.Pc
        assert Pc is not None
        lams, Rs = [], []
        for i, pole in self._poles.items():  # moved pair minus nominal pair
            _, pn, Rn = Pc.moved_pair(i, pole)
            p, R = Pc.poles[i], Pc.residues[i]
            lams += [pn, np.conj(pn), p, np.conj(p)]
            Rs += [Rn, np.conj(Rn), -R, -np.conj(R)]
        lam, res = np.array(lams), np.array(Rs)
        if lp.dt:
            z = np.exp(1j * w * lp.dt)
            return out + pole_image(lam, res, z, lp.dt, lp.total_delays)
        with np.errstate(divide="ignore", invalid="ignore"):
            delta = np.einsum("wk,kij->wij", 1.0 / (1j * w[:, None] - lam[None]), res)
        return out + delta


def loop_at_a_time(L: ComplexArray, channel: int) -> ComplexArray:
    """``l_i = L_ii - L_ir (I + L_rr)^-1 L_ri`` for a stack ``L`` of shape ``(nw, n, n)``."""
    n = L.shape[1]
    if not 0 <= channel < n:
        raise AcsInputError(f"channel must be in 0..{n - 1}, got {channel}")
    if n == 1:
        return L[:, 0, 0].copy()
    r = [j for j in range(n) if j != channel]
    Lrr = L[:, r][:, :, r]
    Lri = L[:, r, channel][:, :, None]
    Lir = L[:, channel, r][:, None, :]
    M = np.eye(n - 1)[None] + Lrr
    pole = np.zeros(L.shape[0], bool)
    try:
        sol = np.linalg.solve(M, Lri)
    except np.linalg.LinAlgError:  # on a pole of l (the other loops marginal there)
        sol = np.zeros_like(Lri)
        for k in range(L.shape[0]):
            try:
                sol[k] = np.linalg.solve(M[k], Lri[k])
            except np.linalg.LinAlgError:
                pole[k] = True
    with np.errstate(invalid="ignore"):
        out = L[:, channel, channel] - (Lir @ sol)[:, 0, 0]
    out[pole] = np.inf
    return out


__all__ = [
    "Feedback",
    "FeedbackLoop",
    "LoopPoint",
    "PlantEvaluator",
    "Stability",
    "loop_at_a_time",
]
