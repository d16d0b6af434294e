"""A continuous plant as a discrete controller sees it: zero-order hold, delays of any length.

The controller samples its sensors at ``t_k = k T`` and its command ``u_k`` reaches the plant
after the **actuation delay** ``tau_a`` (computational plus transport), held until the next
command arrives (zero-order hold). Sensor ``i`` reports the plant output of ``tau_i``
earlier (**sensor latency**, e.g. a star tracker's): ``y_meas,i(t_k) = y_i(t_k - tau_i)``.
Both delays are of any length, fractional samples included; they are exact here, as the
closed-loop simulation (:mod:`acs.verify.simulator`) flies them.

For a linear time-invariant plant a sensor latency acts on its row exactly as an actuation
delay would (``y_i(t_k - tau_i)`` is the response to the input delayed by ``tau_i``), so row
``i`` of the sampled plant is the modified z-transform of ``P(s) e^{-s D_i}`` with the
**total delay** ``D_i = tau_a + tau_i = (M_i + phi_i) T``, ``M_i`` whole samples and
``0 <= phi_i < 1``. A first-order term ``R / (s - lam)`` of ``P`` maps to ([1]_ §2.6, the
modified z-transform; derived for a unit pulse held over ``[D_i, D_i + T)``)

.. math::

    H(z) = \\frac{R}{\\lambda} z^{-(M_i + 1)} \\Big( a + \\frac{b}{z - e^{\\lambda T}} \\Big),
    \\quad a = e^{\\lambda (1 - \\phi_i) T} - 1,
    \\quad b = e^{\\lambda (1 - \\phi_i) T} (e^{\\lambda T} - 1),

(:func:`pole_image`), which for ``phi_i = 0`` is the familiar ``R (e^{lam T} - 1) /
(lam (z - e^{lam T})) z^{-M_i}``. The discrete pole ``e^{lam T}`` is the physical pole
*folded*: a mode of damped frequency ``omega_d`` above the Nyquist frequency ``pi / T`` shows
in the sampled loop at :func:`folded_frequency` ``|omega_d - k 2 pi / T|`` (``k`` the nearest
integer), with the same decay rate.

:func:`sample_with_delays` builds an exact state-space realisation for closed-loop poles
and for the frequency response: the plant state at the sampling instants, the commands still
in flight, and per delayed sensor the output taken ``phi_i T`` after an instant and held
``M_i + 1`` samples.

References
----------
.. [1] G. F. Franklin, J. D. Powell, M. Workman, *Digital Control of Dynamic Systems*, 3rd ed.,
   1998.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from acs.analysis.freqresp import ComplexArray, FloatArray
from acs.errors import AcsInputError

#: delays within this many periods of a whole number of samples count as whole (float noise)
WHOLE_SAMPLE_TOL = 1e-9


def zoh_integrals(A: FloatArray, B: FloatArray, s: float) -> tuple[FloatArray, FloatArray]:
    """``(e^{A s}, int_0^s e^{A r} dr B)``."""
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n] = A * s
    M[:n, n:] = B * s
    E = sla.expm(M)
    return E[:n, :n], E[:n, n:]


def split_delay(delay: float, dt: float) -> tuple[int, float]:
    """``delay = (M + phi) dt`` with ``M`` whole samples and ``0 <= phi < 1``."""
    m = delay / dt
    r = round(m)
    if abs(m - r) <= WHOLE_SAMPLE_TOL * max(1.0, m):
        return int(r), 0.0
    whole = int(np.floor(m))
    return whole, float(m - whole)


def folded_frequency(omega: float | FloatArray, dt: float) -> float | FloatArray:
    """Frequency (rad/s) in ``[0, pi/dt]`` at which a sampled sinusoid of ``omega`` appears."""
    ws = 2.0 * np.pi / dt
    w = np.abs(np.asarray(omega, dtype=float))
    f = np.abs(w - ws * np.round(w / ws))
    return float(f) if np.ndim(f) == 0 else f


def _input_window(
    A: FloatArray, B: FloatArray, h: float, g: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Over ``[t_j, t_j + h]`` the input is ``v_{j-1}`` until ``t_j + g`` and ``v_j`` after:
    ``x(t_j + h) = E x_j + G_old v_{j-1} + G_new v_j``. Returns ``(E, G_old, G_new)``."""
    E, _ = zoh_integrals(A, B, h)
    if h <= g:
        _, G = zoh_integrals(A, B, h)
        return E, G, np.zeros_like(G)
    Eh, G_new = zoh_integrals(A, B, h - g)
    _, Gg = zoh_integrals(A, B, g)
    return E, Eh @ Gg, G_new


def sample_with_delays(
    A: FloatArray,
    B: FloatArray,
    C: FloatArray,
    D: FloatArray,
    dt: float,
    *,
    input_delay: float = 0.0,
    output_delays: Sequence[float] | None = None,
    input_names: Sequence[str] = (),
    output_names: Sequence[str] = (),
    state_names: Sequence[str] = (),
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, tuple[str, ...]]:
    """Exact discrete realisation of a continuous plant under ZOH and delays.

    The actuation delay ``input_delay`` and the per-sensor ``output_delays`` (s, any
    non-negative values, not only multiples of ``dt``) become extra states; the module
    docstring derives the rows. Returns ``(Ad, Bd, Cd, Dd, state_names)``.

    States, in order: the plant state ``x_k``; the commands in flight ``u_{k-1} ..
    u_{k-M_a-1}`` (``<input>_sent<j>``, only as many as the actuation delay needs); per
    delayed sensor its taps ``<output>_tap<j>``. The plant states keep their names.
    """
    A, B, C, D = (np.asarray(x, dtype=float) for x in (A, B, C, D))
    n, nu = B.shape
    ny = C.shape[0]
    if not (np.isfinite(dt) and dt > 0.0):
        raise AcsInputError(f"sample period must be > 0 s, got {dt}")
    out_d = np.zeros(ny) if output_delays is None else np.asarray(output_delays, dtype=float)
    for d in (input_delay, *out_d):
        if not np.isfinite(d) or d < 0.0:
            raise AcsInputError(f"delays must be finite and >= 0 s, got {d}")
    ins = list(input_names) or [f"u{j}" for j in range(nu)]
    outs = list(output_names) or [f"y{i}" for i in range(ny)]
    xs = list(state_names) or [f"x{i}" for i in range(n)]
    buf = _CommandBuffer.of(float(input_delay), dt, nu)
    nb = buf.n_states
    E, G_old, G_new = _input_window(A, B, dt, buf.g)
    # plant rows: x_{k+1} = E x_k + G_old v_{k-1} + G_new v_k
    Ax = np.hstack([E, G_old @ buf.So + G_new @ buf.Sn])
    Bx = G_old @ buf.Uo + G_new @ buf.Un
    # sensors: y_meas,i(k) = C_i x(t_k - tau_i) (+ D_i w there)
    taps, tap_names = _sensor_taps(out_d, dt, outs)
    N = n + nb + len(tap_names)
    Ad = np.zeros((N, N))
    Bd = np.zeros((N, nu))
    Ad[:n, : n + nb] = Ax
    Bd[:n] = Bx
    if nb:  # buffer rows: shift u_k into the first slot
        Bd[n : n + nu] = np.eye(nu)
        Ad[n + nu : n + nb, n : n + nb - nu] = np.eye(nb - nu)
    # undelayed rows: y = C x_k + D w(t_k), w(t_k) = v_k if g == 0 else v_{k-1}
    Cd = np.zeros((ny, N))
    Cd[:, :n] = C
    Cd[:, n : n + nb] = D @ buf.Sw
    Dd = D @ buf.Uw
    for i, t0, Mi, phi_i in taps:
        depth = Mi + (1 if phi_i > 0.0 else 0)
        k0 = n + nb + t0
        Ad[k0, :n], Ad[k0, n : n + nb], Bd[k0] = _tap_row(A, B, C[i], D[i], dt, phi_i, buf)
        for j in range(1, depth):
            Ad[k0 + j, k0 + j - 1] = 1.0
        Cd[i] = 0.0
        Cd[i, k0 + depth - 1] = 1.0
        Dd[i] = 0.0
    sent = [f"{ins[j]}_sent{lag + 1}" for lag in range(buf.depth) for j in range(nu)]
    return Ad, Bd, Cd, Dd, tuple(xs) + tuple(sent) + tuple(tap_names)


@dataclass(frozen=True, kw_only=True)
class _CommandBuffer:
    """The commands in flight ``u_{k-1} .. u_{k-L}`` of an actuation delay ``Ma T + g``.

    ``v_k = u_{k-Ma}`` is applied from ``t_k + g`` and ``v_{k-1} = u_{k-Ma-1}`` until then;
    each ``(S, U)`` pair selects one of them from (buffer state, input): ``Sn, Un`` gives
    ``v_k``, ``So, Uo`` gives ``v_{k-1}`` (zero when ``g == 0``), ``Sw, Uw`` the command
    acting at ``t_k`` itself.
    """

    g: float
    depth: int
    nu: int
    Sn: FloatArray
    Un: FloatArray
    So: FloatArray
    Uo: FloatArray

    @classmethod
    def of(cls, delay: float, dt: float, nu: int) -> _CommandBuffer:
        Ma, phi_a = split_delay(delay, dt)
        g = phi_a * dt
        depth = Ma + (1 if g > 0.0 else 0)
        nb = depth * nu

        def v_cols(lag: int) -> tuple[FloatArray, FloatArray]:
            """(state columns, input columns) selecting ``u_{k-lag}`` (lag 0: the input)."""
            S = np.zeros((nu, nb))
            U = np.zeros((nu, nu))
            if lag == 0:
                U[:] = np.eye(nu)
            else:
                S[:, (lag - 1) * nu : lag * nu] = np.eye(nu)
            return S, U

        Sn, Un = v_cols(Ma)
        So, Uo = v_cols(Ma + 1) if g > 0.0 else (np.zeros((nu, nb)), np.zeros((nu, nu)))
        return cls(g=g, depth=depth, nu=nu, Sn=Sn, Un=Un, So=So, Uo=Uo)

    @property
    def n_states(self) -> int:
        return self.depth * self.nu

    @property
    def Sw(self) -> FloatArray:
        return self.Sn if self.g == 0.0 else self.So

    @property
    def Uw(self) -> FloatArray:
        return self.Un if self.g == 0.0 else self.Uo


def _sensor_taps(
    out_d: FloatArray, dt: float, outs: Sequence[str]
) -> tuple[list[tuple[int, int, int, float]], list[str]]:
    """Per delayed sensor ``(row, first tap, M_i, phi_i)``, and every tap's state name."""
    taps: list[tuple[int, int, int, float]] = []
    names: list[str] = []
    for i, d in enumerate(out_d):
        Mi, phi_i = split_delay(float(d), dt)
        if Mi == 0 and phi_i == 0.0:
            continue
        taps.append((i, len(names), Mi, phi_i))
        depth = Mi + (1 if phi_i > 0.0 else 0)
        names += [f"{outs[i]}_tap{j + 1}" for j in range(depth)]
    return taps, names


def _tap_row(
    A: FloatArray,
    B: FloatArray,
    c: FloatArray,
    d: FloatArray,
    dt: float,
    phi: float,
    buf: _CommandBuffer,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(x, buffer, input)`` coefficients of a sensor's first tap (``c, d``: its rows)."""
    if phi == 0.0:
        return c, d @ buf.Sw, d @ buf.Uw
    # sample y_i at t_k + (1 - phi_i) T from x_k and the commands acting then
    h = (1.0 - phi) * dt
    Eh, Go, Gn = _input_window(A, B, h, buf.g)
    # the input acting at t_k + h (for the feedthrough)
    Ds, Du = (buf.So, buf.Uo) if (buf.g > 0.0 and h < buf.g) else (buf.Sn, buf.Un)
    row_x = c @ Eh
    row_b = c @ (Go @ buf.So + Gn @ buf.Sn) + d @ Ds
    row_u = c @ (Go @ buf.Uo + Gn @ buf.Un) + d @ Du
    return row_x, row_b, row_u


def pole_image(
    lam: complex | ComplexArray,
    R: ComplexArray,
    z: ComplexArray,
    dt: float,
    total_delays: FloatArray,
) -> ComplexArray:
    """Sampled image of the continuous term ``R / (s - lam)`` (``R``: ``(ny, nu)``) at the
    points ``z`` with the total delay of each output row (the modified z-transform
    ``H(z)`` of the module docstring); shape
    ``(len(z), ny, nu)``. ``lam`` must be nonzero. Several terms at once: ``lam`` of shape
    ``(k,)`` and ``R`` of shape ``(k, ny, nu)`` give the sum of their images."""
    z = np.atleast_1d(np.asarray(z, dtype=complex))
    lam = np.atleast_1d(np.asarray(lam, dtype=complex))
    R = np.asarray(R, dtype=complex).reshape(lam.size, *np.shape(R)[-2:])
    out = np.empty((z.size,) + R.shape[1:], complex)
    e_t = np.exp(lam * dt)
    delays = np.asarray(total_delays, dtype=float)
    for d in np.unique(delays):
        rows = np.flatnonzero(delays == d)
        M, phi = split_delay(float(d), dt)
        e_f = np.exp(lam * (1.0 - phi) * dt)
        a = (e_f - 1.0) / lam
        b = e_f * (e_t - 1.0) / lam
        with np.errstate(divide="ignore", invalid="ignore"):
            f = (z ** (-(M + 1)))[:, None] * (a[None] + b[None] / (z[:, None] - e_t[None]))
        out[:, rows, :] = np.einsum("wk,kru->wru", f, R[:, rows, :])
    return out


__all__ = [
    "folded_frequency",
    "pole_image",
    "sample_with_delays",
    "split_delay",
    "unfold_poles",
]


def unfold_poles(
    z: ComplexArray, dt: float, physical: ComplexArray, *, radius: float = 0.05
) -> tuple[ComplexArray, np.ndarray]:
    """Closed-loop poles ``z`` of a sampled loop as physical s-plane poles where they belong to
    a plant mode: a pole within ``radius`` of the sampled image ``e^{lam dt}`` of a physical
    pole ``lam`` (or of its conjugate) takes the branch of ``log(z)/dt`` nearest to ``lam``
    (``+ j 2 pi n / dt``), so that a mode above Nyquist keeps its physical frequency; other
    poles get the principal branch. Returns ``(s, index)``, ``index`` into ``physical`` of the
    matched pole (``-1``: none). Without the physical poles an aliased mode cannot be told
    from a slow one: ``log(z)/dt`` alone folds it."""
    z = np.atleast_1d(np.asarray(z, dtype=complex))
    lam = np.asarray(physical, dtype=complex)
    lam = lam[lam.imag > 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.log(z) / dt
    idx = np.full(z.size, -1)
    if not lam.size:
        return s, idx
    img = np.exp(lam * dt)
    all_lam = np.asarray(physical, dtype=complex)
    for i, zi in enumerate(z):
        d = np.minimum(np.abs(zi - img), np.abs(zi - np.conj(img)))
        j = int(np.argmin(d))
        if d[j] >= radius:
            continue
        target = lam[j] if abs(zi - img[j]) <= abs(zi - np.conj(img[j])) else np.conj(lam[j])
        n = np.round((target.imag - s[i].imag) * dt / (2 * np.pi))
        s[i] = s[i] + 2j * np.pi * n / dt
        idx[i] = int(np.flatnonzero(all_lam == lam[j])[0])
    return s, idx
