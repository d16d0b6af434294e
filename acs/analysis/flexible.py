"""Flexible-mode stabilisation: is each kept mode gain- or phase-stabilised, and by how much?

For a mode at ``w_m`` with damping ``zeta_m`` the plant's pole pair is moved over the stated
uncertainty (frequency ``w_m (1 + delta)``, ``|delta| <= freq_uncertainty``, damping over
``zeta_range``; :meth:`acs.analysis.freqresp.ModalResponse.with_pole`, mode shape fixed) and,
for every case, the loop-at-a-time loop gain of every channel is scanned over a window around
the moved mode:

* the **peak** of ``|l|`` at the moved mode's resonance (the largest local maximum within
  ``5 zeta w`` of it, refined; ``|l(j w_d)|`` if the mode shows no peak): below 0 dB the mode
  is *gain-stabilised* with attenuation ``-peak`` dB;
* otherwise it is *phase-stabilised*: the 0 dB crossings in the window (refined by root
  finding) carry its phase margins, and the smallest ``|PM|`` over all cases is reported.
  A mode with ``|l| > 1`` across the whole window (inside the bandwidth) has no local
  crossing: ``worst_phase_margin_deg`` is then ``None`` and the global margins apply.

The worst case (largest peak, or smallest phase margin when phase-stabilised) is named with
its frequency factor, damping and channel. This is a frequency-domain assessment of each mode
in isolation; closed-loop stability of dispersed plants is the business of the robustness
sweeps (:mod:`acs.analysis.sweep`), which rebuild the plant.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import minimize_scalar

from acs.analysis.freqresp import FloatArray, PlantMode
from acs.analysis.grid import GridSpec, mode_cluster
from acs.analysis.loop import (
    FeedbackLoop,
    LoopPoint,
    PlantEvaluator,
    loop_at_a_time,
)
from acs.analysis.margins import gain_crossings
from acs.analysis.results import Result
from acs.analysis.sampling import folded_frequency
from acs.errors import AcsInputError


class Stabilisation(enum.Enum):
    GAIN = "gain"
    PHASE = "phase"


@dataclass(frozen=True, kw_only=True)
class ModeUncertainty:
    """Uncertainty over which each mode is assessed.

    Attributes
    ----------
    freq_uncertainty : relative frequency dispersion ``+-`` (0.2 = +-20 %).
    zeta_range : absolute damping range ``(lo, hi)``; ``None`` uses ``zeta_scale`` times the
        nominal damping.
    zeta_scale : ``(lo, hi)`` factors on the nominal damping when ``zeta_range`` is None.
    n_freq, n_zeta : cases per axis of the uncertainty grid (ends included); ``n_freq = 1``
        is the nominal frequency, ``n_zeta = 1`` the lower end of the damping range.
    window : half-width of the scanned window, relative to the moved mode frequency.
    """

    freq_uncertainty: float = 0.2
    zeta_range: tuple[float, float] | None = None
    zeta_scale: tuple[float, float] = (0.5, 1.0)
    n_freq: int = 9
    n_zeta: int = 3
    window: float = 0.1

    def __post_init__(self) -> None:
        u = float(self.freq_uncertainty)
        if not 0.0 <= u < 1.0:
            raise AcsInputError(f"freq_uncertainty must be in [0, 1), got {self.freq_uncertainty}")
        for name in ("zeta_range", "zeta_scale"):
            r = getattr(self, name)
            if r is None:
                continue
            lo, hi = (float(x) for x in r)
            if not (0.0 <= lo <= hi) or (name == "zeta_range" and hi >= 1.0):
                raise AcsInputError(f"{name} must be 0 <= lo <= hi (< 1 for damping), got {r}")
        for name in ("n_freq", "n_zeta"):
            v = getattr(self, name)
            if int(v) != v or v < 1:
                raise AcsInputError(f"{name} must be an integer >= 1, got {v!r}")
        if not 0.0 < float(self.window) < 1.0:
            raise AcsInputError(f"window must be in (0, 1), got {self.window}")

    def damping(self, zeta: float) -> tuple[float, float]:
        if self.zeta_range is not None:
            return float(self.zeta_range[0]), float(self.zeta_range[1])
        return zeta * self.zeta_scale[0], zeta * self.zeta_scale[1]


@dataclass(frozen=True, kw_only=True)
class ModeCase(Result):
    """One uncertainty case of one mode, in its worst channel.

    Attributes
    ----------
    freq_scale : ``1 + delta``.  zeta : damping ratio of the case.
    channel : loop channel with the largest peak.
    peak_omega : rad/s.  peak_db : ``20 log10 max |l|`` in the window.
    phase_deg : ``arg l`` at the peak.
    phase_margin_deg : smallest ``|PM|`` of the window's 0 dB crossings (None if none).
    natural_omega : rad/s — the case's natural frequency of the mode (physical; the
        ``log(z)/dt`` image for a discrete plant); ``peak_omega`` is where it shows.
    background_db : ``20 log10 |l0|`` at ``peak_omega``, ``l0`` the same channel's loop with
        this mode's pole pair removed (the rigid body and the other modes); NaN when the
        mode is not a physical one. Above 0 dB the mode shows *inside the bandwidth* (an
        alias swept through DC, say), and ``peak_db`` is mostly this background, not a
        resonance of the mode.
    modal_db : ``20 log10 |l - l0|`` at ``peak_omega``: the mode's own contribution to the
        loop gain there (NaN when not physical).
    """

    freq_scale: float
    zeta: float
    channel: str
    peak_omega: float
    peak_db: float
    phase_deg: float
    phase_margin_deg: float | None
    natural_omega: float = float("nan")
    background_db: float = float("nan")
    modal_db: float = float("nan")

    @property
    def in_band(self) -> bool:
        """The loop without the mode is above 0 dB where the mode peaks: the mode shows
        inside the bandwidth and its "peak" is the loop's own gain there."""
        return bool(self.background_db > 0.0)


@dataclass(frozen=True, kw_only=True)
class ModeStabilisation(Result):
    """Stabilisation of one flexible mode over its uncertainty.

    Attributes
    ----------
    mode : the plant mode (name, nominal frequency and damping).
    at : loop point of the channels scanned.
    nominal : the nominal case.
    kind : gain- or phase-stabilised (worst case over the uncertainty).
    worst_peak_db : the largest peak over all cases and channels.
    attenuation_db : ``-worst_peak_db`` (> 0 when gain-stabilised).
    worst_phase_margin_deg : phase-stabilised only: smallest ``|PM|`` over the cases.
    worst_case : the case that decides (largest peak, or smallest phase margin).
    freq_uncertainty, zeta_range : the uncertainty assessed.
    peak_phase_margin_deg : the smallest distance over the cases of ``arg l`` at the peak
        from -180 deg: the phase margin the mode would have if its peak reached 0 dB (what
        a mode gain-stabilised by less than the required attenuation has to show).
    peak_case : the case of ``worst_peak_db`` (its ``background_db``/``modal_db`` tell a
        resonance above the loop from a mode that shows inside the bandwidth).
    """

    mode: PlantMode
    at: LoopPoint
    nominal: ModeCase
    kind: Stabilisation
    worst_peak_db: float
    attenuation_db: float
    worst_phase_margin_deg: float | None
    worst_case: ModeCase
    freq_uncertainty: float
    zeta_range: tuple[float, float]
    peak_phase_margin_deg: float = float("nan")
    peak_case: ModeCase | None = None

    @property
    def in_band(self) -> bool:
        """The worst peak lies inside the bandwidth (:attr:`ModeCase.in_band`): the mode is
        not phase-stabilised at a resonance of its own; the rigid-body margins apply."""
        return self.peak_case is not None and self.peak_case.in_band

    def headline(self) -> str:
        m = self.mode
        alias = f", aliased: shows at {m.folded_omega / (2 * math.pi):.4g} Hz" if m.aliased else ""
        return (
            f"ModeStabilisation {m.name!r} ({m.omega / (2 * math.pi):.4g} Hz, zeta {m.zeta:.3g}"
            f"{alias}): {self.kind.value}-stabilised at the plant {self.at.value}"
        )

    def rows(self) -> list[tuple[str, str]]:
        out = [
            (
                "worst peak",
                f"{self.worst_peak_db:.4g} dB (attenuation {self.attenuation_db:.4g} dB)",
            ),
            ("peak phase margin", f"{self.peak_phase_margin_deg:.4g} deg"),
            (
                "uncertainty",
                f"frequency +-{100 * self.freq_uncertainty:g} %, zeta "
                f"{self.zeta_range[0]:.3g}..{self.zeta_range[1]:.3g}",
            ),
        ]
        if self.worst_phase_margin_deg is not None:
            out.insert(1, ("worst phase margin", f"{self.worst_phase_margin_deg:.4g} deg"))
        return out


def _folded(loop: FeedbackLoop, s: complex) -> complex:
    """The continuous pole ``s`` as it shows in the loop: folded into ``[0, pi/dt]`` when
    sampled (same decay rate), unchanged in a continuous loop."""
    if not loop.dt:
        return complex(s)
    return complex(s.real, float(folded_frequency(abs(s.imag), loop.dt)))


def _window(loop: FeedbackLoop, s: complex, window: float) -> FloatArray:
    """Frequencies (rad/s) around the mode ``s`` (folded): a log grid over ``+-window`` and a
    cluster in its half-power band (:func:`acs.analysis.grid.mode_cluster`)."""
    wd = abs(s.imag)
    lo, hi = wd / (1 + window), wd * (1 + window)
    if loop.dt:
        hi = min(hi, np.pi / loop.dt)
    parts = [np.geomspace(lo, hi, 201), mode_cluster(s, GridSpec(points_per_bandwidth=12))]
    w = np.unique(np.concatenate(parts))
    w = w[(w >= lo) & (w <= hi)]
    return w[np.concatenate([[True], np.diff(w) > 1e-12 * w[1:]])]


def _all_moved(
    loop: FeedbackLoop,
    mode: PlantMode,
    pole: complex,
    others: tuple[PlantMode, ...],
    k: float,
    zeta: float,
) -> dict[int, complex]:
    """Poles of the case: ``mode`` at ``pole``, and every other physical mode moved by the
    same frequency factor and damping factor (a model's frequency error is common to its
    modes: they keep their order and spacing, as in a relinearised plant)."""
    c = zeta / mode.zeta if mode.zeta > 0 else 1.0
    out = {mode.index: complex(pole)}
    for m in others:
        if m.index != mode.index:
            out[m.index] = _moved_pole(loop, m, k, m.zeta * c)
    return out


def _case(
    loop: FeedbackLoop,
    at: LoopPoint,
    mode: PlantMode,
    pole: complex | None,
    window: float,
    freq_scale: float,
    zeta: float,
    others: tuple[PlantMode, ...] = (),
) -> ModeCase:
    """One uncertainty case: the mode (index into the loop's physical or sampled plant)
    moved to ``pole`` (``None``: nominal; s plane when physical, else the plant's own plane),
    the ``others`` (physical) moved by the same factors, and the mode's worst channel's peak
    and local phase margins."""
    if mode.physical:
        s_phys = loop.Pc.poles[mode.index] if pole is None else pole  # type: ignore[union-attr]
        s = _folded(loop, complex(s_phys))
        plant = (
            None
            if pole is None
            else loop.moved_modes(_all_moved(loop, mode, pole, others, freq_scale, zeta))
        )
    else:
        p = loop.P.poles[mode.index] if pole is None else pole
        s = p if not loop.dt else np.log(p) / loop.dt
        plant = None if pole is None else loop.P.with_pole(mode.index, pole)
    w = _window(loop, s, window)
    Lw = loop.loop_response(w, at, plant=plant)
    per_channel = []
    for j, name in enumerate(loop.channels(at)):
        lj = loop_at_a_time(Lw, j)

        def f(x: np.ndarray, j: int = j) -> np.ndarray:
            return loop_at_a_time(loop.loop_response(x, at, plant=plant), j)

        w_pk, peak = _resonance_peak(w, np.abs(lj), s)
        l_pk = complex(lj[int(np.argmin(np.abs(w - w_pk)))])  # phase: nearest grid point
        pm = min((abs(c.phase_margin_deg) for c in gain_crossings(f, w, lj)), default=None)
        per_channel.append(
            ModeCase(
                freq_scale=freq_scale,
                zeta=zeta,
                channel=name,
                peak_omega=w_pk,
                peak_db=float(20 * np.log10(peak)) if peak > 0 else float("-inf"),
                phase_deg=float(np.degrees(np.angle(l_pk))),
                phase_margin_deg=pm,
            )
        )
    j_best = max(range(len(per_channel)), key=lambda j: per_channel[j].peak_db)
    best = per_channel[j_best]
    if mode.physical:
        best = _with_background(loop, at, mode, pole, plant, j_best, best)
    pms = [c.phase_margin_deg for c in per_channel if c.phase_margin_deg is not None]
    return _with_pm(best, min(pms) if pms else None)


def _with_background(
    loop: FeedbackLoop,
    at: LoopPoint,
    mode: PlantMode,
    pole: complex | None,
    plant: PlantEvaluator | None,
    channel: int,
    c: ModeCase,
) -> ModeCase:
    """``c`` with the loop gain without the mode, and the mode's own share, at its peak.

    ``L = L0 + dL``, ``dL`` the loop through the mode's pole pair alone
    (:meth:`FeedbackLoop.mode_image`, delays included): ``l0`` is the loop-at-a-time of
    ``L0`` and the share ``l - l0`` is formed from ``dL`` directly
    (:func:`_loop_at_a_time_change`), so that a share 1e-10 of a +100 dB background is not
    lost to cancellation."""
    w = np.array([c.peak_omega])
    Pw, Kw = loop.responses(w, plant=plant)
    dP = loop.mode_image(mode.index, w, pole=pole)
    L, dL = (Kw @ Pw, Kw @ dP) if at is LoopPoint.INPUT else (Pw @ Kw, dP @ Kw)
    L, dL = -loop.sign * L, -loop.sign * dL  # as FeedbackLoop.loop_response
    L0 = L - dL
    l0 = loop_at_a_time(L0, channel)[0]
    share = _loop_at_a_time_change(L0[0], dL[0], channel)

    def db(x: complex) -> float:
        return float(20 * np.log10(abs(x))) if abs(x) > 0 else float("-inf")

    return replace(c, background_db=db(l0), modal_db=db(share))


def _loop_at_a_time_change(L0: np.ndarray, dL: np.ndarray, i: int) -> complex:
    """``l_i(L0 + dL) - l_i(L0)`` exactly, each term proportional to ``dL``
    (:func:`acs.analysis.loop.loop_at_a_time`: ``l_i = L_ii - L_ir (I + L_rr)^-1 L_ri``):
    ``dL_ii - dL_ir A^-1 L_ri - L0_ir A^-1 dL_ri + L0_ir A^-1 dL_rr A0^-1 L0_ri`` with
    ``A = I + L_rr``, ``A0 = I + L0_rr``."""
    if L0.shape[0] == 1:
        return complex(dL[0, 0])
    r = [j for j in range(L0.shape[0]) if j != i]
    L = L0 + dL
    eye = np.eye(len(r))
    A, A0 = eye + L[np.ix_(r, r)], eye + L0[np.ix_(r, r)]
    y0 = L0[i, r] @ np.linalg.inv(A)  # L0_ir A^-1
    out = dL[i, i] - dL[i, r] @ np.linalg.solve(A, L[r, i]) - y0 @ dL[r, i]
    return complex(out + y0 @ dL[np.ix_(r, r)] @ np.linalg.solve(A0, L0[r, i]))


def _with_pm(c: ModeCase, pm: float | None) -> ModeCase:
    return replace(c, phase_margin_deg=pm)


def _resonance_peak(w: np.ndarray, mag: np.ndarray, s: complex) -> tuple[float, float]:
    """Loop gain at the resonance of the mode with pole ``s``: the largest local maximum of
    ``mag`` within ``max(5 sigma, 0.5 %)`` of ``w_d`` (the background slope shifts the peak by
    less than that), refined by a parabola through the three grid points around it in
    ``(log w, log mag)`` (the cluster puts >= 12 points in the half-power band, so this is
    accurate to well below 0.01 dB); ``|l(j w_d)|`` when the mode shows no peak."""
    wd, sigma = abs(s.imag), abs(s.real)
    near = np.abs(w - wd) <= max(5.0 * sigma, 5e-3 * wd)
    inner = np.zeros_like(near)
    inner[1:-1] = (mag[1:-1] >= mag[:-2]) & (mag[1:-1] >= mag[2:])
    cand = np.flatnonzero(near & inner)
    if not cand.size:
        return wd, float(np.interp(wd, w, mag))
    i = int(cand[np.argmax(mag[cand])])
    if np.all(mag[i - 1 : i + 2] > 0) and w[i - 1] < w[i] < w[i + 1]:
        x = np.log(w[i - 1 : i + 2])
        y = np.log(mag[i - 1 : i + 2])
        h0, h2 = x[0] - x[1], x[2] - x[1]
        a = ((y[2] - y[1]) / h2 - (y[0] - y[1]) / h0) / (h2 - h0)
        b = (y[2] - y[1]) / h2 - a * h2
        if a < 0:
            t = -b / (2 * a)
            if h0 <= t <= h2:
                return float(w[i] * np.exp(t)), float(np.exp(y[1] - b * b / (4 * a)))
    return float(w[i]), float(mag[i])


def dispersed_mode(mode: PlantMode, freq_scale: float, zeta: float) -> tuple[float, float]:
    """Natural frequency (rad/s) and damping ratio of ``mode`` when the frequencies its
    dispersion scales are multiplied by ``freq_scale`` and its damping ratio moved to
    ``zeta`` (nominal damping times the damping factor ``zeta / mode.zeta``). With shares
    ``e_K``, ``e_D`` (:class:`acs.analysis.freqresp.PlantMode`), to first order in the mode
    shape (Rayleigh quotient): ``omega'^2 = omega^2 (1 + (k^2 - 1) e_K)`` and
    ``2 zeta' omega' = 2 zeta omega (1 + (k c - 1) e_D)``, ``c`` the damping factor; with
    shares 1 simply ``(k omega, zeta)``."""
    k, e_k, e_d = float(freq_scale), mode.stiffness_share, mode.damping_share
    w = mode.omega * np.sqrt(1.0 + (k * k - 1.0) * e_k)
    if mode.zeta <= 0.0:
        return float(w), float(zeta)
    c = zeta / mode.zeta
    return float(w), float(mode.zeta * mode.omega * (1.0 + (k * c - 1.0) * e_d) / w)


def _moved_pole(loop: FeedbackLoop, mode: PlantMode, freq_scale: float, zeta: float) -> complex:
    """The mode's pole under dispersion (:func:`dispersed_mode`): in the s plane for a
    physical mode, in the plant's own plane (``z`` when discrete) otherwise."""
    omega, zeta = dispersed_mode(mode, freq_scale, zeta)
    if mode.physical:
        return complex(-zeta * omega, omega * np.sqrt(1.0 - zeta * zeta))
    return loop.P.pole_from_mode(omega, zeta)


def mode_stabilisation(
    loop: FeedbackLoop,
    mode: PlantMode,
    *,
    at: LoopPoint = LoopPoint.INPUT,
    uncertainty: ModeUncertainty | None = None,
    others: tuple[PlantMode, ...] = (),
) -> ModeStabilisation:
    """Assess one plant mode of ``loop`` over ``uncertainty`` (see the module docstring);
    ``others``: the physical modes that move with it (every case scales them by the same
    frequency and damping factors)."""
    unc = uncertainty or ModeUncertainty()
    zlo, zhi = unc.damping(mode.zeta)
    u = unc.freq_uncertainty
    scales = np.linspace(1 - u, 1 + u, unc.n_freq) if unc.n_freq > 1 else np.array([1.0])
    # one damping case: the lower end of the stated range (the least damping, the highest
    # resonance), never the nominal damping when the range excludes it
    zetas = np.linspace(zlo, zhi, unc.n_zeta) if unc.n_zeta > 1 else np.array([zlo])

    def case(k: float, z: float) -> ModeCase:
        pole = _moved_pole(loop, mode, k, z)
        c = _case(loop, at, mode, pole, unc.window, k, z, others)
        return replace(c, natural_omega=dispersed_mode(mode, k, z)[0])

    nominal = replace(
        _case(loop, at, mode, None, unc.window, 1.0, mode.zeta), natural_omega=mode.omega
    )
    cases = [nominal] + [case(float(k), float(z)) for k in scales for z in zetas]
    worst_peak = max(cases, key=lambda c: c.peak_db)
    if unc.n_freq > 1 and u > 0.0:
        worst_peak = max(worst_peak, _refine(case, worst_peak, scales), key=lambda c: c.peak_db)
        cases.append(worst_peak)
    if worst_peak.peak_db < 0.0:
        kind, decisive, pm = Stabilisation.GAIN, worst_peak, None
    else:
        kind = Stabilisation.PHASE
        with_pm = [c for c in cases if c.phase_margin_deg is not None]
        if with_pm:
            decisive = min(with_pm, key=lambda c: c.phase_margin_deg)  # type: ignore[arg-type,return-value]
            pm = decisive.phase_margin_deg
        else:
            decisive, pm = worst_peak, None
    return ModeStabilisation(
        mode=mode,
        at=at,
        nominal=nominal,
        kind=kind,
        worst_peak_db=worst_peak.peak_db,
        attenuation_db=-worst_peak.peak_db,
        worst_phase_margin_deg=pm,
        worst_case=decisive,
        freq_uncertainty=unc.freq_uncertainty,
        zeta_range=(zlo, zhi),
        peak_phase_margin_deg=min(abs(180.0 - abs(c.phase_deg)) for c in cases),
        peak_case=worst_peak,
    )


def _refine(
    case: Callable[[float, float], ModeCase], worst: ModeCase, scales: FloatArray
) -> ModeCase:
    """The largest peak near the worst grid case: a bounded scalar search of the frequency
    factor over the grid cells either side of it (damping fixed at the worst case's), so
    that the worst case does not depend on the grid spacing (the peak varies fast with the
    factor when the moving mode slides along a notch flank)."""
    k0 = worst.freq_scale
    i = int(np.argmin(np.abs(scales - k0)))
    lo, hi = scales[max(i - 1, 0)], scales[min(i + 1, scales.size - 1)]
    if not hi > lo:
        return worst
    seen: dict[float, ModeCase] = {}

    def neg_peak(k: float) -> float:
        seen[k] = c = case(float(k), worst.zeta)
        return -c.peak_db if np.isfinite(c.peak_db) else np.inf

    minimize_scalar(neg_peak, bounds=(lo, hi), method="bounded", options={"xatol": 1e-4})
    return max([worst, *seen.values()], key=lambda c: c.peak_db)


def flexible_modes(
    loop: FeedbackLoop,
    *,
    at: LoopPoint = LoopPoint.INPUT,
    uncertainty: ModeUncertainty | None = None,
    modes: tuple[PlantMode, ...] | None = None,
    zeta_max: float = 0.3,
) -> tuple[ModeStabilisation, ...]:
    """:func:`mode_stabilisation` of every lightly damped plant mode (or of ``modes``)."""
    ms = modes if modes is not None else loop.modes(zeta_max=zeta_max)
    together = tuple(m for m in ms if m.physical)
    return tuple(
        mode_stabilisation(loop, m, at=at, uncertainty=uncertainty, others=together) for m in ms
    )


__all__ = [
    "ModeCase",
    "ModeStabilisation",
    "ModeUncertainty",
    "Stabilisation",
    "dispersed_mode",
    "flexible_modes",
    "mode_stabilisation",
]
