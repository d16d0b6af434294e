"""Linear analysis of the sampled loop: plant discretised with zero-order hold and the
computational delay, closed loop with a discrete controller, loop gain and margins.

The simulator holds the previous command for ``tau = delay * dt`` after each sample, then
the new one. For ``x' = A x + B u`` that is exactly::

    x_{k+1} = Phi x_k + Gamma_1 u_{k-1} + Gamma_0 u_k,
    Phi = e^{A dt},  Gamma_0 = int_0^{dt - tau} e^{A s} ds B,
    Gamma_1 = e^{A (dt - tau)} int_0^{tau} e^{A s} ds B,

(the modified z-transform), a state-space model with the held command ``u_{k-1}`` as extra
states. ``delay = 1`` is a pure one-sample delay ``z^-1``: the loop phase drops by
``omega dt`` at every frequency while the gain is unchanged, so the phase margin drops by
``omega_c dt`` (``omega_c`` the crossover).

The loop gain and the crossover are those of :mod:`acs.analysis` (one loop-at-a-time
implementation: :meth:`acs.analysis.FeedbackLoop.channel_response` and
:func:`acs.analysis.margins.gain_crossings`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import control as ct
import numpy as np

from acs.analysis.loop import Feedback, FeedbackLoop, LoopPoint
from acs.analysis.margins import gain_crossings
from acs.analysis.sampling import zoh_integrals
from acs.errors import AcsInputError
from acs.model.attitude import FloatArray


def sample_plant(
    sys: ct.StateSpace,
    dt: float,
    *,
    inputs: Sequence[str],
    outputs: Sequence[str],
    delay: float = 0.0,
) -> ct.StateSpace:
    """Discretise the channels ``inputs -> outputs`` of a continuous plant with ZOH and a
    computational delay of ``delay`` samples (0..1), see the module docstring.

    The returned model keeps the signal names; with a delay it has extra states
    ``<input>_held``.
    """
    if not ct.isctime(sys, strict=True):
        raise AcsInputError("sample_plant needs a continuous-time plant")
    if not (np.isfinite(dt) and dt > 0):
        raise AcsInputError(f"sample period must be > 0 s, got {dt}")
    if not 0.0 <= delay <= 1.0:
        raise AcsInputError(f"delay must be in [0, 1] samples, got {delay}")
    in_labels, out_labels = list(sys.input_labels), list(sys.output_labels)
    try:
        iu = [in_labels.index(n) for n in inputs]
        iy = [out_labels.index(n) for n in outputs]
    except ValueError as exc:
        raise AcsInputError(f"sample_plant: unknown signal ({exc})") from None
    A = np.asarray(sys.A, float)
    B = np.asarray(sys.B, float)[:, iu]
    C = np.asarray(sys.C, float)[iy]
    D = np.asarray(sys.D, float)[np.ix_(iy, iu)]
    n, m = B.shape
    tau = delay * dt
    Phi, Gam = zoh_integrals(A, B, dt)
    states = list(sys.state_labels)
    if tau == 0.0:
        return ct.ss(
            Phi,
            Gam,
            C,
            D,
            dt=dt,
            inputs=list(inputs),
            outputs=list(outputs),
            states=states,
            name=f"{sys.name}_sampled",
        )
    E0, G0 = zoh_integrals(A, B, dt - tau)
    _, Gtau = zoh_integrals(A, B, tau)
    G1 = E0 @ Gtau
    Ad = np.block([[Phi, G1], [np.zeros((m, n)), np.zeros((m, m))]])
    Bd = np.vstack([G0, np.eye(m)])
    # Output at t_k sees the held command u_{k-1} through D.
    Cd = np.hstack([C, D])
    Dd = np.zeros((len(iy), m))
    return ct.ss(
        Ad,
        Bd,
        Cd,
        Dd,
        dt=dt,
        inputs=list(inputs),
        outputs=list(outputs),
        states=states + [f"{u}_held" for u in inputs],
        name=f"{sys.name}_sampled",
    )


def closed_loop(plant_d: ct.StateSpace, controller: ct.StateSpace) -> ct.StateSpace:
    """Discrete closed loop ``u = K y`` (the controller carries its sign), external input added
    to ``u``; states: plant then controller. Signals matched by name."""
    if plant_d.dt != controller.dt:
        raise AcsInputError(
            f"sample periods differ: plant {plant_d.dt}, controller {controller.dt}"
        )
    y_names = list(controller.input_labels)
    u_names = list(controller.output_labels)
    P = _select(plant_d, inputs=u_names, outputs=y_names)
    Dp = np.asarray(P.D)
    if np.any(Dp):
        raise AcsInputError("closed_loop needs a strictly proper sampled plant (D = 0)")
    Ap, Bp, Cp = (np.asarray(M, float) for M in (P.A, P.B, P.C))
    Ak, Bk, Ck, Dk = (
        np.asarray(M, float) for M in (controller.A, controller.B, controller.C, controller.D)
    )
    A = np.block([[Ap + Bp @ Dk @ Cp, Bp @ Ck], [Bk @ Cp, Ak]])
    B = np.vstack([Bp, np.zeros((Ak.shape[0], Bp.shape[1]))])
    C = np.hstack([Cp, np.zeros((Cp.shape[0], Ak.shape[0]))])
    return ct.ss(
        A,
        B,
        C,
        np.zeros((C.shape[0], B.shape[1])),
        dt=plant_d.dt,
        inputs=u_names,
        outputs=y_names,
        states=list(P.state_labels) + list(controller.state_labels),
        name="closed_loop",
    )


def _select(sys: ct.StateSpace, *, inputs: Sequence[str], outputs: Sequence[str]) -> ct.StateSpace:
    il, ol = list(sys.input_labels), list(sys.output_labels)
    missing = [n for n in inputs if n not in il] + [n for n in outputs if n not in ol]
    if missing:
        raise AcsInputError(f"signals {missing} are not in {sys.name!r}")
    iu = [il.index(n) for n in inputs]
    iy = [ol.index(n) for n in outputs]
    return ct.ss(
        sys.A,
        np.asarray(sys.B)[:, iu],
        np.asarray(sys.C)[iy],
        np.asarray(sys.D)[np.ix_(iy, iu)],
        dt=sys.dt,
        inputs=list(inputs),
        outputs=list(outputs),
        states=list(sys.state_labels),
    )


def _input_loop(
    plant_d: ct.StateSpace, controller: ct.StateSpace, input_name: str
) -> tuple[FeedbackLoop, int]:
    """The analysis loop (:class:`acs.analysis.FeedbackLoop`; the controller carries its
    sign, ``u = K y``) and the channel of ``input_name``."""
    u_names = list(controller.output_labels)
    if input_name not in u_names:
        raise AcsInputError(f"{input_name!r} is not a controller output: {u_names}")
    loop = FeedbackLoop(plant_d, controller, feedback=Feedback.POSITIVE, name="sampled")
    return loop, u_names.index(input_name)


def loop_gain_at_input(
    plant_d: ct.StateSpace, controller: ct.StateSpace, input_name: str, omega: FloatArray
) -> FloatArray:
    """Loop gain ``l(e^{j omega dt})`` broken at plant input ``input_name`` with every other
    loop closed, in the negative-feedback convention (``l = -K P`` for one loop), so that the
    usual margins apply: ``1 + l = 0`` is the stability boundary. The loop-at-a-time
    response of :meth:`acs.analysis.FeedbackLoop.channel_response`."""
    loop, i = _input_loop(plant_d, controller, input_name)
    return loop.channel_response(np.atleast_1d(np.asarray(omega, float)), LoopPoint.INPUT, i)


@dataclass(frozen=True, kw_only=True)
class Crossover:
    """Gain crossover ``omega_c`` (rad/s, lowest) and the phase margin there (rad)."""

    omega_c: float
    phase_margin: float


def crossover(
    plant_d: ct.StateSpace,
    controller: ct.StateSpace,
    input_name: str,
    *,
    omega_min: float = 1e-4,
    n_grid: int = 800,
) -> Crossover:
    """Lowest frequency where ``|l| = 1`` (bracketed on a log grid of ``n_grid`` points up
    to Nyquist, refined by :func:`acs.analysis.margins.gain_crossings`) and the phase
    margin ``pi + arg l`` there (wrapped to (-pi, pi])."""
    loop, i = _input_loop(plant_d, controller, input_name)
    w = np.geomspace(omega_min, np.pi / plant_d.dt * 0.999, n_grid)

    def f(om: FloatArray) -> FloatArray:
        return loop.channel_response(om, LoopPoint.INPUT, i)

    crossings = gain_crossings(f, w, f(w))
    if not crossings:
        raise AcsInputError("the loop gain does not cross 1 below Nyquist")
    c = crossings[0]
    return Crossover(omega_c=c.omega, phase_margin=math.radians(c.phase_margin_deg))
