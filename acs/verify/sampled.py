"""Linear analysis of the sampled loop: plant discretised with zero-order hold and the
computational delay, closed loop with a discrete controller, loop gain and margins.

The simulator holds the previous command for ``tau = delay * dt`` after each sample, then
the new one. For ``x' = A x + B u`` that is exactly::

    x_{k+1} = Phi x_k + Gamma_1 u_{k-1} + Gamma_0 u_k,
    Phi = e^{A dt},  Gamma_0 = int_0^{dt - tau} e^{A s} ds B,
    Gamma_1 = e^{A (dt - tau)} int_0^{tau} e^{A s} ds B,

(the modified z-transform), a state-space model with the held command ``u_{k-1}`` as extra
states. ``delay = 1`` is a pure one-sample delay ``z^-1``: the loop phase drops by ``omega dt``
at every frequency while the gain is unchanged, so the phase margin drops by
``omega_c dt`` (``omega_c`` the crossover).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import control as ct
import numpy as np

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


def _freq_resp(sys: ct.StateSpace, z: FloatArray) -> FloatArray:
    """``C (z I - A)^-1 B + D`` at each ``z``: (ny, nu, nz) (one batched solve)."""
    A, B, C, D = (np.asarray(M, dtype=complex) for M in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0]
    if n == 0:
        return np.repeat(D[:, :, None], z.size, axis=2)
    Mz = z[:, None, None] * np.eye(n)[None] - A[None]
    X = np.linalg.solve(Mz, np.broadcast_to(B, (z.size, *B.shape)))
    return np.moveaxis(C[None] @ X + D[None], 0, -1)


def loop_gain_at_input(
    plant_d: ct.StateSpace, controller: ct.StateSpace, input_name: str, omega: FloatArray
) -> FloatArray:
    """Loop gain ``l(e^{j omega dt})`` broken at plant input ``input_name`` with every other
    loop closed, in the negative-feedback convention (``l = -K P`` for one loop), so that the
    usual margins apply: ``1 + l = 0`` is the stability boundary."""
    u_names = list(controller.output_labels)
    y_names = list(controller.input_labels)
    if input_name not in u_names:
        raise AcsInputError(f"{input_name!r} is not a controller output: {u_names}")
    P = _select(plant_d, inputs=u_names, outputs=y_names)
    i = u_names.index(input_name)
    rest = [j for j in range(len(u_names)) if j != i]
    z = np.exp(1j * np.atleast_1d(np.asarray(omega, float)) * plant_d.dt)
    Pf = _freq_resp(P, z)
    Kf = _freq_resp(controller, z)
    out = np.empty(z.size, dtype=complex)
    for f in range(z.size):
        Lm = -Kf[:, :, f] @ Pf[:, :, f]  # input return ratio
        l_ii = Lm[i, i]
        if rest:
            Lir, Lri, Lrr = Lm[i, rest], Lm[rest, i], Lm[np.ix_(rest, rest)]
            l_ii = l_ii - Lir @ np.linalg.solve(np.eye(len(rest)) + Lrr, Lri)
        out[f] = l_ii
    return out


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
    """Lowest frequency where ``|l| = 1`` (refined by bisection) and the phase margin
    ``pi + arg l`` (wrapped to (-pi, pi])."""
    nyq = np.pi / plant_d.dt
    w = np.geomspace(omega_min, nyq * 0.999, n_grid)
    mag = np.abs(loop_gain_at_input(plant_d, controller, input_name, w))
    idx = np.flatnonzero((mag[:-1] - 1.0) * (mag[1:] - 1.0) <= 0.0)
    if idx.size == 0:
        raise AcsInputError("the loop gain does not cross 1 below Nyquist")
    lo, hi = w[idx[0]], w[idx[0] + 1]
    f_lo = abs(loop_gain_at_input(plant_d, controller, input_name, np.array([lo]))[0]) - 1
    for _ in range(60):
        mid = np.sqrt(lo * hi)
        f_mid = abs(loop_gain_at_input(plant_d, controller, input_name, np.array([mid]))[0]) - 1
        if f_lo * f_mid <= 0:
            hi = mid
        else:
            lo, f_lo = mid, f_mid
    wc = np.sqrt(lo * hi)
    l_c = loop_gain_at_input(plant_d, controller, input_name, np.array([wc]))[0]
    pm = float(np.angle(-l_c))  # angle of l relative to -1
    return Crossover(omega_c=float(wc), phase_margin=pm)
