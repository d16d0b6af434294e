"""Classical margins of a SISO loop: every crossing, refined by root finding.

The loop is given as a vectorised function ``l(omega) -> L(j omega)`` (negative-feedback
convention: the closed loop is ``1 / (1 + L)``), evaluated on a grid that resolves its
features (:mod:`acs.analysis.grid`). The grid only *brackets* the crossings; each one is then
refined with :func:`scipy.optimize.brentq` on the exact response:

* gain crossover ``|L| = 1`` (root of ``log|L|``): phase margin
  ``PM = wrap(arg L + 180 deg)`` in ``(-180, 180]`` and the delay that destabilises through it,
  ``tau = ((arg L + pi) mod 2 pi) / omega`` (the phase *lag* that puts ``L`` on ``-1``);
* phase crossover ``L`` on the negative real axis (root of ``Im L / |L|`` with ``Re L < 0``):
  critical gain ``k_c = 1 / |L|``, margin ``-20 log10 |L|`` dB.

Scaling the loop by ``k > 0`` moves a crossing of ``1 + k L = 0`` exactly through the phase
crossovers, so from a stable nominal loop the gain may grow up to the smallest critical gain
above 1 (upper gain margin, dB > 0) and shrink down to the largest below 1 (gain-reduction
margin, dB < 0); ``inf``/``-inf`` when there is none. The delay margin is the smallest
crossing delay; the modulus margin ``min |1 + L|`` is refined by bounded minimisation.

For a sampled loop the Nyquist frequency ``pi / dt`` is included as an end point (``L`` is real
there). These margins assume a stable nominal closed loop; :func:`acs.analysis.analyse_loop`
checks it before calling :func:`classical_margins`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from acs.analysis.freqresp import ComplexArray, FloatArray
from acs.analysis.results import Result

LoopFunction = Callable[[FloatArray], ComplexArray]


@dataclass(frozen=True, kw_only=True)
class GainCrossing(Result):
    """``|L(j omega)| = 1``.

    Attributes
    ----------
    omega : rad/s.
    phase_deg : ``arg L`` in ``(-180, 180]``.
    phase_margin_deg : ``wrap(arg L + 180)`` in ``(-180, 180]`` (negative: a phase lead of that
        size reaches -1).
    delay_margin : s — the delay that reaches -1 through this crossing.
    rising : ``|L|`` increases through 1 here (e.g. on the flank of a resonance).
    """

    omega: float
    phase_deg: float
    phase_margin_deg: float
    delay_margin: float
    rising: bool


@dataclass(frozen=True, kw_only=True)
class PhaseCrossing(Result):
    """``L(j omega)`` on the negative real axis.

    Attributes
    ----------
    omega : rad/s.
    gain_db : ``20 log10 |L|``.
    margin_db : ``-gain_db``: gain change (dB) that puts ``L`` on -1 (> 0: an increase).
    """

    omega: float
    gain_db: float
    margin_db: float


@dataclass(frozen=True, kw_only=True)
class ClassicalMargins(Result):
    """Classical margins of one SISO loop (all crossings, and the binding ones).

    Attributes
    ----------
    name : loop label (e.g. ``"input/T_x"``).
    gain_crossings, phase_crossings : every crossing found, by frequency (phase crossings
        with ``|L|`` below the floor, i.e. gain margins beyond 60 dB by default, are left out).
    gain_margin_db : smallest destabilising gain increase (dB, > 0), ``inf`` if none;
        at ``gain_margin_omega`` (rad/s).
    gain_reduction_margin_db : largest destabilising gain decrease (dB, < 0), ``-inf`` if none;
        at ``gain_reduction_omega``.
    phase_margin_deg : the crossing phase margin of smallest magnitude (signed), ``inf`` if
        ``|L|`` never crosses 1; at ``phase_margin_omega``.
    delay_margin : smallest destabilising delay, s (``inf`` if none); at ``delay_margin_omega``.
    modulus_margin : ``min |1 + L|`` (``1 / max |S|``); at ``modulus_margin_omega``.
    """

    name: str
    gain_crossings: tuple[GainCrossing, ...]
    phase_crossings: tuple[PhaseCrossing, ...]
    gain_margin_db: float
    gain_margin_omega: float | None
    gain_reduction_margin_db: float
    gain_reduction_omega: float | None
    phase_margin_deg: float
    phase_margin_omega: float | None
    delay_margin: float
    delay_margin_omega: float | None
    modulus_margin: float
    modulus_margin_omega: float


def wrap_deg(x: float | FloatArray) -> float | FloatArray:
    """Wrap degrees into ``(-180, 180]``."""
    return 180.0 - np.mod(180.0 - np.asarray(x, float), 360.0)


def _scalar(f: LoopFunction) -> Callable[[float], complex]:
    return lambda w: complex(f(np.array([w]))[0])


def _brent(g: Callable[[float], float], a: float, b: float) -> float:
    return float(brentq(g, a, b, xtol=1e-14 * b, rtol=1e-15, maxiter=200))


def gain_crossings(f: LoopFunction, omega: FloatArray, L: ComplexArray) -> list[GainCrossing]:
    """Roots of ``log|L|`` bracketed by sign changes on the grid ``omega``."""
    one = _scalar(f)
    with np.errstate(divide="ignore"):
        g = np.log(np.abs(L))
    out: list[GainCrossing] = []
    for i in np.flatnonzero(np.isfinite(g[:-1]) & np.isfinite(g[1:]) & (g[:-1] * g[1:] <= 0)):
        a, b = omega[i], omega[i + 1]
        if g[i] == 0.0 and i > 0 and g[i - 1] * g[i + 1] > 0:
            continue  # touches 1 without crossing
        w = (
            a
            if g[i] == 0.0
            else (b if g[i + 1] == 0.0 else _brent(lambda x: float(np.log(abs(one(x)))), a, b))
        )
        if out and abs(w - out[-1].omega) <= 1e-12 * w:
            continue
        Lw = one(w)
        ph = float(np.degrees(np.angle(Lw)))
        lag = float(np.mod(np.angle(Lw) + np.pi, 2 * np.pi))
        out.append(
            GainCrossing(
                omega=float(w),
                phase_deg=ph,
                phase_margin_deg=float(wrap_deg(ph + 180.0)),
                delay_margin=lag / w if w > 0 else float("inf"),
                rising=bool(g[i + 1] > g[i]),
            )
        )
    return out


def phase_crossings(
    f: LoopFunction,
    omega: FloatArray,
    L: ComplexArray,
    *,
    nyquist: float | None = None,
    floor_db: float = -60.0,
) -> tuple[list[PhaseCrossing], list[PhaseCrossing]]:
    """Points of the negative real axis: roots of ``Im L / |L|`` where ``Re L < 0``.

    Returns ``(listed, faint)``: crossings bracketed above ``floor_db`` are refined by root
    finding and listed; those bracketed entirely below it (gain margins beyond ``-floor_db``,
    e.g. a delay spinning the phase far above crossover) are located by linear interpolation
    only and returned separately, for :func:`classical_margins` to refine the one it needs.
    """
    one = _scalar(f)
    floor = 10.0 ** (floor_db / 20.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        h = L.imag / np.abs(L)
    listed: list[PhaseCrossing] = []
    faint: list[PhaseCrossing] = []
    ok = np.isfinite(h)
    for i in np.flatnonzero(ok[:-1] & ok[1:] & (h[:-1] * h[1:] <= 0)):
        a, b = omega[i], omega[i + 1]
        if h[i] == 0.0 and h[i + 1] == 0.0:
            continue
        if min(L[i].real, L[i + 1].real) >= 0.0:
            continue  # crosses the positive real axis
        if max(abs(L[i]), abs(L[i + 1])) < floor:
            t = h[i] / (h[i] - h[i + 1]) if h[i] != h[i + 1] else 0.0
            w = a + t * (b - a)
            Lw = L[i] + t * (L[i + 1] - L[i])
            if Lw.real < 0.0:
                gdb = float(20 * np.log10(abs(Lw)))
                faint.append(PhaseCrossing(omega=float(w), gain_db=gdb, margin_db=-gdb))
            continue
        c = _refine_phase_crossing(one, a, b, h[i], h[i + 1])
        if c is not None and not (listed and abs(c.omega - listed[-1].omega) <= 1e-12 * c.omega):
            listed.append(c)
    if nyquist is not None:
        Lw = one(nyquist)
        if np.isfinite(Lw) and Lw.real < 0.0 and abs(Lw.imag) <= 1e-9 * abs(Lw):
            if not listed or abs(listed[-1].omega - nyquist) > 1e-9 * nyquist:
                gdb = float(20 * np.log10(abs(Lw)))
                listed.append(PhaseCrossing(omega=float(nyquist), gain_db=gdb, margin_db=-gdb))
    return listed, faint


def _refine_phase_crossing(
    one: Callable[[float], complex], a: float, b: float, ha: float, hb: float
) -> PhaseCrossing | None:
    if ha == 0.0:
        w = a
    elif hb == 0.0:
        w = b
    else:
        g = lambda x: (lambda z: z.imag / abs(z))(one(x))  # noqa: E731
        ga, gb = g(a), g(b)
        if ga * gb > 0.0:
            # The grid's sign change is round-off at an end point (Im L of a sampled loop at
            # the Nyquist frequency is zero to rounding, and the vectorised and scalar
            # evaluations may round to opposite signs): the end nearer the axis is the root.
            w = a if abs(ga) <= abs(gb) else b
        else:
            w = _brent(g, a, b)
    Lw = one(w)
    if not np.isfinite(Lw) or Lw.real >= 0.0 or abs(Lw.imag) > 1e-6 * abs(Lw):
        return None  # a sign change through a pole (|L| -> inf), not a crossing
    gdb = float(20 * np.log10(abs(Lw)))
    return PhaseCrossing(omega=float(w), gain_db=gdb, margin_db=-gdb)


def modulus_margin(f: LoopFunction, omega: FloatArray, L: ComplexArray) -> tuple[float, float]:
    """``min |1 + L|`` and its frequency, refined around the grid's smallest local minima."""
    d = np.abs(1.0 + L)
    return refine_minimum(lambda w: float(abs(1.0 + complex(f(np.array([w]))[0]))), omega, d)


def refine_minimum(
    g: Callable[[float], float], omega: np.ndarray, values: np.ndarray, *, n_candidates: int = 4
) -> tuple[float, float]:
    """Minimum of ``g`` near the ``n_candidates`` smallest local minima of ``values`` on the grid
    (bounded scalar minimisation between the neighbours); returns ``(min, omega)``."""
    v = np.where(np.isfinite(values), values, np.inf)
    n = v.size
    loc = [i for i in range(n) if (i == 0 or v[i] <= v[i - 1]) and (i == n - 1 or v[i] <= v[i + 1])]
    loc = sorted(loc, key=lambda i: v[i])[:n_candidates]
    best, best_w = float(v[loc[0]]), float(omega[loc[0]])
    for i in loc:
        a, b = omega[max(i - 1, 0)], omega[min(i + 1, n - 1)]
        if b <= a:
            continue
        r = minimize_scalar(g, bounds=(a, b), method="bounded", options={"xatol": 1e-12 * b})
        if r.fun < best:
            best, best_w = float(r.fun), float(r.x)
    return best, best_w


def classical_margins(
    f: LoopFunction,
    omega: FloatArray,
    *,
    name: str = "loop",
    dt: float = 0.0,
    floor_db: float = -60.0,
    l_inf: complex | None = None,
) -> ClassicalMargins:
    """Classical margins of the SISO loop ``f`` bracketed on the grid ``omega`` (rad/s,
    increasing; for ``dt > 0`` at most the Nyquist frequency ``pi / dt``).

    ``l_inf``: the continuous loop's limit ``L(j inf)`` (its feedthrough); ``|1 + l_inf|``
    then competes for the modulus margin at ``omega = inf`` (a strictly proper loop's
    ``|1 + L|`` may approach its infimum 1 only there).

    Phase crossings below ``floor_db`` are not listed (see :func:`phase_crossings`); one of
    them decides the gain margin only if no listed crossing does, and it is then refined.
    """
    omega = np.asarray(omega, float)
    L = f(omega)
    nyq = np.pi / dt if dt else None
    gc = gain_crossings(f, omega, L)
    pc, faint = phase_crossings(f, omega, L, nyquist=nyq, floor_db=floor_db)
    if faint and not any(c.margin_db > 0.0 for c in pc):
        one = _scalar(f)
        for c in sorted(faint, key=lambda c: c.margin_db):
            i = int(np.searchsorted(omega, c.omega))
            lo, hi = omega[max(i - 1, 0)], omega[min(i, omega.size - 1)]
            r = _refine_phase_crossing(
                one, lo, hi, *((lambda z: z.imag / abs(z))(one(x)) for x in (lo, hi))
            )
            if r is not None:
                pc = sorted([*pc, r], key=lambda c: c.omega)
                break
    up = [c for c in pc if c.margin_db > 0.0]
    down = [c for c in pc if c.margin_db <= 0.0]
    gm = min(up, key=lambda c: c.margin_db) if up else None
    gr = max(down, key=lambda c: c.margin_db) if down else None
    pm = min(gc, key=lambda c: abs(c.phase_margin_deg)) if gc else None
    dm = min(gc, key=lambda c: c.delay_margin) if gc else None
    mm, mm_w = modulus_margin(f, omega, L)
    if l_inf is not None and np.isfinite(l_inf) and abs(1.0 + l_inf) <= mm:
        mm, mm_w = float(abs(1.0 + l_inf)), float("inf")
    return ClassicalMargins(
        name=name,
        gain_crossings=tuple(gc),
        phase_crossings=tuple(pc),
        gain_margin_db=gm.margin_db if gm else float("inf"),
        gain_margin_omega=gm.omega if gm else None,
        gain_reduction_margin_db=gr.margin_db if gr else float("-inf"),
        gain_reduction_omega=gr.omega if gr else None,
        phase_margin_deg=pm.phase_margin_deg if pm else float("inf"),
        phase_margin_omega=pm.omega if pm else None,
        delay_margin=dm.delay_margin if dm else float("inf"),
        delay_margin_omega=dm.omega if dm else None,
        modulus_margin=mm,
        modulus_margin_omega=mm_w,
    )


__all__ = [
    "ClassicalMargins",
    "GainCrossing",
    "LoopFunction",
    "PhaseCrossing",
    "classical_margins",
    "gain_crossings",
    "modulus_margin",
    "phase_crossings",
    "refine_minimum",
    "wrap_deg",
]
