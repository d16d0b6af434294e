"""Automatic notch placement at the coupled flexible modes of the truncated model.

The loop is evaluated in modal form (:class:`ModalLoop`). With the coupled modes of the
design plant (frequencies ``w_k``, dampings ``zeta_k``, mass-normalised shapes ``v_k``,
attitude rows ``V_theta``), the torque-to-attitude transfer matrix is
``G(s) = V_theta diag(1 / (s^2 + 2 zeta_k w_k s + w_k^2)) V_theta^T`` (rigid modes ``1/s^2``)
and the loop at the plant input (PD/PID decoupled by ``J_dec``, filters ``F_i`` per torque
axis, sampler and delay as ``exp(-s (tau + dt/2))``)::

    M(jw) = diag(F(e^{jw dt})) J_dec diag(C(jw)) G(jw) exp(-jw (tau + dt/2))

Loop-at-a-time at torque input ``i``, the other loops closed:
``l_i = M_ii - M_io (I + M_oo)^-1 M_oi`` -- the quantity the analysis package assesses.
A mode is dispersed by moving its pole pair to ``f w_k`` (``f`` over ``1 -+ u``, 9 cases)
with its damping scaled by ``damping_scale``; its peak is the largest ``|l_i|`` within
``+-4 zeta`` of the moved resonance. The mode is *gain-stabilised* with margin ``m`` dB on
axis ``i`` when that peak is below ``-m`` dB in every case. Modes that violate this get a
notch on that torque axis, worst first:

* a notch is placed only on modes at or above ``min_freq_ratio`` times the crossover and
  below ``max_nyquist_fraction`` of the Nyquist frequency; others are reported as left to
  phase stabilisation (collocated torque and gyro) or to the roll-off;
* the notch covers ``[w_k (1-u), w_k (1+u)]`` (geometrically centred), with the stated
  centre depth and, at the band edges, the attenuation still missing there (plus 1 dB),
  by :meth:`acs.design.filters.Notch.for_band`;
* after each notch every mode is re-evaluated (a notch also helps its neighbours and
  changes the closed inner loops), up to ``max_notches`` per axis.

Bounds on a placed notch (:func:`bounded_zeta_p`), applied to the pole damping ``zeta_p``
that :meth:`~acs.design.filters.Notch.for_band` asks for (centre and depth kept):

* its quality factor lies in ``[min_q, max_q]`` (default ``[0.25, 50]``). Below 0.25 the
  -3 dB band spans more than ``[0.24 f0, 4.2 f0]``: the section is a broadband attenuator,
  not a notch of that mode, and its lag reaches down to the crossover (the degenerate
  ``Q = 0.04`` "notch" this bound exists for cost 47 deg at crossover). Above 50 its -3 dB
  band is narrower than 2 % of the centre, finer than a modal frequency is known; a notch
  asked to be narrower is widened to ``max_q`` (more attenuation, never a failure);
* the phase lag the automatic notches of one torque axis add together at the rigid-body
  crossover ``f_c`` stays within ``max_phase_cost_deg`` (default 10 deg, a third of the
  usual 30 deg rigid-body phase-margin requirement; the roll-off and explicit notches are the
  designer's own and do not count). The lag of the discrete (Tustin, prewarped at ``f0``)
  notch at ``f_c`` is that of the continuous one at ``w' = c tan(w_c dt / 2)``,
  ``c = w0 / tan(w0 dt / 2)``; with ``a = w0 w' / (w0^2 - w'^2)`` and ``r = zeta_z/zeta_p``
  it is ``phi = atan(2 zeta_p a) - atan(2 r zeta_p a)``, which reaches a budget ``b`` first
  at ``zeta_p = tan b / (a ((1 - r) + sqrt((1 - r)^2 - 4 r tan^2 b)))`` (no bound when the
  root is complex: the lag never reaches ``b``).

When a bound keeps a notch narrower than the band needs, the bounded notch is placed if it
still attenuates by at least 1 dB at the band edges, and the mode is re-evaluated with the
final filters; if it is then not gain-stabilised its action is :attr:`ModeAction.BOUNDED`
and :attr:`NotchPlacement.warnings` names the mode, the axis, the target and the peak
achieved (the design copies it into ``ControllerDesign.warnings``).

The result lists every (mode, axis) pair with its participation, the worst peak with the PD
alone and with the final filters, and the action taken.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from acs.design.errors import DesignError
from acs.design.filters import FilterChain, Notch
from acs.design.pid import PdGains
from acs.design.synthesis_model import DesignPlant

FloatArray = NDArray[np.float64]

__all__ = [
    "ModalLoop",
    "ModeAction",
    "ModeTreatment",
    "NotchPlacement",
    "NotchPolicy",
    "bounded_zeta_p",
    "modal_peak_db",
    "notch_lag_deg",
    "place_notches",
]


class ModeAction(enum.Enum):
    GAIN_STABLE = "gain-stabilised"  #: no filter needed (or roll-off suffices)
    NOTCHED = "notched"  #: a notch of this axis covers it
    PHASE = "left to phase stabilisation"  #: too close to crossover to notch
    ABOVE_RANGE = "above notch range"  #: near/above Nyquist: roll-off and aliasing
    UNRESOLVED = "not gain-stabilised"  #: max_notches reached
    BOUNDED = "notch bounded, not gain-stabilised"  #: Q or phase-cost bound kept it narrow


@dataclass(frozen=True, kw_only=True)
class NotchPolicy:
    """Settings of :func:`place_notches`: the modal uncertainty and gain margin that decide
    whether a mode needs a notch, and the range, depth and bounds of the notches placed.

    Attributes
    ----------
    uncertainty : float
        Relative modal frequency uncertainty ``u`` in [0, 0.9) (0.2 = +-20 %).
    margin_db : float
        Gain-stabilisation margin ``m`` (dB) to reach.
    depth_db : float
        Centre depth of placed notches (dB), > margin.
    min_participation : float
        Modes with attitude participation below this on an axis are ignored there.
    min_freq_ratio : float
        No notch below this multiple of the crossover (phase cost).
    max_nyquist_fraction : float
        No notch above this fraction of the Nyquist frequency.
    max_notches : int
        Per axis.
    damping_scale : float
        The modal damping is taken as this fraction of its nominal value (in (0, 1]; 0.5:
        damping known to a factor of two, as the analysis package assumes by default).
    min_q, max_q : float
        Bounds on the quality factor of a placed notch (the module docstring says why),
        ``0 < min_q < max_q``.
    max_phase_cost_deg : float
        Phase lag (deg, in (0, 90)) the automatic notches of one axis may add together at
        the rigid-body crossover.
    """

    uncertainty: float = 0.2
    margin_db: float = 6.0
    depth_db: float = 20.0
    min_participation: float = 1e-4
    min_freq_ratio: float = 5.0
    max_nyquist_fraction: float = 0.8
    max_notches: int = 4
    damping_scale: float = 0.5
    min_q: float = 0.25
    max_q: float = 50.0
    max_phase_cost_deg: float = 10.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.uncertainty < 0.9:
            raise DesignError(f"notch uncertainty must be in [0, 0.9), got {self.uncertainty}")
        if not self.margin_db > 0.0 or not self.depth_db > self.margin_db:
            raise DesignError(
                f"need 0 < margin_db < depth_db, got {self.margin_db} and {self.depth_db}"
            )
        if not 0.0 < self.max_nyquist_fraction <= 1.0:
            raise DesignError(
                f"max_nyquist_fraction must be in (0, 1], got {self.max_nyquist_fraction}"
            )
        if not 0.0 < self.damping_scale <= 1.0:
            raise DesignError(f"damping_scale must be in (0, 1], got {self.damping_scale}")
        if self.max_notches < 0 or self.min_freq_ratio <= 0 or self.min_participation < 0:
            raise DesignError("max_notches, min_freq_ratio, min_participation must be >= 0")
        if not self.depth_db > _3DB:
            raise DesignError(
                f"depth_db must exceed 3 dB (a notch's Q is its -3 dB width), got {self.depth_db}"
            )
        if not 0.0 < self.min_q < self.max_q or not math.isfinite(self.max_q):
            raise DesignError(f"need 0 < min_q < max_q, got {self.min_q} and {self.max_q}")
        if not 0.0 < self.max_phase_cost_deg < 90.0:
            raise DesignError(
                f"max_phase_cost_deg must be in (0, 90), got {self.max_phase_cost_deg}"
            )


@dataclass(frozen=True, kw_only=True)
class ModeTreatment:
    """One (mode, axis) pair: what the placement found and did."""

    mode: int  #: index into the plant's coupled modes (0-based)
    axis: int
    freq_hz: float
    zeta: float
    participation: float
    peak_db_unfiltered: float  #: worst loop peak over the uncertainty, PD without filters
    peak_db: float  #: the same with the final filter chains
    action: ModeAction

    def to_dict(self) -> dict[str, object]:
        return {
            "mode": self.mode + 1,
            "axis": "xyz"[self.axis],
            "freq_hz": self.freq_hz,
            "zeta": self.zeta,
            "participation": self.participation,
            "peak_db_unfiltered": self.peak_db_unfiltered,
            "peak_db": self.peak_db,
            "action": self.action.value,
        }


@dataclass(frozen=True, kw_only=True)
class NotchPlacement:
    """Filter chains per torque axis and the per-mode table."""

    chains: tuple[FilterChain, FilterChain, FilterChain]
    treatments: tuple[ModeTreatment, ...]
    policy: NotchPolicy
    warnings: tuple[str, ...] = ()


_3DB = 10.0 * math.log10(2.0)
_N_CASES = 9  # dispersion cases over 1 -+ u (the analysis package's default)
_N_WINDOW = 31  # points over +-4 zeta around a moved resonance


class ModalLoop:
    """The loop at the plant input in modal form, ``M(jw) = diag(F) J_dec diag(C) G(jw)
    exp(-jw (delay + dt/2))``, from the coupled modes of the design plant.

    :meth:`matrix` evaluates ``M`` (optionally with one mode moved and its damping
    scaled), :meth:`loop_at_a_time` the loop of one torque axis with the others closed and
    :meth:`peak_db` the worst peak near a moved resonance (see the module docstring).

    Parameters
    ----------
    plant
        Design plant (its coupled modes are used).
    gains
        PD/PID gains.
    J_dec
        Decoupling inertia (3, 3).
    dt, delay
        Sample period and computational delay (s).
    """

    def __init__(
        self, plant: DesignPlant, gains: PdGains, *, J_dec: FloatArray, dt: float, delay: float
    ) -> None:
        m = plant.modes
        self.V = np.asarray(m.shapes[0:3, :], dtype=float)  # (3, n_modes)
        self.w = 2 * math.pi * np.asarray(m.freq_hz, dtype=float)
        self.zeta = np.where(m.rigid, 0.0, np.asarray(m.zeta, dtype=float))
        self.w = np.where(m.rigid, 0.0, self.w)
        self.gains, self.J_dec, self.dt, self.delay = gains, np.asarray(J_dec, float), dt, delay

    def matrix(
        self,
        w: FloatArray,
        chains: tuple[FilterChain, ...],
        *,
        mode: int | None = None,
        factor: float = 1.0,
        damping_scale: float = 1.0,
    ) -> NDArray[np.complex128]:
        """``M(jw)`` (len(w), 3, 3); ``mode`` moved to ``factor w_k``, damping scaled."""
        w = np.asarray(w, dtype=float)
        s = 1j * w[:, None]
        wk = self.w.copy()
        zk = self.zeta.copy()
        if mode is not None:
            wk[mode] *= factor
            zk[mode] *= damping_scale
        den = s * s + 2 * zk[None, :] * wk[None, :] * s + wk[None, :] ** 2
        G = np.einsum("im,fm,jm->fij", self.V, 1.0 / den, self.V)
        g = self.gains
        wn, ze = np.array(g.omega_n), np.array(g.zeta)
        C = wn**2 + 2 * ze * wn * s  # (nf, 3)
        if g.integral_ratio is not None:
            C = C + wn**3 / g.integral_ratio / s
        F = np.stack([ch.discrete_response(w / (2 * math.pi), self.dt) for ch in chains], axis=1)
        K = F[:, :, None] * self.J_dec[None, :, :] * C[:, None, :]
        lag = np.exp(-1j * w * (self.delay + 0.5 * self.dt))
        return np.asarray(K @ G * lag[:, None, None], dtype=complex)

    @staticmethod
    def loop_at_a_time(M: NDArray[np.complex128], i: int) -> NDArray[np.complex128]:
        """``l_i = M_ii - M_io (I + M_oo)^-1 M_oi`` for each frequency."""
        o = [j for j in range(3) if j != i]
        Moo = M[:, o][:, :, o]
        X = np.linalg.solve(np.eye(2)[None] + Moo, M[:, o, i][:, :, None])[:, :, 0]
        return np.asarray(M[:, i, i] - np.einsum("fj,fj->f", M[:, i, o], X), dtype=complex)

    def peak_db(
        self,
        mode: int,
        axis: int,
        chains: tuple[FilterChain, ...],
        *,
        factors: FloatArray,
        damping_scale: float,
    ) -> float:
        """Worst peak (dB) of ``|l_axis|`` near the moved resonance over ``factors``."""
        zw = max(self.zeta[mode] * damping_scale, 1e-3)
        worst = -math.inf
        nyq_w = math.pi / self.dt
        for f in factors:
            centre = f * self.w[mode]
            w = centre * (1.0 + 4.0 * zw * np.linspace(-1.0, 1.0, _N_WINDOW))
            w = w[(w > 0) & (w < nyq_w)]
            if w.size == 0:
                continue
            M = self.matrix(w, chains, mode=mode, factor=f, damping_scale=damping_scale)
            lmax = float(np.max(np.abs(self.loop_at_a_time(M, axis))))
            worst = max(worst, 20 * math.log10(max(lmax, 1e-300)))
        return worst


def modal_peak_db(
    plant: DesignPlant,
    mode: int,
    axis: int,
    gains: PdGains,
    chains: tuple[FilterChain, ...],
    *,
    J_dec: FloatArray,
    dt: float,
    delay: float,
    uncertainty: float,
    damping_scale: float = 1.0,
) -> float:
    """Worst loop peak (dB) of ``mode`` on torque ``axis`` over ``1 -+ uncertainty``."""
    loop = ModalLoop(plant, gains, J_dec=J_dec, dt=dt, delay=delay)
    factors = np.linspace(1 - uncertainty, 1 + uncertainty, _N_CASES) if uncertainty else [1.0]
    return loop.peak_db(
        mode, axis, chains, factors=np.asarray(factors), damping_scale=damping_scale
    )


def notch_lag_deg(notch: Notch, freq_hz: float, dt: float) -> float:
    """Phase lag (deg, positive for a lag) of the discrete (prewarped Tustin) ``notch`` at
    ``freq_hz``, by the closed form of the module docstring."""
    w0 = notch.omega0
    c = w0 / math.tan(w0 * dt / 2.0)
    w = c * math.tan(2.0 * math.pi * freq_hz * dt / 2.0)
    re = w0 * w0 - w * w
    lag = math.atan2(2 * notch.zeta_p * w0 * w, re) - math.atan2(2 * notch.zeta_z * w0 * w, re)
    return math.degrees(lag)


def bounded_zeta_p(
    freq_hz: float,
    r: float,
    *,
    crossover_hz: float,
    dt: float,
    min_q: float,
    max_q: float,
    max_lag_deg: float,
) -> tuple[float, float]:
    """The interval of pole damping ``zeta_p`` a notch at ``freq_hz`` with depth ratio
    ``r = zeta_z / zeta_p`` may have: its Q in ``[min_q, max_q]`` and its discrete lag at
    ``crossover_hz`` at most ``max_lag_deg`` (module docstring; ``max_lag_deg <= 0``: no
    room, the upper end is 0)."""
    k = 1.0 / (2.0 * math.sqrt(1.0 - 2.0 * r * r))  # zeta_p = k / Q (filters module)
    lo, hi = k / max_q, k / min_q
    if max_lag_deg <= 0.0:
        return lo, 0.0
    w0 = 2.0 * math.pi * freq_hz
    c = w0 / math.tan(w0 * dt / 2.0)
    w = c * math.tan(math.pi * crossover_hz * dt)
    if w >= w0:  # above the centre the notch leads: no lag to bound
        return lo, hi
    a = w0 * w / (w0 * w0 - w * w)
    t = math.tan(math.radians(max_lag_deg))
    disc = (1.0 - r) ** 2 - 4.0 * r * t * t
    if disc >= 0.0:
        hi = min(hi, t / (a * ((1.0 - r) + math.sqrt(disc))))
    return lo, hi


def place_notches(
    plant: DesignPlant,
    gains: PdGains,
    *,
    base: tuple[FilterChain, FilterChain, FilterChain],
    J_dec: FloatArray,
    dt: float,
    delay: float,
    crossover_hz: float,
    policy: NotchPolicy,
) -> NotchPlacement:
    """Add notches to the ``base`` chains (e.g. the roll-off), greedily, worst peak first.

    Each round picks the eligible (mode, axis) with the highest dispersed loop peak above
    ``-margin_db``, sizes a notch over its dispersion band (:func:`_sized_notch`) and adds it
    to that axis's chain; the treatment of every mode is then tabulated (the module
    docstring gives the rule and its bounds).
    """
    m = plant.modes
    u = policy.uncertainty
    nyq = 0.5 / dt
    loop = ModalLoop(plant, gains, J_dec=J_dec, dt=dt, delay=delay)
    factors = np.linspace(1 - u, 1 + u, _N_CASES) if u > 0 else np.array([1.0])
    chains = list(base)
    flex = plant.flexible_modes()

    def eligible(k: int, axis: int) -> bool:
        f = m.freq_hz[k]
        return bool(
            m.attitude_participation[k, axis] >= policy.min_participation
            and f * (1 - u) >= policy.min_freq_ratio * crossover_hz
            and f * (1 + u) < policy.max_nyquist_fraction * nyq
        )

    def peak(k: int, axis: int, fac: FloatArray) -> float:
        return loop.peak_db(k, axis, tuple(chains), factors=fac, damping_scale=policy.damping_scale)

    placed: dict[int, list[int]] = {0: [], 1: [], 2: []}
    tried: dict[int, list[int]] = {0: [], 1: [], 2: []}
    bounded: dict[tuple[int, int], Notch | None] = {}
    lag_left = [policy.max_phase_cost_deg] * 3
    edges = np.array([1 - u, 1 + u]) if u > 0 else np.array([0.98, 1.02])
    for _ in range(3 * policy.max_notches):
        candidates = [
            (axis, k)
            for axis in range(3)
            if len(placed[axis]) < policy.max_notches
            for k in flex
            if k not in tried[axis] and eligible(k, axis)
        ]
        pick = _worst_candidate(candidates, lambda k, axis: peak(k, axis, factors), policy)
        if pick is None:
            break
        k, axis = pick
        tried[axis].append(k)
        need = max(peak(k, axis, edges[:1]), peak(k, axis, edges[1:])) + policy.margin_db + 1.0
        band = (float(m.freq_hz[k] * edges[0]), float(m.freq_hz[k] * edges[1]))
        fitted, was_bounded = _sized_notch(
            band, need, lag_left[axis], policy=policy, crossover_hz=crossover_hz, dt=dt,
            label=_label(k),
        )  # fmt: skip
        if was_bounded:
            bounded[(k, axis)] = fitted
        if fitted is None:
            continue
        lag_left[axis] -= notch_lag_deg(fitted, crossover_hz, dt)
        chains[axis] = FilterChain(sections=chains[axis].sections + (fitted,))
        placed[axis].append(k)
    treatments, warnings = _treatments(
        plant, loop, policy, tuple(chains), factors, crossover_hz, placed, bounded
    )
    return NotchPlacement(
        chains=(chains[0], chains[1], chains[2]),
        treatments=treatments,
        policy=policy,
        warnings=warnings,
    )


def _worst_candidate(
    candidates: list[tuple[int, int]], peak: Callable[[int, int], float], policy: NotchPolicy
) -> tuple[int, int] | None:
    """``(mode, axis)`` of the highest peak above ``-margin_db`` (first of equals), or ``None``."""
    worst, pick = -math.inf, None
    for axis, k in candidates:
        pk = peak(k, axis)
        if pk + policy.margin_db > 0 and pk > worst:
            worst, pick = pk, (k, axis)
    return pick


def _sized_notch(
    band: tuple[float, float],
    need_db: float,
    lag_left_deg: float,
    *,
    policy: NotchPolicy,
    crossover_hz: float,
    dt: float,
    label: str,
) -> tuple[Notch | None, bool]:
    """The notch over ``band`` (Hz) attenuating its edges by ``need_db``, within the bounds.

    The pole damping is kept inside the Q bounds and the phase lag left at crossover
    (:func:`bounded_zeta_p`). Returns ``(notch, bounded)``: ``bounded`` when the upper bound
    narrowed the notch (or no damping satisfies both bounds); the narrowed notch is dropped
    (``None``) unless it still attenuates the lower band edge by at least 1 dB.
    """
    r = 0.0 if math.isinf(policy.depth_db) else 10.0 ** (-policy.depth_db / 20.0)
    notch = Notch.for_band(
        band[0],
        band[1],
        depth_db=policy.depth_db,
        edge_attenuation_db=min(max(need_db, 1.0), policy.depth_db - 1.0),
        label=label,
    )
    lo, hi = bounded_zeta_p(
        notch.freq_hz,
        r,
        crossover_hz=crossover_hz,
        dt=dt,
        min_q=policy.min_q,
        max_q=policy.max_q,
        max_lag_deg=lag_left_deg,
    )
    band_low_hz = band[0]
    if notch.zeta_p > hi or hi < lo:
        narrow = _with_zeta_p(notch, hi, r) if hi >= lo else None
        edge_db = -20 * math.log10(abs(complex(narrow.response(band_low_hz)))) if narrow else 0
        return (narrow if narrow is not None and edge_db >= 1.0 else None), True
    if notch.zeta_p < lo:
        return _with_zeta_p(notch, lo, r), False
    return notch, False


def _with_zeta_p(notch: Notch, zeta_p: float, r: float) -> Notch:
    return Notch.from_damping(notch.freq_hz, zeta_z=r * zeta_p, zeta_p=zeta_p, label=notch.label)


def _treatments(
    plant: DesignPlant,
    loop: ModalLoop,
    policy: NotchPolicy,
    chains: tuple[FilterChain, ...],
    factors: FloatArray,
    crossover_hz: float,
    placed: dict[int, list[int]],
    bounded: dict[tuple[int, int], Notch | None],
) -> tuple[tuple[ModeTreatment, ...], tuple[str, ...]]:
    """Every (mode, axis) pair's outcome with the final ``chains``, and a warning per mode a
    bounded notch left short of the target."""
    m = plant.modes
    u = policy.uncertainty
    nyq = 0.5 / loop.dt
    treatments, warnings = [], []
    bare = (FilterChain(), FilterChain(), FilterChain())
    for axis in range(3):
        for k in plant.flexible_modes():
            p = float(m.attitude_participation[k, axis])
            if p < policy.min_participation:
                continue
            f = float(m.freq_hz[k])
            ds = policy.damping_scale
            before = loop.peak_db(k, axis, bare, factors=factors, damping_scale=ds)
            after = loop.peak_db(k, axis, chains, factors=factors, damping_scale=ds)
            if after + policy.margin_db <= 0:
                action = ModeAction.NOTCHED if k in placed[axis] else ModeAction.GAIN_STABLE
            elif (k, axis) in bounded:
                action = ModeAction.BOUNDED
                warnings.append(
                    _bounded_warning(k, axis, f, policy, crossover_hz, after, bounded[(k, axis)])
                )
            elif f * (1 - u) < policy.min_freq_ratio * crossover_hz:
                action = ModeAction.PHASE
            elif f * (1 + u) >= policy.max_nyquist_fraction * nyq:
                action = ModeAction.ABOVE_RANGE
            else:
                action = ModeAction.UNRESOLVED
            treatments.append(
                ModeTreatment(
                    mode=k,
                    axis=axis,
                    freq_hz=f,
                    zeta=float(m.zeta[k]),
                    participation=p,
                    peak_db_unfiltered=before,
                    peak_db=after,
                    action=action,
                )
            )
    return tuple(treatments), tuple(warnings)


def _bounded_warning(
    k: int,
    axis: int,
    f: float,
    policy: NotchPolicy,
    crossover_hz: float,
    achieved_db: float,
    notch: Notch | None,
) -> str:
    what = (
        f"a Q {notch.q:.3g} notch at {notch.freq_hz:.4g} Hz"
        if notch is not None
        else "no notch (the bounded one would not attenuate 1 dB over the band)"
    )
    return (
        f"notch placement: mode {k + 1} ({f:.4g} Hz) on axis {'xyz'[axis]}: target loop peak "
        f"<= {-policy.margin_db:g} dB over +-{100 * policy.uncertainty:g} % not met within the "
        f"notch bounds (Q in [{policy.min_q:g}, {policy.max_q:g}], at most "
        f"{policy.max_phase_cost_deg:g} deg of notch lag per axis at the {crossover_hz:.4g} Hz "
        f"crossover): achieved {achieved_db:+.1f} dB with {what}"
    )


def _label(k: int) -> str:
    return f"mode {k + 1}"
