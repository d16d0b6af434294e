"""Closed-loop pole maps, root loci versus a loop gain, and the open-loop response of any
loop (stable or not): what the report draws when margins mean nothing.

* :func:`pole_map`: the closed-loop poles as continuous-time equivalents (a sampled loop's
  ``z`` mapped by ``log(z)/dt``, a pole near a plant mode's sampled image on that mode's
  branch, :func:`acs.analysis.sampling.unfold_poles`, so an aliased mode keeps its physical
  frequency), each named after the plant mode it belongs to;
* :func:`root_locus`: the closed-loop poles with the controller scaled by each gain ``k``
  (``k = 1`` the design), and the gain range over which the loop stays stable;
* :func:`open_loop_response`: ``L(j omega)`` on the analysis grid at a loop point.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import control as ct
import numpy as np

from acs.analysis.analyse import _features, loop_grid
from acs.analysis.freqresp import ComplexArray, FloatArray
from acs.analysis.grid import GridSpec
from acs.analysis.loop import FeedbackLoop, LoopPoint, loop_at_a_time
from acs.analysis.results import Result, array_field
from acs.analysis.sampling import unfold_poles
from acs.errors import AcsInputError


@dataclass(frozen=True, kw_only=True)
class PoleMap(Result):
    """Closed-loop poles of a loop.

    Attributes
    ----------
    name : loop label.  dt : sample period (0: continuous).
    s : continuous-time equivalent poles (rad/s), ``(n,)``.
    z : the discrete poles (sampled loops; empty otherwise).
    mode : plant mode name of each pole ("" for none).
    aliased : the pole's mode is above the Nyquist frequency.
    stable : per pole, inside the stability boundary.
    """

    name: str
    dt: float
    mode: tuple[str, ...]
    aliased: tuple[bool, ...]
    s: ComplexArray = array_field()
    z: ComplexArray = array_field()
    stable: np.ndarray = array_field()


def pole_map(loop: FeedbackLoop, *, zeta_max: float = 0.3) -> PoleMap:
    """The closed-loop poles of ``loop`` as continuous-time equivalents, each named after
    the plant mode it belongs to.

    A sampled loop's poles ``z`` are mapped to ``s`` by
    :func:`acs.analysis.sampling.unfold_poles` (an aliased mode keeps its physical
    frequency; ``log(z)/dt`` when the loop has no continuous plant); a continuous loop's
    pole is given the mode whose plant pole lies within 5 % of it.

    Parameters
    ----------
    loop
        The feedback loop.
    zeta_max
        Only the plant modes of :meth:`FeedbackLoop.modes` with damping up to this are
        named.

    Returns
    -------
    PoleMap
        ``s``, ``z`` (sampled loops), per pole its mode name (``""`` for none), whether
        that mode is aliased, and whether the pole is stable (``|z| < 1`` or
        ``Re s < 0``).
    """
    p = loop.closed_loop_poles()
    modes = {m.index: m for m in loop.modes(zeta_max=zeta_max)}
    if loop.dt:
        stable = np.abs(p) < 1.0
        if loop.Pc is not None:
            s, idx = unfold_poles(p, loop.dt, loop.Pc.poles)
        else:
            with np.errstate(divide="ignore", invalid="ignore"):
                s, idx = np.log(p.astype(complex)) / loop.dt, np.full(p.size, -1)
    else:
        stable = p.real < 0.0
        s, idx = p, np.full(p.size, -1)
        if loop.Pc is not None and modes:
            lam = loop.Pc.poles
            for i, x in enumerate(p):
                j = int(np.argmin(np.abs(lam - x)))
                if abs(lam[j] - x) < 0.05 * max(abs(lam[j]), 1e-9):
                    idx[i] = j
    names, aliased = [], []
    for i in idx:
        m = modes.get(int(i)) if i >= 0 else None
        if m is None and i >= 0 and loop.Pc is not None:  # the conjugate's partner
            m = modes.get(int(loop.Pc.partner(int(i))))
        names.append(m.name if m is not None else "")
        aliased.append(bool(m is not None and m.aliased))
    return PoleMap(
        name=loop.name,
        dt=loop.dt,
        mode=tuple(names),
        aliased=tuple(aliased),
        s=np.asarray(s, complex),
        z=np.asarray(p, complex) if loop.dt else np.zeros(0, complex),
        stable=np.asarray(stable, bool),
    )


@dataclass(frozen=True, kw_only=True)
class RootLocus(Result):
    """Closed-loop poles versus a gain ``k`` on the controller (``u = k K y``).

    Attributes
    ----------
    name : loop label.  dt : sample period.
    gains : ``(nk,)`` increasing, 1 included.
    s : continuous-time equivalent poles (principal ``log(z)/dt`` when sampled),
        ``(nk, n)``.
    stable : ``(nk,)`` the whole closed loop stable at that gain.
    stable_range : ``(k_lo, k_hi)``, the stable gains around ``k = 1`` on the grid (edges of
        the stable run containing 1; ``nan`` when ``k = 1`` is unstable).
    """

    name: str
    dt: float
    gains: FloatArray = array_field()
    s: ComplexArray = array_field()
    stable: np.ndarray = array_field()
    stable_range: tuple[float, float] = (float("nan"), float("nan"))


def scaled(loop: FeedbackLoop, k: float) -> FeedbackLoop:
    """``loop`` with its controller's output scaled by ``k`` (same plant, delays, sign)."""
    K = loop.controller
    Ks = ct.ss(
        K.A,
        K.B,
        k * np.asarray(K.C),
        k * np.asarray(K.D),
        K.dt,
        inputs=list(K.input_labels),
        outputs=list(K.output_labels),
        name=K.name,
    )
    plant = loop.continuous if loop.embedded_delays else loop.plant
    return FeedbackLoop(
        plant,
        Ks,
        actuators=loop.actuators,
        sensors=loop.sensors,
        feedback=loop.feedback,
        delay=loop.delay,
        sensor_delays=dict(zip(loop.sensors, loop.sensor_delays, strict=True)),
        mode_shares=loop.mode_shares,
        pade_order=loop.pade_order,
        name=loop.name,
    )


def root_locus(loop: FeedbackLoop, gains: Sequence[float] | FloatArray | None = None) -> RootLocus:
    """Closed-loop poles of ``loop`` with the controller times each gain (default 61
    gains log-spaced over 0.1..10, 1 included)."""
    g = np.geomspace(0.1, 10.0, 61) if gains is None else np.asarray(gains, float)
    g = np.unique(np.concatenate([g, [1.0]]))
    if np.any(g <= 0) or not np.all(np.isfinite(g)):
        raise AcsInputError(f"root locus gains must be finite and > 0, got {gains}")
    rows, ok = [], []
    for k in g:
        p = scaled(loop, float(k)).closed_loop_poles() if k != 1.0 else loop.closed_loop_poles()
        if loop.dt:
            ok.append(bool(np.all(np.abs(p) < 1.0)))
            with np.errstate(divide="ignore", invalid="ignore"):
                p = np.log(p.astype(complex)) / loop.dt
        else:
            ok.append(bool(np.all(p.real < 0.0)))
        rows.append(np.sort_complex(p))
    stable = np.array(ok)
    i1 = int(np.flatnonzero(g == 1.0)[0])
    rng = (float("nan"), float("nan"))
    if stable[i1]:
        lo = i1
        while lo > 0 and stable[lo - 1]:
            lo -= 1
        hi = i1
        while hi < g.size - 1 and stable[hi + 1]:
            hi += 1
        rng = (float(g[lo]), float(g[hi]))
    return RootLocus(
        name=loop.name, dt=loop.dt, gains=g, s=np.array(rows), stable=stable, stable_range=rng
    )


@dataclass(frozen=True, kw_only=True)
class OpenLoopResponse(Result):
    """``L(j omega)`` at a loop point on the analysis grid (for a loop of any stability).

    Attributes
    ----------
    at : loop point.  channels : names.  omega : rad/s ``(nw,)``.
    L : ``(nw, n, n)``.  channel_L : loop-at-a-time ``(nw, n)``.
    det_minus_one : ``det(I + L) - 1`` ``(nw,)``: its Nyquist curve circles -1 as often as
        the generalised Nyquist criterion counts.
    """

    at: LoopPoint
    channels: tuple[str, ...]
    omega: FloatArray = array_field()
    L: ComplexArray = array_field()
    channel_L: ComplexArray = array_field()
    det_minus_one: ComplexArray = array_field()


def open_loop_response(
    loop: FeedbackLoop, at: LoopPoint = LoopPoint.INPUT, *, grid: GridSpec | None = None
) -> OpenLoopResponse:
    """``L`` at ``at`` on the mode-resolving analysis grid."""
    feats = _features(loop, loop.stability())
    w, L = loop_grid(loop, at, feats, grid or GridSpec())
    n = L.shape[1]
    chans = np.stack([loop_at_a_time(L, j) for j in range(n)], axis=1)
    det = np.linalg.det(np.eye(n)[None] + L) - 1.0
    return OpenLoopResponse(
        at=at, channels=loop.channels(at), omega=w, L=L, channel_L=chans, det_minus_one=det
    )


__all__ = [
    "OpenLoopResponse",
    "PoleMap",
    "RootLocus",
    "open_loop_response",
    "pole_map",
    "root_locus",
    "scaled",
]
