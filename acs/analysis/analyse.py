"""Full loop analysis: stability, margins at the plant input and output, flexible modes.

:func:`analyse_loop` is the one call the report and the regression check use. It

1. computes the closed-loop poles; an unstable (or marginally stable) closed loop gets a
   :class:`LoopAnalysis` with ``stability.stable = False``, a message naming the offending
   poles, and **no margins** (margins of an unstable loop mean nothing);
2. builds a grid per loop point from the open- and closed-loop poles and the plant channel
   zeros (:func:`acs.analysis.grid.frequency_grid`) and bisects it where any loop-at-a-time
   response still moves too fast (:func:`acs.analysis.grid.refine_grid`);
3. per channel (loop-at-a-time, the other loops closed): classical margins with every
   crossing, the disk margin, ``|S|`` and ``|T|`` peaks and bandwidth; per loop point: the
   multiloop disk margin and the ``sigma_max`` peaks of ``S`` and ``T``;
4. the stabilisation of every lightly damped plant mode (:mod:`acs.analysis.flexible`).

Bandwidths: ``bandwidth`` is where ``|S|`` first rises through ``1/sqrt(2)`` (-3 dB, the
frequency up to which feedback is effective); ``bandwidth_T`` is where ``|T|`` first falls
through ``1/sqrt(2)``. Both are refined by root finding.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.linalg as sla
from scipy.optimize import brentq

from acs.analysis.disk import (
    DiskMargin,
    io_disk_margin,
    multiloop_disk_margin,
    siso_disk_margin,
)
from acs.analysis.flexible import ModeStabilisation, ModeUncertainty, flexible_modes
from acs.analysis.freqresp import ComplexArray, FloatArray, PlantMode
from acs.analysis.grid import GridSpec, frequency_grid, refine_grid, to_continuous
from acs.analysis.loop import Feedback, FeedbackLoop, LoopPoint, Stability, loop_at_a_time
from acs.analysis.margins import ClassicalMargins, classical_margins, refine_minimum
from acs.analysis.results import Result, array_field

HALF_POWER = 1.0 / np.sqrt(2.0)


@dataclass(frozen=True, kw_only=True)
class AnalysisSettings:
    """What :func:`analyse_loop` computes and how.

    Attributes
    ----------
    grid : frequency-grid settings.
    skew : disk-margin skew ``sigma``.
    points : loop points analysed.
    flexible : mode uncertainty for the flexible-mode assessment (None: skip it).
    flexible_at : loop point of the flexible-mode assessment.
    zeta_max : modes with damping below this count as flexible.
    stability_tol : see :meth:`acs.analysis.loop.FeedbackLoop.stability`.
    phase_crossing_floor_db : phase crossings with ``|L|`` below this are not listed (gain
        margins beyond ``-floor``; ``-inf`` lists every one the grid brackets).
    """

    grid: GridSpec = field(default_factory=GridSpec)
    skew: float = 0.0
    points: tuple[LoopPoint, ...] = (LoopPoint.INPUT, LoopPoint.OUTPUT)
    flexible: ModeUncertainty | None = field(default_factory=ModeUncertainty)
    flexible_at: LoopPoint = LoopPoint.INPUT
    zeta_max: float = 0.3
    stability_tol: float = 1e-9
    phase_crossing_floor_db: float = -60.0


@dataclass(frozen=True, kw_only=True)
class ChannelAnalysis(Result):
    """One channel, loop-at-a-time (the other loops closed).

    Attributes
    ----------
    channel : signal name.
    classical : classical margins with every crossing.
    disk : disk margin of this loop alone.
    sensitivity_peak, complementary_peak : ``max |S|``, ``max |T|`` and their frequencies.
    bandwidth, bandwidth_T : rad/s (None if never reached on the grid).
    """

    channel: str
    classical: ClassicalMargins
    disk: DiskMargin
    sensitivity_peak: float
    sensitivity_peak_omega: float
    complementary_peak: float
    complementary_peak_omega: float
    bandwidth: float | None
    bandwidth_T: float | None

    def headline(self) -> str:
        return f"ChannelAnalysis {self.channel!r} (loop at a time)"

    def rows(self) -> list[tuple[str, str]]:
        return _margin_rows(self.classical) + [
            ("disk margin", f"{self.disk.alpha:.4g}"),
            ("peak |S|", f"{self.sensitivity_peak:.4g} at {_hz(self.sensitivity_peak_omega)}"),
        ]


def _hz(omega: float | None) -> str:
    return "-" if omega is None else f"{omega / (2 * np.pi):.4g} Hz"


def _margin_rows(c: ClassicalMargins) -> list[tuple[str, str]]:
    """Gain, phase, delay and modulus margin of one loop, with where they bind."""
    return [
        ("gain margin", f"{c.gain_margin_db:.4g} dB at {_hz(c.gain_margin_omega)}"),
        ("phase margin", f"{c.phase_margin_deg:.4g} deg at {_hz(c.phase_margin_omega)}"),
        ("delay margin", f"{c.delay_margin:.4g} s"),
        ("modulus margin", f"{c.modulus_margin:.4g} at {_hz(c.modulus_margin_omega)}"),
    ]


@dataclass(frozen=True, kw_only=True)
class LoopPointAnalysis(Result):
    """The loops broken at one point (plant input or output).

    Attributes
    ----------
    at : loop point.  channels : per-channel analyses.
    multiloop_disk : simultaneous, independent perturbations of all channels.
    sensitivity_peak, complementary_peak : ``max sigma_max(S)``, ``max sigma_max(T)``.
    omega, L, channel_L : the grid (rad/s), ``L(j omega)`` ``(nw, n, n)`` and the
        loop-at-a-time responses ``(nw, n)`` (plots; not exported).
    """

    at: LoopPoint
    channels: tuple[ChannelAnalysis, ...]
    multiloop_disk: DiskMargin
    sensitivity_peak: float
    sensitivity_peak_omega: float
    complementary_peak: float
    complementary_peak_omega: float
    omega: FloatArray = array_field()
    L: ComplexArray = array_field()
    channel_L: ComplexArray = array_field()

    def headline(self) -> str:
        return f"LoopPointAnalysis at the plant {self.at.value} ({len(self.channels)} channels)"

    def rows(self) -> list[tuple[str, str]]:
        out = [
            (
                c.channel,
                f"GM {c.classical.gain_margin_db:.3g} dB, PM {c.classical.phase_margin_deg:.3g} "
                f"deg, delay {c.classical.delay_margin:.3g} s, disk {c.disk.alpha:.3g}",
            )
            for c in self.channels
        ]
        return out + [("multiloop disk margin", f"{self.multiloop_disk.alpha:.4g}")]

    def channel(self, name: str) -> ChannelAnalysis:
        for c in self.channels:
            if c.channel == name:
                return c
        raise KeyError(f"no channel {name!r}; have {[c.channel for c in self.channels]}")


@dataclass(frozen=True, kw_only=True)
class LoopAnalysis(Result):
    """Everything :func:`analyse_loop` found. Margins are ``None`` when the loop is unstable.

    Attributes
    ----------
    name : loop label.  stability : closed-loop poles and verdict.  message : why margins are
    missing ("" when present).  dt : sample period (0: continuous).  delay : s.
    sampling : ``"zoh"`` if the plant was sampled here, else ``"none"``.
    feedback : sign convention.  actuators, sensors : channel names.
    plant_modes : lightly damped plant modes (for plots and the flexible assessment).
    input, output : per loop point (None if not requested or unstable).
    flexible : per-mode stabilisation (None if skipped or unstable).
    skew : the disk-margin skew used.
    io_disk : input-output disk margin, independent simultaneous perturbations of every
        plant input and output (:func:`acs.analysis.disk.io_disk_margin`); None unless both
        points are analysed.
    """

    name: str
    stability: Stability
    message: str
    dt: float
    delay: float
    sampling: str
    feedback: Feedback
    actuators: tuple[str, ...]
    sensors: tuple[str, ...]
    plant_modes: tuple[PlantMode, ...]
    input: LoopPointAnalysis | None
    output: LoopPointAnalysis | None
    flexible: tuple[ModeStabilisation, ...] | None
    skew: float
    io_disk: DiskMargin | None = None

    @property
    def margins_available(self) -> bool:
        return self.stability.stable

    def at(self, point: LoopPoint) -> LoopPointAnalysis:
        res = self.input if point is LoopPoint.INPUT else self.output
        if res is None:
            raise ValueError(
                f"loop {self.name!r}: no analysis at the plant {point.value}"
                + (f" ({self.message})" if self.message else "")
            )
        return res

    def headline(self) -> str:
        s = self.stability
        size = "largest |z|" if s.discrete else "largest Re s"
        verdict = "stable" if s.stable else "UNSTABLE"
        rate = f", sampled at {1 / self.dt:.4g} Hz" if self.dt else ", continuous"
        return (
            f"LoopAnalysis {self.name!r}: {verdict} ({size} {s.abscissa:.6g}){rate}, "
            f"delay {self.delay * 1e3:.4g} ms"
        )

    def rows(self) -> list[tuple[str, str]]:
        if not self.stability.stable:
            return [("margins", self.message or "none: the closed loop is unstable")]
        units = {"_db": " dB", "_deg": " deg", "_s": " s"}
        out = []
        for key, value in self.summary().items():
            unit = next((u for suffix, u in units.items() if key.endswith(suffix)), "")
            out.append((key, f"{value:.4g}{unit}"))
        return out

    def summary(self) -> dict[str, float]:
        """Worst case over channels of each margin, flat, every quantity "larger is better".

        Keys: ``<point>.gain_margin_db``, ``<point>.gain_reduction_margin_db`` (dB of gain
        *reduction* tolerated, >= 0), ``<point>.phase_margin_deg`` (``min |PM|``),
        ``<point>.delay_margin_s``, ``<point>.modulus_margin``, ``<point>.disk_margin``
        (loop-at-a-time), ``<point>.multiloop_disk_margin``, ``<point>.disk_gain_margin_db``,
        ``<point>.disk_phase_margin_deg``, and ``flexible.min_attenuation_db`` (gain-stabilised
        modes) / ``flexible.min_phase_margin_deg`` (phase-stabilised ones). Empty if unstable.
        """
        out: dict[str, float] = {}
        for pa in (self.input, self.output):
            if pa is None:
                continue
            p = pa.at.value
            cl = [c.classical for c in pa.channels]
            out[f"{p}.gain_margin_db"] = min(c.gain_margin_db for c in cl)
            out[f"{p}.gain_reduction_margin_db"] = min(-c.gain_reduction_margin_db for c in cl)
            out[f"{p}.phase_margin_deg"] = min(abs(c.phase_margin_deg) for c in cl)
            out[f"{p}.delay_margin_s"] = min(c.delay_margin for c in cl)
            out[f"{p}.modulus_margin"] = min(c.modulus_margin for c in cl)
            out[f"{p}.disk_margin"] = min(c.disk.alpha for c in pa.channels)
            out[f"{p}.disk_gain_margin_db"] = min(
                min(-c.disk.gain_margin_db[0], c.disk.gain_margin_db[1]) for c in pa.channels
            )
            out[f"{p}.disk_phase_margin_deg"] = min(c.disk.phase_margin_deg for c in pa.channels)
            out[f"{p}.multiloop_disk_margin"] = pa.multiloop_disk.alpha
        if self.flexible:
            gain = [m.attenuation_db for m in self.flexible if m.kind.value == "gain"]
            phase = [
                m.worst_phase_margin_deg
                for m in self.flexible
                if m.kind.value == "phase" and m.worst_phase_margin_deg is not None
            ]
            if gain:
                out["flexible.min_attenuation_db"] = min(gain)
            if phase:
                out["flexible.min_phase_margin_deg"] = min(phase)
        return out


def _features(loop: FeedbackLoop, stability: Stability) -> np.ndarray:
    """Poles and zeros (s plane) that the grid must resolve."""
    pts = [loop.P.all_poles, loop.K.all_poles, np.array(stability.poles, complex)]
    # Poles of each loop-at-a-time function: the loop with that channel open.
    for at in LoopPoint:
        for j in range(len(loop.channels(at))):
            pts.append(loop.partial_loop_poles(at, j))
    # Antiresonances: zeros of the diagonal plant channels (square part).
    A, B, C, D = (
        np.asarray(m, float) for m in (loop.plant.A, loop.plant.B, loop.plant.C, loop.plant.D)
    )
    n = A.shape[0]
    for j in range(min(B.shape[1], C.shape[0])):
        if n == 0 or n > 2000:
            break
        pencil_a = np.block([[A, B[:, [j]]], [C[[j], :], D[[j]][:, [j]]]])
        pencil_b = np.zeros_like(pencil_a)
        pencil_b[:n, :n] = np.eye(n)
        with np.errstate(all="ignore"):
            z = sla.eigvals(pencil_a, pencil_b)
        pts.append(z[np.isfinite(z)])
    s = np.concatenate(pts)
    return to_continuous(s, loop.dt) if loop.dt else s


def _safe_response(loop: FeedbackLoop, w: float, at: LoopPoint) -> ComplexArray | None:
    with np.errstate(all="ignore"):
        try:
            L = loop.loop_response(np.array([w]), at)
        except np.linalg.LinAlgError:
            return None
    return L if np.all(np.isfinite(L)) else None


def loop_grid(
    loop: FeedbackLoop, at: LoopPoint, features: np.ndarray, spec: GridSpec
) -> tuple[FloatArray, ComplexArray]:
    """Refined analysis grid at ``at`` and ``L`` on it (``omega = 0`` included if finite;
    points where ``L`` or a loop-at-a-time response is infinite are dropped)."""
    w0 = frequency_grid(features, spec=spec, dt=loop.dt)
    n = len(loop.channels(at))

    def watched(w: FloatArray) -> ComplexArray:
        with np.errstate(all="ignore"):  # omega = 0 on a rigid pole: dropped below
            L = loop.loop_response(w, at)
        cols = [loop_at_a_time(L, j) for j in range(n)] if n > 1 else [L[:, 0, 0]]
        return np.stack(cols, axis=1)

    w, _ = refine_grid(w0, watched, spec=spec)
    with np.errstate(all="ignore"):
        L = loop.loop_response(w, at)
        ok = np.all(np.isfinite(L), axis=(1, 2)) & np.all(
            np.isfinite(np.stack([loop_at_a_time(L, j) for j in range(n)], axis=1)), axis=1
        )
    w, L = w[ok], L[ok]  # points exactly on an undamped pole (of L or of an l_j)
    L0 = _safe_response(loop, 0.0, at)
    if L0 is not None:
        w = np.concatenate([[0.0], w])
        L = np.concatenate([L0, L])
    return w, L


def _first_crossing(
    g: FloatArray, omega: FloatArray, f: Callable[[float], float], rising: bool
) -> float | None:
    """First frequency where ``g - 1/sqrt(2)`` changes sign in the given direction."""
    d = g - HALF_POWER
    if rising:
        idx = np.flatnonzero((d[:-1] < 0) & (d[1:] >= 0))
    else:
        idx = np.flatnonzero((d[:-1] > 0) & (d[1:] <= 0))
    if not idx.size:
        return None
    i = int(idx[0])
    a, b = omega[i], omega[i + 1]
    if a == b:
        return float(a)
    return float(brentq(lambda x: f(x) - HALF_POWER, a, b, xtol=1e-14 * b, rtol=1e-15))


def _channel(
    loop: FeedbackLoop,
    at: LoopPoint,
    j: int,
    omega: FloatArray,
    lj: ComplexArray,
    settings: AnalysisSettings,
) -> ChannelAnalysis:
    name = loop.channels(at)[j]
    label = f"{at.value}/{name}"

    def f(w: FloatArray) -> ComplexArray:
        return loop_at_a_time(loop.loop_response(w, at), j)

    cm = classical_margins(
        f,
        omega,
        name=label,
        dt=loop.dt,
        l_inf=_limit(loop, at, j),
        floor_db=settings.phase_crossing_floor_db,
    )
    dm = siso_disk_margin(f, omega, skew=settings.skew, name=label, channel=name)
    with np.errstate(divide="ignore", invalid="ignore"):
        S = np.abs(1.0 / (1.0 + lj))
        T = np.abs(lj / (1.0 + lj))
    T = np.where(np.isfinite(T), T, 1.0)

    def s_of(x: float) -> float:
        return float(abs(1.0 / (1.0 + f(np.array([x]))[0])))

    def t_of(x: float) -> float:
        v = f(np.array([x]))[0]
        return float(abs(v / (1.0 + v)))

    tp, tp_w = refine_minimum(lambda x: -t_of(x), omega, -T)
    return ChannelAnalysis(
        channel=name,
        classical=cm,
        disk=dm,
        sensitivity_peak=1.0 / cm.modulus_margin,
        sensitivity_peak_omega=cm.modulus_margin_omega,
        complementary_peak=-tp,
        complementary_peak_omega=tp_w,
        bandwidth=_first_crossing(S, omega, s_of, rising=True),
        bandwidth_T=_first_crossing(T, omega, t_of, rising=False),
    )


def _limit(loop: FeedbackLoop, at: LoopPoint, j: int) -> complex | None:
    """Loop-at-a-time ``l_j(j inf)`` of a continuous loop from the feedthroughs (None when
    sampled, or when a delay makes a nonzero limit spin in phase)."""
    if loop.dt:
        return None
    Dp = np.asarray(loop.P.D, complex)
    Dk = np.asarray(loop.K.D, complex)
    L = (Dk @ Dp if at is LoopPoint.INPUT else Dp @ Dk)[None] * -loop.sign
    if loop.delay and np.any(L != 0):
        return None
    return complex(loop_at_a_time(L, j)[0])


def _sigma_peak(
    loop: FeedbackLoop, at: LoopPoint, omega: FloatArray, L: ComplexArray, which: str
) -> tuple[float, float]:
    n = L.shape[1]
    eye = np.eye(n)

    def mat(Lw: np.ndarray) -> np.ndarray:
        S = np.linalg.inv(eye[None] + Lw)
        return S if which == "S" else eye[None] - S

    v = np.linalg.svd(mat(L), compute_uv=False)[:, 0]
    neg, w = refine_minimum(
        lambda x: (
            -float(
                np.linalg.svd(mat(loop.loop_response(np.array([x]), at)), compute_uv=False)[0, 0]
            )
        ),
        omega,
        -v,
    )
    return -neg, w


def analyse_point(
    loop: FeedbackLoop, at: LoopPoint, *, settings: AnalysisSettings, features: np.ndarray
) -> LoopPointAnalysis:
    """Margins of the loops broken at ``at`` (the closed loop must be stable)."""
    omega, L = loop_grid(loop, at, features, settings.grid)
    n = L.shape[1]
    chans = np.stack([loop_at_a_time(L, j) for j in range(n)], axis=1)
    channels = tuple(_channel(loop, at, j, omega, chans[:, j], settings) for j in range(n))
    mdm = multiloop_disk_margin(
        lambda w: loop.loop_response(w, at),
        omega,
        skew=settings.skew,
        name=at.value,
        channels=loop.channels(at),
    )
    sp, sp_w = _sigma_peak(loop, at, omega, L, "S")
    tp, tp_w = _sigma_peak(loop, at, omega, L, "T")
    return LoopPointAnalysis(
        at=at,
        channels=channels,
        multiloop_disk=mdm,
        sensitivity_peak=sp,
        sensitivity_peak_omega=sp_w,
        complementary_peak=tp,
        complementary_peak_omega=tp_w,
        omega=omega,
        L=L,
        channel_L=chans,
    )


def bare_analysis(loop: FeedbackLoop, settings: AnalysisSettings) -> LoopAnalysis:
    """The loop's stability and plant modes with no margins yet: what every analysis of
    ``loop`` starts from (:func:`analyse_loop`, the campaign's partial analysis)."""
    return LoopAnalysis(
        name=loop.name,
        stability=loop.stability(tol=settings.stability_tol),
        message="",
        dt=loop.dt,
        delay=loop.delay,
        sampling=loop.sampling,
        feedback=loop.feedback,
        actuators=loop.actuators,
        sensors=loop.sensors,
        plant_modes=loop.modes(zeta_max=settings.zeta_max),
        input=None,
        output=None,
        flexible=None,
        skew=settings.skew,
    )


def analyse_loop(loop: FeedbackLoop, *, settings: AnalysisSettings | None = None) -> LoopAnalysis:
    """Analyse ``loop`` (see the module docstring); no margins if the closed loop is unstable."""
    settings = settings or AnalysisSettings()
    base = bare_analysis(loop, settings)
    stab, modes = base.stability, base.plant_modes
    if not stab.stable:
        worst = ", ".join(f"{p.real:.4g}{p.imag:+.4g}j" for p in stab.unstable_poles[:6])
        more = len(stab.unstable_poles) - 6
        msg = (
            f"closed loop unstable: {len(stab.unstable_poles)} pole(s) "
            f"{'outside the unit circle' if stab.discrete else 'with Re(s) >= 0'}: {worst}"
            + (f" (+{more} more)" if more > 0 else "")
            + "; no margins reported"
        )
        return replace(base, message=msg)
    feats = _features(loop, stab)
    res = {p: analyse_point(loop, p, settings=settings, features=feats) for p in settings.points}
    flex = (
        flexible_modes(loop, at=settings.flexible_at, uncertainty=settings.flexible, modes=modes)
        if settings.flexible is not None
        else None
    )
    return replace(
        base,
        input=res.get(LoopPoint.INPUT),
        output=res.get(LoopPoint.OUTPUT),
        flexible=flex,
        io_disk=_io_disk(loop, res, settings.skew),
    )


def _io_disk(
    loop: FeedbackLoop, res: dict[LoopPoint, LoopPointAnalysis], skew: float
) -> DiskMargin | None:
    """The input-output disk margin on the union of both points' grids (None unless both
    points were analysed)."""
    if LoopPoint.INPUT not in res or LoopPoint.OUTPUT not in res:
        return None

    def pk(w: FloatArray) -> tuple[ComplexArray, ComplexArray]:
        P, K = loop.responses(w)
        return P, -loop.sign * K  # the loop closes as u = -K y

    w = np.union1d(res[LoopPoint.INPUT].omega, res[LoopPoint.OUTPUT].omega)
    channels = loop.channels(LoopPoint.INPUT) + loop.channels(LoopPoint.OUTPUT)
    return io_disk_margin(pk, w, skew=skew, name="io", channels=channels)


__all__ = [
    "AnalysisSettings",
    "ChannelAnalysis",
    "LoopAnalysis",
    "LoopPointAnalysis",
    "analyse_loop",
    "analyse_point",
    "loop_grid",
]
