"""ModalResponse and analyse_loop do not depend on how the plant is realised (issue 10).

Plant: a rigid body and one lightly damped mode, ``G(s) = 1/(J s^2) + phi^2/(s^2 + 2 zeta w s +
w^2)`` (SISO) and ``G(s) = J^-1 / s^2 + phi phi^T / (s^2 + 2 zeta w s + w^2)`` (2x2, full
inertia, the mode on axis 1 so that every realisation below is minimal), realised as

* ``modal``: physical coordinates (attitude, rate, modal coordinate, modal rate);
* ``companion``: ``scipy.signal.tf2ss`` per input column (controllable canonical form);
* ``slycot``: ``control.ss(control.tf(...))``, python-control's own conversion (slycot
  ``td04ad``), the realisation of the issue (rigid double pole split into ``+-j 1e-9``);
  skipped alone when slycot is missing; ``slycot_recorded``: one such realisation recorded
  in the file, so that the defect is reproduced without slycot;
* ``similar``: the modal form under a random similarity ``T`` with ``cond(T) = 1e2``.

Oracle: the same transfer function in mpmath (30 digits) from the parameters -- exact
``G(s)``, and the exact zero-order-hold ``G_d(z) = (1 - z^-1) Z{G(s)/s}`` (partial fractions)
for the sampled loop; the controller from its float matrices (exactly the float controller).
"""

from __future__ import annotations

import functools
import importlib.util

import control as ct
import mpmath
import numpy as np
import pytest
import scipy.signal as sig

from acs.analysis import analyse_loop
from acs.analysis.freqresp import ModalResponse
from acs.analysis.loop import FeedbackLoop, LoopPoint

mp = mpmath.mp
J1, W, ZETA, PHI2 = 100.0, 2 * np.pi * 1.5, 0.005, 0.003
JM = np.array([[100.0, 8.0], [8.0, 150.0]])  # 2x2 inertia, kg m^2
PHI = np.array([np.sqrt(PHI2), 0.0])  # mode shape: axis 1 only (minimal realisations)
DT = 0.1  # s, sampled loop (Nyquist 31 rad/s, above the 9.4 rad/s mode)
KP, KD, TAU = 25.0, 70.0, 0.5  # PD: crossover ~0.3 rad/s, roll-off at 2 rad/s
REALISATIONS = ("modal", "companion", "slycot", "slycot_recorded", "similar")


def rel_tol(kind: str, dt: float) -> float:
    """The issue's 1e-10, except for the similarity in the sampled loop. There the float
    matrices themselves are off: rounding ``T A T^-1`` moves the mode pole by ~1e-12
    relative (eigenvalue condition ~ ``cond(T)^2``), and near the resonance ``G`` errs by that
    over ``2 zeta`` (1.7e-10 measured against the exact G; ModalResponse itself matches mpmath
    on the same matrices). The zero-order hold carries it into the sampled loop, where the
    gain margin at the phase crossing beside the mode moves by 4.4e-9 relative (measured):
    1e-8 there."""
    return 1e-8 if kind == "similar" and dt else 1e-10


# ----------------------------------------------------------------------------- plants
def _modal(n_ax: int) -> tuple[np.ndarray, ...]:
    Jinv = np.linalg.inv(JM) if n_ax == 2 else np.array([[1.0 / J1]])
    phi = PHI if n_ax == 2 else np.array([np.sqrt(PHI2)])
    n = 2 * n_ax + 2
    A = np.zeros((n, n))
    A[:n_ax, n_ax : 2 * n_ax] = np.eye(n_ax)
    A[-2, -1] = 1.0
    A[-1, -2:] = [-(W**2), -2 * ZETA * W]
    B = np.zeros((n, n_ax))
    B[n_ax : 2 * n_ax] = Jinv
    B[-1] = phi
    C = np.zeros((n_ax, n))
    C[:, :n_ax] = np.eye(n_ax)
    C[:, -2] = phi
    return A, B, C


def _tf_columns(n_ax: int) -> tuple[list[list[np.ndarray]], list[list[np.ndarray]]]:
    """Numerator and denominator polynomials of each entry (numpy, highest power first)."""
    Jinv = np.linalg.inv(JM) if n_ax == 2 else np.array([[1.0 / J1]])
    phi = PHI if n_ax == 2 else np.array([np.sqrt(PHI2)])
    m = np.array([1.0, 2 * ZETA * W, W**2])
    s2 = np.array([1.0, 0.0, 0.0])
    num, den = [], []
    for i in range(n_ax):
        nr, dr = [], []
        for j in range(n_ax):
            r = phi[i] * phi[j]
            if r:
                nr.append(np.polyadd(Jinv[i, j] * m, r * s2))
                dr.append(np.polymul(s2, m))
            else:
                nr.append(np.array([Jinv[i, j]]))
                dr.append(s2)
        num.append(nr)
        den.append(dr)
    return num, den


def _companion(n_ax: int) -> tuple[np.ndarray, ...]:
    num, den = _tf_columns(n_ax)
    blocks = []
    for j in range(n_ax):  # column j over its common denominator
        d = den[0][j] if len(den[0][j]) >= len(den[-1][j]) else den[-1][j]
        rows = [np.polymul(num[i][j], np.polydiv(d, den[i][j])[0]) for i in range(n_ax)]
        width = max(len(r) for r in rows)
        N = np.array([np.pad(r, (width - len(r), 0)) for r in rows])
        blocks.append(sig.tf2ss(N, d)[:3])
    A = np.zeros((0, 0))
    B = np.zeros((0, n_ax))
    C = np.zeros((n_ax, 0))
    for j, (a, b, c) in enumerate(blocks):
        k = a.shape[0]
        A = np.block([[A, np.zeros((A.shape[0], k))], [np.zeros((k, A.shape[1])), a]])
        bj = np.zeros((k, n_ax))
        bj[:, j] = b[:, 0]
        B = np.vstack([B, bj])
        C = np.hstack([C, c])
    return A, B, C


def _similar(n_ax: int, cond: float = 1e2) -> tuple[np.ndarray, ...]:
    """``T A T^-1, T B, C T^-1`` formed in mpmath and rounded once. That rounding, amplified
    by the new eigenvector conditioning, is all the error, and no evaluator can undo it:
    with ``cond(T) = 1e3`` the float matrices' G is determined only to ~1e-9 at the resonance
    and 4e-5 at 1e-3 rad/s (python-control and ModalResponse alike, against mpmath on the
    same matrices); ``1e4`` moves the mode by 1.5e-8. ``1e2`` keeps it below 1e-10."""
    A, B, C = _modal(n_ax)
    rng = np.random.default_rng(7)
    n = A.shape[0]
    U, _ = np.linalg.qr(rng.normal(size=(n, n)))
    V, _ = np.linalg.qr(rng.normal(size=(n, n)))
    T = U @ np.diag(np.geomspace(1.0, 1.0 / cond, n)) @ V
    mp.dps = 40
    Tm = mpmath.matrix(T.tolist())
    Ti = Tm**-1

    def rnd(M: mpmath.matrix) -> np.ndarray:
        return np.array([[float(M[i, j]) for j in range(M.cols)] for i in range(M.rows)])

    Am, Bm, Cm = (mpmath.matrix(M.tolist()) for M in (A, B, C))
    return rnd(Tm * Am * Ti), rnd(Tm * Bm), rnd(Cm * Ti)


#: ``control.ss(control.tf(...))`` of this plant, recorded with python-control 0.10.2 and
#: slycot 0.7.1 (hex floats, exact): the issue's realisation, reproduced without slycot.
SLYCOT_RECORDED = {
    1: (
        [
            [
                "-0x1.8209f5b22baaap-4",
                "0x1.1c3e9e8c4d880p+3",
                "-0x1.fffa2e702abf8p-50",
                "0x1.9114b218a1a46p-56",
            ],
            [
                "-0x1.4000000000001p+3",
                "-0x1.6d9d30f0aaad0p-61",
                "0x1.c3b5e9d8889e0p-58",
                "0x1.37a1e9f8abe2bp-54",
            ],
            ["0x0.0p+0", "-0x1.99999999999a0p-4", "0x1.b1d91c9230606p-47", "0x1.4bef80bc97e40p-61"],
            ["0x0.0p+0", "0x0.0p+0", "-0x1.ffffffffffffep-1", "-0x1.b208000000000p-47"],
        ],
        [
            ["-0x1.0000000000000p+0"],
            ["0x0.0p+0"],
            ["0x0.0p+0"],
            ["0x0.0p+0"],
        ],
        [
            ["0x0.0p+0", "0x1.54c985f06f690p-10", "-0x1.ee213a7dc0a10p-11", "0x1.c6ca9746e2730p-1"],
        ],
    ),
    2: (
        [
            [
                "-0x1.8209f5b22baadp-4",
                "-0x1.d000000000000p-56",
                "-0x1.1c3e9e8c4d87bp+3",
                "0x1.4be8137667b6ep-56",
                "0x1.fffa310ce0b9ep-50",
                "-0x1.9af0f62a161b2p-56",
            ],
            [
                "-0x1.b4443b0601ebbp-57",
                "0x1.4c7f7464250e4p-62",
                "0x1.1fecf4ccce78ap-56",
                "-0x1.ac3a420cf8572p-62",
                "-0x1.463e25ac9997ap-57",
                "-0x1.b670851522c9bp-59",
            ],
            [
                "0x1.4000000000003p+3",
                "0x1.138c000000000p-51",
                "0x1.f750f7c9f789ap-55",
                "0x1.65eb3796020d4p-61",
                "0x1.632548ede3f8bp-53",
                "0x1.c8d94f058f324p-54",
            ],
            [
                "0x0.0p+0",
                "-0x1.999999999999bp-4",
                "-0x1.9b8a1f08e8800p-66",
                "-0x1.f43c2cecc3c5ep-58",
                "-0x1.2019842a5de17p-55",
                "-0x1.1c1302aa1ce84p-62",
            ],
            [
                "0x0.0p+0",
                "0x0.0p+0",
                "-0x1.9999999999999p-4",
                "0x1.c166d475d7768p-63",
                "-0x1.4fb0e20a0973ep-48",
                "-0x1.3d9576e725380p-61",
            ],
            [
                "0x0.0p+0",
                "0x0.0p+0",
                "0x0.0p+0",
                "0x0.0p+0",
                "-0x1.0000000000000p+0",
                "0x1.5000000000000p-48",
            ],
        ],
        [
            ["-0x1.0000000000000p+0", "-0x1.8000000000000p-55"],
            ["0x0.0p+0", "-0x1.0000000000000p+0"],
            ["0x0.0p+0", "0x0.0p+0"],
            ["0x0.0p+0", "0x0.0p+0"],
            ["0x0.0p+0", "0x0.0p+0"],
            ["0x0.0p+0", "0x0.0p+0"],
        ],
        [
            [
                "0x0.0p+0",
                "0x0.0p+0",
                "-0x1.55e914cdf2328p-10",
                "-0x1.5f05e5662738cp-8",
                "0x1.f03f433e20378p-11",
                "-0x1.c8bd7912cf203p-1",
            ],
            [
                "0x0.0p+0",
                "0x0.0p+0",
                "0x1.c14f3a1c5b270p-15",
                "0x1.123c9b37cea32p-4",
                "-0x1.a776d664cd3c8p-15",
                "0x1.85c06750e75c1p-5",
            ],
        ],
    ),
}


@functools.cache
def plant(kind: str, n_ax: int) -> ct.StateSpace:
    ins = [f"u{i}" for i in range(n_ax)]
    outs = [f"y{i}" for i in range(n_ax)]
    if kind == "slycot":
        pytest.importorskip("slycot", reason="python-control's tf -> ss conversion needs slycot")
        num, den = _tf_columns(n_ax)
        sys = ct.ss(ct.tf(num, den))
        A, B, C = (np.asarray(m, float) for m in (sys.A, sys.B, sys.C))
    elif kind == "slycot_recorded":
        A, B, C = (
            np.array([[float.fromhex(v) for v in r] for r in M]) for M in SLYCOT_RECORDED[n_ax]
        )
    else:
        A, B, C = {"modal": _modal, "companion": _companion, "similar": _similar}[kind](n_ax)
    assert A.shape[0] == 2 * n_ax + 2  # minimal: one copy of the mode
    return ct.ss(A, B, C, np.zeros((n_ax, n_ax)), inputs=ins, outputs=outs)


def controller(n_ax: int, dt: float) -> ct.StateSpace:
    k = ct.ss(ct.tf([KD + KP * TAU, KP], [TAU, 1.0]))  # kp + kd s / (tau s + 1)
    if dt:
        k = ct.sample_system(k, dt, method="tustin")
    A, B, C, D = (np.asarray(m, float) for m in (k.A, k.B, k.C, k.D))
    eye = np.eye(n_ax)
    return ct.ss(
        np.kron(eye, A),
        np.kron(eye, B),
        np.kron(eye, C),
        np.kron(eye, D),
        dt if dt else 0,
        inputs=[f"y{i}" for i in range(n_ax)],
        outputs=[f"u{i}" for i in range(n_ax)],
    )


# ----------------------------------------------------------------------------- oracle
class Oracle:
    """``L(x) = K(x) G(x)`` (plant input) in mpmath, ``x = j w`` or ``exp(j w dt)``."""

    def __init__(self, n_ax: int, dt: float) -> None:
        mp.dps = 30
        self.n, self.dt = n_ax, dt
        Jinv = np.linalg.inv(JM) if n_ax == 2 else np.array([[1.0 / J1]])
        phi = PHI if n_ax == 2 else np.array([np.sqrt(PHI2)])
        self.Jinv = mpmath.matrix([[mp.mpf(float(v)) for v in r] for r in Jinv])
        # phi phi^T from the float phi, as every realisation uses (PHI2 is rounded by sqrt)
        self.R = mpmath.matrix([[mp.mpf(float(a)) * mp.mpf(float(b)) for b in phi] for a in phi])
        k = controller(1, dt)
        self.k = [mp.mpf(float(np.asarray(m).ravel()[0])) for m in (k.A, k.B, k.C, k.D)]
        self.w, self.z = mp.mpf(W), mp.mpf(ZETA)

    def G(self, x: mpmath.mpc) -> mpmath.matrix:
        w, z = self.w, self.z
        if not self.dt:
            return self.Jinv / x**2 + self.R / (x**2 + 2 * z * w * x + w**2)
        T = mp.mpf(self.dt)
        p = -z * w + 1j * w * mp.sqrt(1 - z * z)
        q = mp.conj(p)
        rigid = T**2 * x * (x + 1) / (2 * (x - 1) ** 3)
        flex = (
            x / (w**2 * (x - 1))
            + x / (p * (p - q) * (x - mp.exp(p * T)))
            + x / (q * (q - p) * (x - mp.exp(q * T)))
        )
        return (x - 1) / x * (self.Jinv * rigid + self.R * flex)

    def K(self, x: mpmath.mpc) -> mpmath.mpc:
        a, b, c, d = self.k
        return d + c * b / (x - a)

    def loop(self, w: mpmath.mpf, channel: int) -> mpmath.mpc:
        """Loop-at-a-time loop of ``channel`` broken at the plant input."""
        x = mp.exp(1j * w * self.dt) if self.dt else 1j * w
        L = self.K(x) * self.G(x)
        if self.n == 1:
            return L[0, 0]
        i, r = channel, 1 - channel
        return L[i, i] - L[i, r] * L[r, i] / (1 + L[r, r])


def _phase_deg(v: mpmath.mpc) -> mpmath.mpf:
    return mp.degrees(mp.arg(v))


def _root(f, w0: float) -> mpmath.mpf:
    """Root of ``f`` bracketed within 1e-7 relative of the value acs reports (the assertion
    fails if acs is further off than that), by regula falsi (Illinois) in mpmath."""
    a, b = mp.mpf(w0) * (1 - mp.mpf(1e-7)), mp.mpf(w0) * (1 + mp.mpf(1e-7))
    fa, fb = f(a), f(b)
    assert fa * fb <= 0, f"no sign change within 1e-7 of {w0}"
    side = 0
    for _ in range(200):
        c = (a * fb - b * fa) / (fb - fa)
        fc = f(c)
        if fc * fb > 0:
            b, fb = c, fc
            if side == -1:
                fa /= 2
            side = -1
        else:
            a, fa = c, fc
            if side == 1:
                fb /= 2
            side = 1
        if abs(b - a) < mp.mpf(10) ** (-25) * abs(c) or fc == 0:
            return c
    return c


# ----------------------------------------------------------------------------- tests
@pytest.mark.parametrize("n_ax", [1, 2])
@pytest.mark.parametrize("kind", REALISATIONS)
def test_response_and_modes_independent_of_the_realisation(kind, n_ax):
    """Open-loop G(j w) against mpmath; one mode listed, no rigid pole listed."""
    P = plant(kind, n_ax)
    ev = ModalResponse.from_statespace(P)
    (mode,) = ev.modes()
    # The mode's frequency is an eigenvalue of the float realisation: 1e-10 (python-control's
    # slycot conversion moves it by 8e-12, the rounded similarity by 6e-11).
    assert mode.omega == pytest.approx(W, rel=1e-10)
    assert mode.zeta == pytest.approx(ZETA, rel=1e-9)
    assert np.all(np.abs(ev.dense_poles) <= ev.rigid_tol)  # the rigid poles, not modes
    w = np.concatenate([np.geomspace(1e-3, 1e3, 40), W * np.linspace(0.98, 1.02, 11)])
    G = ev.frequency_response(w)
    ref = float_oracle(P, 1j * w)
    err = np.max(np.abs(G - ref), axis=(1, 2)) / np.max(np.abs(ref), axis=(1, 2))
    # Against C (jwI - A)^-1 B of the same float matrices in mpmath. Every float evaluator
    # errs by the realisation's own conditioning (the similarity's rigid pair is split to
    # +-1e-6 in float: (split / w)^2 at low frequency), so the bound is 4x that of a dense LU
    # solve of the unbalanced matrices (python-control without slycot) plus 1e-12 normwise
    # (measured: <= 4e-13 beyond it; before issue 10 the slycot case was off by 1.8e-5).
    A, B, C = (np.asarray(m, float) for m in (P.A, P.B, P.C))
    lu = np.array([C @ np.linalg.solve(1j * x * np.eye(A.shape[0]) - A, B) for x in w])
    err_lu = np.max(np.abs(lu - ref), axis=(1, 2)) / np.max(np.abs(ref), axis=(1, 2))
    floor = 1e-11 if kind == "similar" else 1e-12  # similar: measured 5.4e-12 beyond 4 LU
    assert np.all(err <= 4 * err_lu + floor), (kind, n_ax, np.max(err - 4 * err_lu))
    if kind != "similar":
        assert err.max() < 1e-12, (kind, n_ax, err.max(), ev.evaluator)
    # The realisations themselves against the exact G above 0.1 rad/s (below, the split rigid
    # pair of the rounded similarity errs by (split / w)^2, 9.5e-10 at 1e-2 rad/s): 1e-10.
    o = Oracle(n_ax, 0.0)
    hi = w >= 0.1
    exact = np.array([np.array(o.G(1j * mp.mpf(x)).tolist(), dtype=complex) for x in w[hi]])
    err = np.max(np.abs(ref[hi] - exact), axis=(1, 2)) / np.max(np.abs(exact), axis=(1, 2))
    # (the similarity: 1.7e-10 near the resonance, see rel_tol)
    assert err.max() < (2e-10 if kind == "similar" else 1e-10), (kind, n_ax, err.max())


def float_oracle(P: ct.StateSpace, x: np.ndarray) -> np.ndarray:
    """``C (x I - A)^-1 B + D`` of the float matrices of ``P`` in mpmath (30 digits)."""
    mp.dps = 30
    A, B, C, D = (mpmath.matrix(np.asarray(m, float).tolist()) for m in (P.A, P.B, P.C, P.D))
    n = P.nstates
    out = []
    for xi in x:
        M = mp.mpc(xi) * mp.eye(n) - A
        G = mpmath.matrix(P.noutputs, P.ninputs)
        for j in range(P.ninputs):
            X = mp.lu_solve(M, B.column(j))
            for i in range(P.noutputs):
                G[i, j] = mp.fsum(C[i, k] * X[k] for k in range(n)) + D[i, j]
        out.append(np.array(G.tolist(), dtype=complex))
    return np.array(out)


@functools.cache
def analysis(kind: str, n_ax: int, dt: float):
    loop = FeedbackLoop(plant(kind, n_ax), controller(n_ax, dt), name=f"{kind}{n_ax}")
    return analyse_loop(loop)


@pytest.mark.parametrize("dt", [0.0, DT])
@pytest.mark.parametrize("n_ax", [1, 2])
@pytest.mark.parametrize("kind", REALISATIONS)
def test_margins_against_the_mpmath_oracle(kind, n_ax, dt):
    a = analysis(kind, n_ax, dt)
    tol = rel_tol(kind, dt)
    assert a.stability.stable
    assert [round(m.omega / W, 9) for m in a.plant_modes] == [1.0]  # no rigid "mode"
    o = Oracle(n_ax, dt)
    for c, ch in enumerate(a.input.channels):
        cm = ch.classical
        assert cm.gain_crossings
        for gc in cm.gain_crossings:
            wc = _root(lambda x, c=c: mp.log(abs(o.loop(x, c))), gc.omega)
            lw = o.loop(wc, c)
            pm = (_phase_deg(lw) + 180 + 180) % 360 - 180
            lag = (mp.arg(lw) + mp.pi) % (2 * mp.pi)
            # 1e-10 relative: the acceptance tolerance (root found to 1e-14 by brentq)
            assert gc.omega == pytest.approx(float(wc), rel=tol)
            assert gc.phase_margin_deg == pytest.approx(float(pm), rel=tol)
            assert gc.delay_margin == pytest.approx(float(lag / wc), rel=tol)
        for pc in cm.phase_crossings:
            if dt and abs(pc.omega - np.pi / dt) < 1e-9 * pc.omega:
                wp = mp.pi / dt  # the Nyquist point (L real there)
            else:
                wp = _root(lambda x, c=c: mp.im(o.loop(x, c)) / abs(o.loop(x, c)), pc.omega)
            gdb = -20 * mp.log10(abs(o.loop(wp, c)))
            # The crossing frequency is worse conditioned than the margin (phase slope): 1e-9
            # (measured 1.1e-10 on the sampled similarity, 1e-12 on the others).
            assert pc.omega == pytest.approx(float(wp), rel=1e-9)
            assert pc.margin_db == pytest.approx(float(gdb), rel=tol, abs=1e-10)
        # disk margin: 1 / max |1/(1 + l) - 1/2| (skew 0), maximum refined in mpmath
        dm = ch.disk

        def g(x, c=c):
            return abs(1 / (1 + o.loop(x, c)) - mp.mpf(0.5)) ** 2

        wd = mp.findroot(lambda x: mp.diff(g, x), mp.mpf(dm.omega))
        alpha = 1 / mp.sqrt(g(wd))
        assert dm.alpha == pytest.approx(float(alpha), rel=tol)


@pytest.mark.parametrize("dt", [0.0, DT])
@pytest.mark.parametrize("n_ax", [1, 2])
def test_analysis_agrees_across_realisations(n_ax, dt):
    """Margins, disk margins and the flexible worst peak of every realisation agree to 1e-10
    relative (see rel_tol) with the modal (physical-coordinate) realisation's."""
    ref = analysis("modal", n_ax, dt)
    for kind in REALISATIONS[1:]:
        if kind == "slycot" and importlib.util.find_spec("slycot") is None:
            continue  # its recorded twin, slycot_recorded, still runs
        a = analysis(kind, n_ax, dt)
        tol = rel_tol(kind, dt)
        for pt in (LoopPoint.INPUT, LoopPoint.OUTPUT):
            A, R = (
                a.input if pt is LoopPoint.INPUT else a.output,
                (ref.input if pt is LoopPoint.INPUT else ref.output),
            )
            for ca, cr in zip(A.channels, R.channels, strict=True):
                for key in ("gain_margin_db", "phase_margin_deg", "delay_margin"):
                    va, vr = getattr(ca.classical, key), getattr(cr.classical, key)
                    assert va == pytest.approx(vr, rel=tol), (kind, pt, key)
                assert ca.disk.alpha == pytest.approx(cr.disk.alpha, rel=tol), kind
            assert A.multiloop_disk.alpha == pytest.approx(R.multiloop_disk.alpha, rel=tol)
        (fa,), (fr,) = a.flexible, ref.flexible
        assert fa.worst_peak_db == pytest.approx(fr.worst_peak_db, rel=tol), kind
        assert fa.worst_case.freq_scale == fr.worst_case.freq_scale


# ----------------------------------------------------------------------------- the rule
def _chain(freqs_hz: list[float], zeta: float = 0.005, libration: float = 0.0) -> ct.StateSpace:
    """A rigid axis (or a gravity-gradient libration at ``libration`` rad/s) and modes at
    ``freqs_hz``, in physical coordinates, states named ``theta``, ``q1``, ..."""
    n = 2 + 2 * len(freqs_hz)
    A = np.zeros((n, n))
    A[0, 1] = 1.0
    A[1, 0] = -(libration**2)
    B = np.zeros((n, 1))
    B[1] = 0.01
    C = np.zeros((1, n))
    C[0, 0] = 1.0
    names = ["theta", "theta_dot"]
    for k, f in enumerate(freqs_hz):
        w = 2 * np.pi * f
        i = 2 + 2 * k
        A[i, i + 1] = 1.0
        A[i + 1, i : i + 2] = [-(w**2), -2 * zeta * w]
        B[i + 1] = 0.1
        C[0, i] = 0.1
        names += [f"q{k + 1}", f"q{k + 1}_dot"]
    return ct.ss(A, B, C, 0.0, states=names)


def test_slow_structural_mode_is_listed_and_the_tolerance_scales_with_the_plant():
    """1e-3 Hz and 20 Hz modes: both listed (the tolerance 10 sqrt(eps) ||A_bal||_1 is
    ~2e-5 rad/s here, 300x below the slow mode), in every realisation of the same plant."""
    P = _chain([1e-3, 20.0])
    ev = ModalResponse.from_statespace(P)
    assert [m.name for m in ev.modes()] == ["q1", "q2"]
    assert ev.rigid_tol == pytest.approx(
        10 * np.sqrt(np.finfo(float).eps) * np.linalg.norm(_balanced(P), 1), rel=1e-12
    )
    assert ev.rigid_tol < 2 * np.pi * 1e-3 / 100
    num, den = sig.ss2tf(*(np.asarray(m, float) for m in (P.A, P.B, P.C, P.D)))
    comp = ModalResponse.from_statespace(ct.ss(*sig.tf2ss(num[0], den)))
    got = sorted(m.freq_hz for m in comp.modes())
    assert got == pytest.approx([1e-3, 20.0], rel=1e-6)  # companion form of a 6th order


def _balanced(P: ct.StateSpace) -> np.ndarray:
    import scipy.linalg as sla

    return sla.matrix_balance(np.asarray(P.A, float), permute=False, separate=True)[0]


def test_gravity_gradient_libration_is_a_listed_rigid_body_mode():
    """A libration at the orbit-rate scale (sqrt(3) n, n = 1.1e-3 rad/s) is a real pole pair
    far above the tolerance: listed, named after its attitude state, with its frequency."""
    wl = np.sqrt(3.0) * 1.1e-3
    ev = ModalResponse.from_statespace(_chain([0.2, 20.0], libration=wl))
    modes = ev.modes()
    assert [m.name for m in modes] == ["theta", "q1", "q2"]
    assert modes[0].omega == pytest.approx(wl, rel=1e-9)
    assert ev.dense_poles.size == 0  # nothing rigid left: the libration replaced it
    # callers wanting structural modes only pass omega_min above the orbit-rate scale
    assert [m.name for m in ev.modes(omega_min=1e-2)] == ["q1", "q2"]


@pytest.mark.parametrize("kind", REALISATIONS)
def test_discrete_rigid_poles_are_no_modes(kind):
    """The same rule in the s-plane image of a ZOH-sampled plant: z = exp(+-j 1e-9 dt)."""
    Pd = ct.sample_system(plant(kind, 1), DT, method="zoh")
    ev = ModalResponse.from_statespace(Pd)
    (mode,) = ev.modes()
    assert mode.omega == pytest.approx(W, rel=1e-9)
    rigid = np.abs(np.log(ev.dense_poles)) / DT
    assert rigid.size == 2 and np.all(rigid <= ev.rigid_tol)
    assert np.all(ev.all_poles[:2] == 1.0)  # reported at z = 1 exactly
