"""Settling time, rise time, peak time and overshoot (acs.verify.metrics) against closed forms.

Oracles: the analytic step response of an underdamped second-order system
``e(t) = A exp(-zeta wn t) (cos wd t + zeta / sqrt(1 - zeta^2) sin wd t)`` (the error of a PD
law on a rigid body, ``y = A - e``); its last band crossing and its 10 %/90 % crossings are
root-found (brentq) on the analytic function itself, not on an envelope. For the flown,
sampled loop (zero-order hold, no delay) the oracle is the exact closed form of the discrete
loop: its two poles ``z`` give the equivalent continuous poles ``ln(z) / dt``, and the
samples are exactly those of the damped sinusoid with these poles through ``e_0, e_1``.

Every metric is a sample time, so the tolerance is one sample period: the first sample at
or after a crossing lies in ``[t_cross, t_cross + dt)``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from acs.design.pid import pd_controller
from acs.io.scenario_file import parse_scenario
from acs.model.spec import Bus, Spacecraft
from acs.verify.metrics import settling_time, step_response
from acs.verify.simulator import simulate_closed_loop

DEG = math.pi / 180.0
A = 30.0 * DEG
AXIS = np.array([0.3, 0.2, 1.0]) / np.linalg.norm([0.3, 0.2, 1.0])


def second_order(zeta: float, wn: float, amp: float = A):  # noqa: ANN201
    """The error ``e(t)`` (scalar, rad) of the unit-less step of size ``amp``."""
    wd = wn * math.sqrt(1.0 - zeta**2)
    k = zeta / math.sqrt(1.0 - zeta**2)

    def e(t):  # noqa: ANN001, ANN202
        return amp * np.exp(-zeta * wn * t) * (np.cos(wd * t) + k * np.sin(wd * t))

    return e


def crossings(f, level: float, t_max: float, n: int = 400_001) -> np.ndarray:  # noqa: ANN001
    """Every time in (0, t_max) where ``f - level`` changes sign, each refined by brentq to
    1e-12 s (the grid of ``t_max / n`` s is finer than a quarter of any period here, so no
    pair of roots hides between two grid points)."""
    tt = np.linspace(0.0, t_max, n)
    g = f(tt) - level
    idx = np.flatnonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0)
    return np.array([brentq(lambda t: f(t) - level, tt[i], tt[i + 1], xtol=1e-12) for i in idx])


def last_band_crossing(e, band: float, t_max: float) -> float:  # noqa: ANN001
    """The last time ``|e(t)| = band``: the largest root of ``|e| - band`` on (0, t_max).
    ``t_max`` is beyond the envelope bound ``A exp(-zeta wn t) / sqrt(1 - zeta^2) <= band``,
    after which no crossing exists."""
    return float(crossings(lambda t: np.abs(e(t)), band, t_max)[-1])


def envelope_time(zeta: float, wn: float, band: float, amp: float = A) -> float:
    return math.log(amp / (band * math.sqrt(1.0 - zeta**2))) / (zeta * wn)


def errors_along(e_scalar: np.ndarray) -> np.ndarray:
    """The 3-axis error to the final target of a response that stays on ``AXIS``: the
    manoeuvre axis is ``-AXIS`` (a hold's initial error ``e0 = A AXIS``)."""
    return e_scalar[:, None] * AXIS[None, :]


# --------------------------------------------------------------- metrics on sampled data
@pytest.mark.parametrize(("zeta", "band_deg"), [(0.7, 0.05), (0.7, 0.6), (0.5, 0.05), (0.3, 0.3)])
def test_settling_time_of_sampled_second_order_step(zeta: float, band_deg: float) -> None:
    """Sampled at 10 Hz, the manoeuvre starting at t0 = 5 s: the settling time counted from
    t0 is the first sample at or after the analytic last band crossing (one sample)."""
    wn, dt, t0 = 2 * math.pi * 0.03, 0.1, 5.0
    band = band_deg * DEG
    e = second_order(zeta, wn)
    t_env = envelope_time(zeta, wn, band)
    t = np.arange(0.0, t0 + t_env + 30.0, dt)
    ts = np.clip(t - t0, 0.0, None)  # at rest at the full error before the start
    err = errors_along(e(ts))
    t_c = last_band_crossing(e, band, t_env + 1.0)
    assert t_c < t_env  # the envelope is an upper bound, not the value
    got = settling_time(t, err, band, t0)
    assert got is not None
    # t0 is a sample (5.0 = 50 dt to round-off), hence the 1e-9 s slack
    assert t_c - 1e-9 <= got < t_c + dt + 1e-9, (got, t_c)
    # still outside at the end: not settled; a band above the initial error: 0
    assert settling_time(t[t < t0 + 0.5 * t_c], err[t < t0 + 0.5 * t_c], band, t0) is None
    assert settling_time(t, err, 1.01 * A, t0) == 0.0


@pytest.mark.parametrize("zeta", [0.3, 0.5, 0.7])
def test_rise_peak_overshoot_of_sampled_second_order_step(zeta: float) -> None:
    """stepinfo quantities against the closed forms: peak time pi / wd, overshoot
    exp(-zeta pi / sqrt(1 - zeta^2)); rise time from the root-found 10 % and 90 % crossings
    of the analytic ``y = A - e``."""
    wn, dt, t0 = 2 * math.pi * 0.03, 0.1, 5.0
    wd = wn * math.sqrt(1 - zeta**2)
    e = second_order(zeta, wn)
    t = np.arange(0.0, t0 + 200.0, dt)
    err = errors_along(e(np.clip(t - t0, 0.0, None)))
    overshoot, rise, peak_time = step_response(t, err, angle=A, axis=-AXIS, start=t0)
    assert overshoot is not None and rise is not None and peak_time is not None

    def y(tt):  # noqa: ANN001, ANN202
        return A - e(tt)

    t10 = crossings(y, 0.1 * A, 2 * math.pi / wd)[0]
    t90 = crossings(y, 0.9 * A, 2 * math.pi / wd)[0]
    # each crossing is resolved to the next sample: the difference to within one sample
    assert abs(rise - (t90 - t10)) < dt
    # the highest sample is one of the two around the peak
    assert abs(peak_time - math.pi / wd) < dt
    mp = math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2))
    # the highest sample is at most dt/2 from the peak, where y' = 0 and
    # |y''| <= A wn^2 / sqrt(1 - zeta^2) (amplitude of the impulse response's derivative):
    # the sampled peak is low by at most that * (dt/2)^2 / 2, never high
    tol = wn**2 / math.sqrt(1 - zeta**2) * (dt / 2) ** 2 / 2
    assert mp - tol <= overshoot <= mp + 1e-12, (overshoot, mp, tol)


def test_no_overshoot_and_unreached_rise() -> None:
    """An overdamped-like monotone approach has no overshoot; one that stops at 80 % never
    reaches 90 %: no rise time (``None``), and the peak time is the time of its maximum."""
    t = np.arange(0.0, 100.0, 0.1)
    frac = 0.8 * (1 - np.exp(-t / 10.0))
    err = errors_along(A * (1 - frac))
    overshoot, rise, peak_time = step_response(t, err, angle=A, axis=-AXIS, start=0.0)
    assert overshoot == 0.0 and rise is None and peak_time == pytest.approx(t[-1])


# --------------------------------------------------------------- flown: the verify engine
def _discrete_loop(zeta: float, wn: float, dt: float) -> tuple[np.ndarray, complex]:
    """Closed loop of ``e'' = u`` with ``u_k = -wn^2 e_k - 2 zeta wn e'_k`` held over the
    sample (zero-order hold, no delay): transition matrix and one equivalent continuous
    pole ``ln(z) / dt``."""
    Phi = np.array([[1.0, dt], [0.0, 1.0]])
    G = np.array([dt**2 / 2, dt])
    M = Phi - np.outer(G, [wn**2, 2 * zeta * wn])
    z = np.linalg.eigvals(M)
    return M, complex(np.log(z[np.argmax(z.imag)]) / dt)


def test_flown_pd_step_settles_at_the_closed_form_of_its_sampled_loop() -> None:
    """A PD law (acs.design.pid.pd_controller) on a rigid body (acs's model API: a bus, no
    appendage), ideal torque, perfect sensors, no delay, 100 Hz, stepping 30 deg (a hold
    with an initial error about an oblique axis; isotropic inertia, so the motion stays on
    that axis and is exactly linear in the rotation angle).

    The samples equal the exact discrete closed loop (1e-9 rad: the ETDRK4 step on a
    constant-torque interval, round-off); the settling time into 0.05 deg is the first sample
    at or after the last band crossing of the damped sinusoid through those samples (poles
    ``ln(z)/dt``): within one sample. The continuous PD (poles of ``s^2 + 2 zeta wn s +
    wn^2``) settles 3.26 samples later at any rate (the zero-order hold acts as a faster
    loop: ``wn' = wn (1 + 0.35 wn dt)``), so that is the offset, stated and tested too."""
    zeta, bw_hz, dt = 0.7, 0.03, 0.01
    wn, band = 2 * math.pi * bw_hz, 0.05 * DEG
    J = 400.0 * np.eye(3)
    sc = Spacecraft(name="rigid", bus=Bus(mass=100.0, J=J), appendages=())
    q0 = [math.cos(A / 2), *(math.sin(A / 2) * AXIS)]
    doc = {
        "schema_version": 1,
        "name": "pd_step",
        "duration_s": 120.0,
        "initial": {"quaternion": q0},
        "reference": {"kind": "hold"},
        "actuators": {"torque": "ideal"},
        "metrics": {"settle_band_deg": 0.05},
    }
    scn = parse_scenario(doc, where="pd_step (test)")
    ctrl = pd_controller(J, bandwidth_hz=bw_hz, zeta=zeta, dt=dt)
    res = simulate_closed_loop(sc, scn, ctrl, delay=0.0)
    m = res.metrics
    assert m.manoeuvre_start == 0.0 and m.manoeuvre_angle == pytest.approx(A, rel=1e-12)

    # the exact sampled loop
    M, s = _discrete_loop(zeta, wn, dt)
    n = res.t.size
    X = np.empty((n, 2))
    X[0] = (A, 0.0)
    for k in range(n - 1):
        X[k + 1] = M @ X[k]
    err = res.columns("target_error_")[:, :3]
    assert np.max(np.abs(err @ AXIS - X[:, 0])) < 1e-9
    assert np.max(np.linalg.norm(err - np.outer(err @ AXIS, AXIS), axis=1)) < 1e-9

    # its closed form: e_k = exp(sigma t_k) (a cos w t_k + c sin w t_k) through e_0, e_1
    sigma, w = s.real, s.imag
    a = A
    c = (X[1, 0] * math.exp(-sigma * dt) - a * math.cos(w * dt)) / math.sin(w * dt)

    def e_d(t):  # noqa: ANN001, ANN202
        return np.exp(sigma * t) * (a * np.cos(w * t) + c * np.sin(w * t))

    k_check = np.arange(0, n, 997)
    assert np.max(np.abs(e_d(res.t[k_check]) - X[k_check, 0])) < 1e-12
    zeta_d = -sigma / abs(s)
    assert abs(s) / wn - 1.0 == pytest.approx(0.35 * wn * dt, rel=0.01)  # docstring
    t_env = envelope_time(zeta_d, abs(s), band, math.hypot(a, c))
    t_d = last_band_crossing(e_d, band, t_env + 1.0)
    assert m.settling_time is not None
    assert t_d - 1e-9 <= m.settling_time < t_d + dt + 1e-9, (m.settling_time, t_d)
    # against the continuous PD: 3.26 samples early (the hold), +- one sample
    t_c = last_band_crossing(second_order(zeta, wn), band, envelope_time(zeta, wn, band) + 1)
    assert (t_c - m.settling_time) / dt == pytest.approx(3.26, abs=1.0)
    # a hold: the tracking error is the error to the target, from t = 0 as well
    assert m.tracking_settling_time == m.settling_time

    # stepinfo quantities of the flown loop against its closed form (one sample): the
    # extremum of e_d is where (sigma a + w c) cos wt + (sigma c - w a) sin wt = 0 (for the
    # continuous loop sigma a + w c = 0 exactly, t = pi / wd), the one near pi / w
    t_peak = (math.atan((sigma * a + w * c) / (w * a - sigma * c)) + math.pi) / w
    assert abs(t_peak - math.pi / (wn * math.sqrt(1 - zeta**2))) < 5 * dt  # the hold's shift
    assert m.peak_time is not None and abs(m.peak_time - t_peak) < dt
    mp = -float(e_d(t_peak)) / A
    tol = abs(s) ** 2 / math.sqrt(1 - zeta_d**2) * (dt / 2) ** 2 / 2  # as in the sampled test
    assert m.overshoot is not None and mp - tol <= m.overshoot <= mp + 1e-9
    t10 = crossings(lambda t: A - e_d(t), 0.1 * A, t_peak)[0]
    t90 = crossings(lambda t: A - e_d(t), 0.9 * A, t_peak)[0]
    assert m.rise_time is not None and abs(m.rise_time - (t90 - t10)) < dt
