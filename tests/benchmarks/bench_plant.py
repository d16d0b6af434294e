"""Benchmark: plant construction, right-hand side, linearisation and open-loop simulation.

Run ``python tests/benchmarks/bench_plant.py [--quick]`` from anywhere. It prints measured
figures, each next to a peer measured in the same run, and their ratio; nothing is asserted
(timings are medians of several repeats, and the machine may be busy). Not collected by
pytest (the name does not start with ``test``).

1. ``invariants_from_nodal`` for a random appendage of 100 000 nodes and 50 modes (target
   of the issue: < 2 s); peer: a plain per-node Python loop over the first nodes of the same
   appendage, extrapolated linearly to every node.
2. One nonlinear right-hand-side evaluation for a bus + one clamped appendage with the same
   10 modes and 100 .. 100 000 nodes (the cost should not depend on the node count); peer:
   the brute-force node-sum Kane evaluation of ``tests/model/oracle.py``.
3. ``acs linearise models/seed_sat.toml`` in-process and as a subprocess (target < 1 s),
   AD Jacobian against the analytic method.
4. Open-loop simulation of ``models/scenarios/seed_free_motion.toml`` (ETDRK4, compiled
   right-hand side) against ``scipy.integrate.solve_ivp`` on the same equations: cost,
   final-state agreement, and energy / angular-momentum drift with the damping switched off.
   The peers run over a shorter horizon (default 20 s; ``--quick``: 2 s, and no Radau) and
   the costs are compared per simulated second.
5. The seed satellite's right-hand side (4-wheel pyramid of the bundled slew, no gravity
   gradient: the verification benchmark's plant) with the closed-form speed terms
   (:mod:`acs.model.speed_terms`, the default) against the automatic-differentiation
   construction (``NonlinearPlant(..., ad_reference=True)``): casadi instruction counts and
   the compiled ``x_dot`` (mass matrix, right-hand side, LDL^T solve; ``-O3``, in a serial
   casadi map of 200 calls so that no Python call overhead is timed), interleaved rounds.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import io
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))  # the repository's acs and tests.model.oracle

from scipy.integrate import solve_ivp  # noqa: E402

from acs.io.model_file import dcm_from_zyx_deg, load_model  # noqa: E402
from acs.io.openloop_file import load_openloop  # noqa: E402
from acs.io.scenario_file import load_scenario  # noqa: E402
from acs.model.invariants import invariants_from_nodal  # noqa: E402
from acs.model.nonlinear import NonlinearPlant  # noqa: E402
from acs.model.spec import (  # noqa: E402
    R_EARTH,
    Appendage,
    AppendageKind,
    Bus,
    NodalModes,
    Orbit,
    Spacecraft,
)
from acs.sim.compile import compile_function, vector_opt  # noqa: E402
from acs.sim.open_loop import OpenLoopRun, simulate_open_loop  # noqa: E402
from acs.sim.plant_dynamics import ldl_solver, plant_dynamics  # noqa: E402
from tests.model.oracle import kane_accelerations  # noqa: E402

MODEL = ROOT / "models" / "seed_sat.toml"
SCENARIO = ROOT / "models" / "scenarios" / "seed_free_motion.toml"
RTOL, ATOL = 1e-8, 1e-10
SUMMARY: list[tuple[str, str, str, str]] = []  # (item, acs, peer, ratio)


# ---------------------------------------------------------------------------- helpers
def fmt_t(s: float) -> str:
    if s >= 1.0:
        return f"{s:.3g} s"
    if s >= 1e-3:
        return f"{s * 1e3:.3g} ms"
    return f"{s * 1e6:.3g} us"


def timed(fn, repeat: int, *, warmup: int = 0) -> tuple[float, list[float], object]:
    """Median wall time of ``repeat`` calls of ``fn`` (after ``warmup`` calls); last result."""
    out = None
    for _ in range(warmup):
        out = fn()
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), ts, out


def section(title: str) -> None:
    print()
    print("=" * 100)
    print(title)
    print("=" * 100, flush=True)


def random_appendage(
    rng: np.random.Generator,
    n_nodes: int,
    n_modes: int,
    *,
    total_mass: float = 50.0,
    length: float = 3.0,
    rotations: bool = False,
    Omega: np.ndarray | None = None,
    zeta: np.ndarray | None = None,
) -> NodalModes:
    """Like ``tests.model.oracle.random_nodal`` (random mass-orthonormal shapes by a QR of the
    mass-weighted shapes) but with the masses scaled to ``total_mass`` whatever the node
    count, and optionally nodal rotary inertia and rotation shapes."""
    r = np.column_stack([rng.uniform(0.1, length, n_nodes), rng.normal(0, 0.3, (n_nodes, 2))])
    m = rng.uniform(0.5, 3.0, n_nodes)
    m *= total_mass / m.sum()
    w = np.repeat(np.sqrt(m), 3)
    # Cholesky QR (Gram matrix, then a triangular solve): the Q factor of the weighted shapes
    # to round-off for these well-conditioned random matrices, several times cheaper than QR.
    Z = w[:, None] * rng.normal(size=(3 * n_nodes, n_modes))
    R = np.linalg.cholesky(Z.T @ Z).T
    Q = np.linalg.solve(R.T, Z.T).T
    phi_t = (Q / w[:, None]).reshape(n_nodes, 3, n_modes)
    j = phi_r = None
    if rotations:
        j = m[:, None, None] * 1e-3 * np.eye(3)[None] * rng.uniform(0.5, 2.0, (n_nodes, 1, 1))
        phi_r = rng.normal(size=(n_nodes, 3, n_modes)) * 0.1
    return NodalModes(
        node_ids=np.arange(1, n_nodes + 1),
        r=r,
        m=m,
        j=j,
        phi_t=phi_t,
        phi_r=phi_r,
        Omega=np.sort(rng.uniform(1.0, 20.0, n_modes)) if Omega is None else Omega,
        zeta=rng.uniform(0.0, 0.02, n_modes) if zeta is None else zeta,
    )


# ---------------------------------------------------------------------------- 1. invariants
def _orthonormality_error(modes: NodalModes) -> float:
    """max |sum_i m_i A_i^T A_i - I| (translational modal mass)."""
    P = modes.phi_t.reshape(-1, modes.n_modes)
    return float(np.max(np.abs(P.T @ (np.repeat(modes.m, 3)[:, None] * P) - np.eye(P.shape[1]))))


def invariants_loop(modes: NodalModes, n_nodes: int) -> dict[str, np.ndarray]:
    """The definitions of acs.model.invariants summed node by node (plain Python loop over
    the first ``n_nodes`` nodes, numpy over the modes of each node)."""
    n = modes.n_modes
    eye = np.eye(3)
    mass = 0.0
    S0, I0 = np.zeros(3), np.zeros((3, 3))
    P_t, P_r, M_q = np.zeros((3, n)), np.zeros((3, n)), np.zeros((n, n))
    I1, I2, H1 = np.zeros((n, 3, 3)), np.zeros((n, n, 3, 3)), np.zeros((n, 3, n))
    for i in range(n_nodes):
        m, r, A = modes.m[i], modes.r[i], modes.phi_t[i]
        mass += m
        S0 += m * r
        I0 += m * (r @ r * eye - np.outer(r, r))
        P_t += m * A
        P_r += m * np.cross(r, A.T).T
        G = A.T @ A
        M_q += m * G
        RA = np.einsum("a,bk->kab", r, A)  # r a_k^T
        I1 += m * (2.0 * (r @ A)[:, None, None] * eye - RA - RA.transpose(0, 2, 1))
        AA = np.einsum("ak,bl->klab", A, A)  # a_k a_l^T
        I2 += m * (G[:, :, None, None] * eye - 0.5 * (AA + AA.transpose(1, 0, 2, 3)))
        H1 += m * np.cross(A.T[:, None, :], A.T[None, :, :]).transpose(0, 2, 1)
        if modes.j is not None:
            I0 += modes.j[i]
            if modes.phi_r is not None:
                Pr = modes.phi_r[i]
                P_r += modes.j[i] @ Pr
                M_q += Pr.T @ modes.j[i] @ Pr
    return dict(mass=mass, S0=S0, I0=I0, P_t=P_t, P_r=P_r, M_q=M_q, I1=I1, I2=I2, H1=H1)


def bench_invariants(quick: bool) -> None:
    section("1. invariants_from_nodal: random appendage, 100 000 nodes, 50 modes")
    N, n, n_loop = 100_000, 50, 2_000
    t0 = time.perf_counter()
    full = random_appendage(np.random.default_rng(1), N, n, rotations=True)
    print(
        f"building the NodalModes (Cholesky QR of {3 * N}x{n}): "
        f"{fmt_t(time.perf_counter() - t0)}; modal mass = identity to "
        f"{_orthonormality_error(full):.1e}"
    )
    for rotations in (False, True):
        modes = full if rotations else dataclasses.replace(full, j=None, phi_r=None)
        label = (
            "translations + rotary inertia j and rotation shapes"
            if rotations
            else ("translations only (as oracle.random_nodal)")
        )
        # The rotary case is slow (einsum path of the rotary modal mass): fewer repeats.
        rep = (1 if quick else 3) if rotations else (3 if quick else 5)
        warm = 0 if rotations or quick else 1
        print(f"-- {label}")
        t_vec, ts, inv = timed(lambda m=modes: invariants_from_nodal(m), rep, warmup=warm)
        print(
            f"   invariants_from_nodal, all {N} nodes: median {fmt_t(t_vec)} of {rep} after "
            f"{warm} warm-up (all: {', '.join(fmt_t(t) for t in ts)}); issue target < 2 s"
        )
        t_lp, ts_lp, loop = timed(lambda m=modes: invariants_loop(m, n_loop), 1 if quick else 3)
        t_lp_ext = t_lp * N / n_loop
        # Check the loop against the vectorised code on the same first nodes.
        sub = NodalModes(
            node_ids=modes.node_ids[:n_loop],
            r=modes.r[:n_loop],
            m=modes.m[:n_loop],
            j=None if modes.j is None else modes.j[:n_loop],
            phi_t=modes.phi_t[:n_loop],
            phi_r=None if modes.phi_r is None else modes.phi_r[:n_loop],
            Omega=modes.Omega,
            zeta=modes.zeta,
        )
        ref = invariants_from_nodal(sub)
        err = max(
            float(np.max(np.abs(np.asarray(getattr(ref, k)) - v)) / np.max(np.abs(v)))
            for k, v in loop.items()
        )
        print(
            f"   peer: per-node Python loop over the first {n_loop} nodes: median "
            f"{fmt_t(t_lp)} of {len(ts_lp)}; EXTRAPOLATED linearly to {N} nodes: "
            f"{fmt_t(t_lp_ext)} (loop = vectorised on those nodes to {err:.1e} relative)"
        )
        print(f"   speed-up (extrapolated loop / invariants_from_nodal): {t_lp_ext / t_vec:.0f}x")
        del inv
        tag = "rot" if rotations else "transl"
        SUMMARY.append(
            (
                f"1 invariants 1e5 x 50 ({tag}; target < 2 s)",
                fmt_t(t_vec),
                f"{fmt_t(t_lp_ext)} (loop, extrapolated)",
                f"{t_lp_ext / t_vec:.0f}x",
            )
        )


# ---------------------------------------------------------------------------- 2. RHS vs nodes
OMEGA10 = 2 * np.pi * np.array([0.5, 0.8, 1.3, 2.1, 3.4, 5.5, 8.9, 14.4, 23.3, 37.7])
ZETA10 = np.full(10, 0.005)


def rhs_spacecraft(n_nodes: int) -> Spacecraft:
    modes = random_appendage(
        np.random.default_rng(n_nodes), n_nodes, 10, Omega=OMEGA10, zeta=ZETA10
    )
    boom = Appendage(
        name="boom",
        kind=AppendageKind.CLAMPED,
        point=[0.8, 0.3, 0.9],
        C_b0=dcm_from_zyx_deg(20.0, -35.0, 10.0),
        modes=modes,
    )
    bus = Bus(
        mass=800.0,
        J=[[420.0, -6.0, 9.0], [-6.0, 450.0, -4.0], [9.0, -4.0, 330.0]],
        com_offset=[0.01, -0.02, -0.10],
    )
    orbit = Orbit(semi_major_axis=R_EARTH + 600e3, inclination=np.deg2rad(97.8))
    return Spacecraft(name=f"boom{n_nodes}", bus=bus, appendages=(boom,), orbit=orbit)


def bench_rhs(quick: bool) -> None:
    section("2. one nonlinear RHS evaluation vs node count (bus + clamped boom, 10 modes)")
    n_calls, n_rounds = 2000, 10
    rng = np.random.default_rng(42)
    built = []
    x = w = None
    for N in (100, 1_000, 10_000, 100_000):
        sc = rhs_spacecraft(N)
        t0 = time.perf_counter()
        plant = NonlinearPlant(sc)
        t_plant = time.perf_counter() - t0
        t0 = time.perf_counter()
        dyn = plant_dynamics(plant)
        t_dyn = time.perf_counter() - t0
        L = plant.layout
        if x is None:  # one random state (large angles, rates, modal amplitudes) for all N
            x = plant.initial_state()
            x[L.quat] = rng.normal(size=4)
            x[L.quat] /= np.linalg.norm(x[L.quat])
            x[L.s] = rng.normal(size=L.ns) * 0.3
            x[L.u] = rng.normal(size=L.nu) * 0.5
            w = rng.normal(size=L.nw)
            w[6 + L.nh :] = 0.0
        built.append((N, sc, plant, dyn, t_plant, t_dyn))
    # Interleaved: n_rounds rounds, each timing n_calls / n_rounds calls of every function at
    # every node count, so that a busy spell of the machine hits all node counts alike.
    times = {(N, k): [] for N, *_ in built for k in ("f_xdot", "dyn.f")}
    for _ in range(n_rounds):
        for N, _sc, plant, dyn, *_ in built:
            for name, f in (("f_xdot", plant.f_xdot), ("dyn.f", dyn.f)):
                f(x, w)
                for _k in range(n_calls // n_rounds):
                    t1 = time.perf_counter()
                    f(x, w)
                    times[N, name].append(time.perf_counter() - t1)
    rows = []
    kane = {}
    for N, sc, plant, dyn, t_plant, t_dyn in built:
        L = plant.layout
        per = {k: float(np.median(times[N, k])) for k in ("f_xdot", "dyn.f")}
        u_dot = np.array(plant.f_xdot(x, w)).ravel()[L.u]
        if N <= 1_000:
            reps = (7 if quick else 21) if N <= 100 else (3 if quick else 7)
            args = dict(exact=True, gravity=True, n_modes=list(L.n_modes))

            def kane_call(s=sc, x=x, w=w, a=args):
                return kane_accelerations(s, x, w, **a)

            t_k, _, ref = timed(kane_call, reps)
            err = float(np.max(np.abs(u_dot - ref)) / np.max(np.abs(ref)))
            kane[N] = (t_k, reps, err)
        rows.append((N, t_plant, t_dyn, dyn.compiled, per["f_xdot"], per["dyn.f"]))
    print(
        f"{'nodes':>8} {'NonlinearPlant()':>17} {'plant_dynamics()':>17} "
        f"{'plant.f_xdot':>14} {'dyn.f (compiled)':>17}"
    )
    for N, tp, td, comp, fx, fd in rows:
        print(
            f"{N:>8} {fmt_t(tp):>17} {fmt_t(td):>17} {fmt_t(fx):>14} "
            f"{fmt_t(fd) + ('' if comp else ' (NOT compiled)'):>17}"
        )
    print(
        f"(per-call figures: median of {n_calls} calls, interleaved over the node counts in "
        f"{n_rounds} rounds; build columns: one call, the plant_dynamics one includes the C "
        "compile unless the cache already has it)"
    )
    fx = [r[4] for r in rows]
    fd = [r[5] for r in rows]
    print(
        f"ratio max/min over node counts: plant.f_xdot {max(fx) / min(fx):.2f}, "
        f"dyn.f {max(fd) / min(fd):.2f}"
    )
    for N, (t_k, reps, err) in kane.items():
        fx_N = next(r[4] for r in rows if r[0] == N)
        fd_N = next(r[5] for r in rows if r[0] == N)
        print(
            f"peer: oracle.kane_accelerations (node-sum Kane, speed derivatives only) at {N} "
            f"nodes: median {fmt_t(t_k)} of {reps}; / plant.f_xdot = {t_k / fx_N:.0f}x, "
            f"/ dyn.f = {t_k / fd_N:.0f}x (agreement {err:.1e} relative)"
        )
    SUMMARY.append(
        (
            "2 RHS f_xdot, 100..1e5 nodes",
            f"{fmt_t(min(fx))}..{fmt_t(max(fx))}",
            f"Kane {fmt_t(kane[1000][0])} @1e3 nodes",
            f"max/min {max(fx) / min(fx):.2f}; Kane/f_xdot {kane[1000][0] / fx[1]:.0f}x",
        )
    )
    SUMMARY.append(
        (
            "2 RHS dyn.f compiled, 100..1e5 nodes",
            f"{fmt_t(min(fd))}..{fmt_t(max(fd))}",
            f"Kane {fmt_t(kane[1000][0])} @1e3 nodes",
            f"max/min {max(fd) / min(fd):.2f}; Kane/dyn.f {kane[1000][0] / fd[1]:.0f}x",
        )
    )


# ---------------------------------------------------------------------------- 3. linearise
def bench_linearise(quick: bool) -> None:
    from acs.cli.main import main

    section("3. acs linearise models/seed_sat.toml (end to end, writes .npz + .mat)")
    rep = 3 if quick else 5
    rep_sub = 3 if quick else 5
    warm_sub = 0 if quick else 1
    res = {}
    with tempfile.TemporaryDirectory() as tmp:
        out = str(Path(tmp) / "x.npz")
        for method in ("ad", "analytic"):
            argv = ["linearise", "models/seed_sat.toml", "--out", out, "--force"]
            argv += ["--method", method]

            def call(argv=argv):
                buf = io.StringIO()
                with contextlib.redirect_stdout(buf):
                    rc = main([a if a != "models/seed_sat.toml" else str(MODEL) for a in argv])
                if rc != 0:
                    raise RuntimeError(f"acs linearise returned {rc}: {buf.getvalue()}")
                return buf.getvalue()

            t_in, ts_in, text = timed(call, rep, warmup=1)
            cmd = [sys.executable, "-m", "acs.cli.main", *argv]

            def sub(cmd=cmd):
                p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
                if p.returncode != 0:
                    raise RuntimeError(p.stderr)
                return p.stdout

            print(f"-- --method {method}: {text.splitlines()[0]}")
            print(
                f"   in-process acs.cli.main.main([...]): median {fmt_t(t_in)} of {rep} after "
                f"1 warm-up (all: {', '.join(fmt_t(t) for t in ts_in)})"
            )
            if quick and method != "ad":  # --quick: the subprocess timing of the default only
                res[method] = (t_in, None)
                continue
            t_sub, ts_sub, _ = timed(sub, rep_sub, warmup=warm_sub)
            res[method] = (t_in, t_sub)
            print(
                f"   subprocess {' '.join(['python', *cmd[1:]])}: median {fmt_t(t_sub)} of "
                f"{rep_sub} after {warm_sub} warm-up (all: "
                f"{', '.join(fmt_t(t) for t in ts_sub)})"
            )
    code = "from acs.cli.main import build_parser; build_parser()"
    rep_imp = 2 if quick else 3
    t_imp, _, _ = timed(
        lambda: subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True), rep_imp
    )
    print(
        f"   (interpreter start-up + importing every sub-command, python -c '{code}': "
        f"median {fmt_t(t_imp)} of {rep_imp})"
    )
    (ad_in, ad_sub), (an_in, an_sub) = res["ad"], res["analytic"]
    sub_ratio = "n/a (--quick)" if an_sub is None else f"{ad_sub / an_sub:.2f}"
    print(f"AD / analytic: in-process {ad_in / an_in:.2f}, subprocess {sub_ratio}; target < 1 s")
    SUMMARY.append(
        (
            "3 linearise in-process (ad; target < 1 s)",
            fmt_t(ad_in),
            f"{fmt_t(an_in)} (analytic)",
            f"ad/analytic {ad_in / an_in:.2f}",
        )
    )
    SUMMARY.append(
        (
            "3 linearise subprocess (ad; target < 1 s)",
            fmt_t(ad_sub),
            "not run (--quick)" if an_sub is None else f"{fmt_t(an_sub)} (analytic)",
            f"ad/analytic {sub_ratio}",
        )
    )


# ---------------------------------------------------------------------------- 4. simulation
def inputs_at(run: OpenLoopRun, t: float, nw: int) -> np.ndarray:
    w = np.zeros(nw)
    for seg in run.segments:
        if seg.t_start <= t < seg.t_end:
            w = w + seg.w
    return w


def peer_solve(
    plant: NonlinearPlant, run: OpenLoopRun, T: float, method: str, *, jac=None, f=None
) -> tuple[np.ndarray, int, int]:
    """``solve_ivp`` over [0, T] restarted at every input switch (zero-order hold exact),
    sampled on the output grid of ``run``. Returns (X (nt, nx), nfev, njev)."""
    L = plant.layout
    n_out = int(round(T / run.output_step))
    t_grid = np.arange(n_out + 1) * run.output_step
    breaks = sorted({0.0, T} | {t for s in run.segments for t in (s.t_start, s.t_end) if t < T})
    X = [run.x0[None, :]]
    x = np.array(run.x0, dtype=float)
    nfev = njev = 0
    fx = plant.f_xdot if f is None else f
    for a, b in zip(breaks[:-1], breaks[1:], strict=True):
        w = inputs_at(run, a + 1e-12, L.nw)
        te = t_grid[(t_grid > a + 1e-9) & (t_grid <= b + 1e-9)]
        kw = {}
        if jac is not None:
            kw["jac"] = lambda t, y, w=w: np.array(jac(y, w))
        sol = solve_ivp(
            lambda t, y, w=w: np.array(fx(y, w)).ravel(),
            (a, b),
            x,
            method=method,
            t_eval=te,
            rtol=RTOL,
            atol=ATOL,
            **kw,
        )
        if sol.status != 0:
            raise RuntimeError(f"solve_ivp {method}: {sol.message}")
        X.append(sol.y.T)
        x = sol.y[:, -1]
        nfev += sol.nfev
        njev += sol.njev
    return np.vstack(X), nfev, njev


def undamped(sc: Spacecraft) -> Spacecraft:
    apps = []
    for a in sc.appendages:
        modes = dataclasses.replace(a.modes, zeta=np.zeros_like(a.modes.zeta))
        extra = {"c_damper": 0.0} if a.hinged else {}
        apps.append(dataclasses.replace(a, modes=modes, **extra))
    return dataclasses.replace(sc, appendages=tuple(apps), orbit=None)


def drift(plant: NonlinearPlant, X: np.ndarray) -> tuple[float, float]:
    """Max relative drift of the energy and of the angular momentum along the samples X."""
    T, V = (np.array(a).ravel() for a in plant.f_energy.map(X.shape[0])(X.T))
    E = T + V
    H = np.array(plant.f_momentum.map(X.shape[0])(X.T)).T
    return (
        float(np.max(np.abs(E - E[0])) / abs(E[0])),
        float(np.max(np.linalg.norm(H - H[0], axis=1)) / np.linalg.norm(H[0])),
    )


def state_groups(L) -> list[tuple[str, np.ndarray]]:
    s0, u0, o0 = L.s.start, L.u.start, L.orbit.start
    nh = L.nh
    return [
        ("quat", np.arange(0, 4)),
        ("hinge phi", np.arange(s0, s0 + nh)),
        ("modal q", np.arange(s0 + nh, L.s.stop)),
        ("omega", np.arange(u0, u0 + 3)),
        ("hinge rate", np.arange(u0 + 3, u0 + 3 + nh)),
        ("modal rate", np.arange(u0 + 3 + nh, L.u.stop)),
        ("orbit R", np.arange(o0, o0 + 3)),
        ("orbit V", np.arange(o0 + 3, o0 + 6)),
    ]


def compare(L, X_ref_traj: np.ndarray, x_a: np.ndarray, x_b: np.ndarray) -> tuple[str, float]:
    """Per state group: max |x_a - x_b| / (max |x| of the group over the trajectory)."""
    parts, worst = [], 0.0
    for name, idx in state_groups(L):
        if idx.size == 0:
            continue
        scale = float(np.max(np.abs(X_ref_traj[:, idx])))
        if scale == 0.0:
            continue
        e = float(np.max(np.abs(x_a[idx] - x_b[idx]))) / scale
        worst = max(worst, e)
        parts.append(f"{name} {e:.1e}")
    return ", ".join(parts), worst


def bench_simulation(quick: bool, T: float, T_p: float) -> None:
    section(
        f"4. open-loop simulation of {SCENARIO.relative_to(ROOT)} on models/seed_sat.toml: "
        f"{T:g} s (acs), peers over {T_p:g} s"
    )
    scen = load_openloop(SCENARIO)
    sc = load_model(MODEL)
    t0 = time.perf_counter()
    plant, run0 = scen.build(sc)
    t_build = time.perf_counter() - t0
    L = plant.layout
    run = dataclasses.replace(
        run0, duration=T, output_step=run0.output_step, step=run0.step, segments=run0.segments
    )
    print(
        f"plant: {L.nx} states ({L.nu} speeds, modes {L.n_modes}), gravity gradient "
        f"{plant.gravity_gradient}; scenario build {fmt_t(t_build)}; ETDRK4 step {run.step} s, "
        f"output step {run.output_step} s; inputs "
        + ", ".join(f"[{s.t_start:g}, {s.t_end:g}) s" for s in run.segments)
    )
    # acs, full horizon: one run (it averages over T / step integrator steps).
    t0 = time.perf_counter()
    res = simulate_open_loop(plant, run)
    t_acs = time.perf_counter() - t0
    print(
        f"acs simulate_open_loop over {T:g} s: {fmt_t(t_acs)} wall (one run, includes "
        f"plant_dynamics build; compiled={res.compiled}; {res.n_relinearisations} "
        f"relinearisations) = {fmt_t(t_acs / T)} per simulated second"
    )
    # acs over the peers' horizon: median of 3.
    run_p = dataclasses.replace(run, duration=T_p)
    t_acs_p, ts, res_p = timed(lambda: simulate_open_loop(plant, run_p), 3)
    print(
        f"acs simulate_open_loop over the first {T_p:g} s: median {fmt_t(t_acs_p)} of 3 "
        f"(all: {', '.join(fmt_t(t) for t in ts)}) = {fmt_t(t_acs_p / T_p)} per simulated s"
    )
    n_p = int(round(T_p / run.output_step))
    X_acs = res.x[: n_p + 1]
    dyn = plant_dynamics(plant)
    methods = [
        ("DOP853", None, None, 1 if quick else 3),
        ("BDF", dyn.jac, None, 1 if quick else 3),
        *([] if quick else [("Radau", dyn.jac, None, 1)]),
        ("DOP853", None, dyn.f, 1),
    ]
    peers = {}
    print(
        f"peers: scipy solve_ivp rtol {RTOL:g} atol {ATOL:g}, restarted at the input switches, "
        f"over {T_p:g} s (NOT the {T:g} s of acs: too slow; costs compared per simulated "
        "second)"
    )
    for meth, jac, f, reps in methods:
        label = meth + (" + dyn.jac" if jac is not None else "")
        label += " on compiled dyn.f (extra)" if f is not None else " on plant.f_xdot"
        t_m, ts, (Xp, nfev, njev) = timed(
            lambda meth=meth, jac=jac, f=f: peer_solve(plant, run, T_p, meth, jac=jac, f=f), reps
        )
        peers[label] = (t_m, Xp)
        txt, worst = compare(L, X_acs, X_acs[-1], Xp[-1])
        print(
            f"  {label}: median {fmt_t(t_m)} of {reps} ({fmt_t(t_m / T_p)} per simulated s, "
            f"{nfev} RHS evals, {njev} Jacobians); per-sim-s cost / acs: "
            f"{(t_m / T_p) / (t_acs_p / T_p):.1f}x (same {T_p:g} s window), "
            f"{(t_m / T_p) / (t_acs / T):.1f}x (vs acs {T:g} s average)"
        )
        print(f"     |x_acs({T_p:g} s) - x_peer({T_p:g} s)| / group scale: {txt}")
    tight = "DOP853 on plant.f_xdot"
    X_t = peers[tight][1]
    spread = max(
        compare(L, X_acs, Xp[-1], X_t[-1])[1] for k, (_, Xp) in peers.items() if k != tight
    )
    _, acc = compare(L, X_acs, X_acs[-1], X_t[-1])
    print(
        f"accuracy: acs vs tightest peer ({tight}) at {T_p:g} s, worst group: {acc:.1e}; "
        f"spread of the other peers around it: {spread:.1e}"
    )
    q_norm = abs(np.linalg.norm(X_t[-1, :4]) - 1.0)
    print(f"          (peer quaternion norm error at {T_p:g} s: {q_norm:.1e}; acs renormalises)")
    SUMMARY.append(
        (
            f"4 simulate {T:g} s (acs) / peer per-sim-s",
            f"{fmt_t(t_acs / T)}/sim-s",
            f"{fmt_t(peers[tight][0] / T_p)}/sim-s DOP853 ({T_p:g} s)",
            f"{(peers[tight][0] / T_p) / (t_acs / T):.1f}x",
        )
    )
    SUMMARY.append(
        (
            f"4 simulate same {T_p:g} s window",
            fmt_t(t_acs_p),
            f"{fmt_t(peers[tight][0])} DOP853",
            f"{peers[tight][0] / t_acs_p:.1f}x",
        )
    )
    bdf = "BDF + dyn.jac on plant.f_xdot"
    SUMMARY.append(
        (
            f"4 simulate same {T_p:g} s window",
            fmt_t(t_acs_p),
            f"{fmt_t(peers[bdf][0])} BDF+jac",
            f"{peers[bdf][0] / t_acs_p:.1f}x",
        )
    )
    SUMMARY.append(
        (
            f"4 final-state diff acs-DOP853 @{T_p:g} s",
            f"{acc:.1e} (rel. group scale)",
            f"peer spread {spread:.1e}",
            "",
        )
    )

    # Conservation with the damping switched off (and no orbit): free motion.
    plant_u = NonlinearPlant(undamped(sc), formulation=scen.formulation)
    Lu = plant_u.layout
    x0 = plant_u.initial_state(omega=np.deg2rad([0.5, 1.0, -0.5]), phi_dot={"panel": 0.01})
    x0[Lu.s.start + 1] = 0.01  # antenna mode 1
    x0[Lu.s.start + 1 + 12 + 1] = 0.01  # panel mode 2
    run_u = OpenLoopRun(x0=x0, duration=T, output_step=run.output_step, step=run.step)
    print(
        "undamped copy (zeta = 0, hinge damper 0, orbit None), no inputs, free motion from "
        "omega = (0.5, 1, -0.5) deg/s, hinge rate 0.01 rad/s, two modes at 0.01 "
        "(as tests/model/test_conservation.py):"
    )
    t0 = time.perf_counter()
    res_u = simulate_open_loop(plant_u, run_u)
    t_u = time.perf_counter() - t0
    dE, dH = drift(plant_u, res_u.x)
    dE_p, dH_p = drift(plant_u, res_u.x[: n_p + 1])
    print(
        f"  acs over {T:g} s ({fmt_t(t_u)}): energy drift {dE:.1e}, momentum drift {dH:.1e} "
        f"(relative, max over the run); over the first {T_p:g} s: {dE_p:.1e}, {dH_p:.1e}"
    )
    SUMMARY.append((f"4 undamped drift E / H, acs {T:g} s", f"{dE:.1e} / {dH:.1e}", "", ""))
    SUMMARY.append((f"4 undamped drift E / H, acs {T_p:g} s", f"{dE_p:.1e} / {dH_p:.1e}", "", ""))
    dyn_u = plant_dynamics(plant_u)
    undamped_peers = [("DOP853", None), ("BDF", dyn_u.jac)]
    if not quick:
        undamped_peers.append(("Radau", dyn_u.jac))
    for meth, jac in undamped_peers:
        t0 = time.perf_counter()
        Xp, _, _ = peer_solve(plant_u, run_u, T_p, meth, jac=jac)
        t_m = time.perf_counter() - t0
        e, h = drift(plant_u, Xp)
        label = meth + (" + dyn.jac" if jac is not None else "")
        print(
            f"  peer {label} over {T_p:g} s ({fmt_t(t_m)}): energy drift {e:.1e}, "
            f"momentum drift {h:.1e}"
        )
        SUMMARY.append((f"4 undamped drift E / H, {T_p:g} s", "", f"{e:.1e} / {h:.1e} {label}", ""))


# ---------------------------------------------------------------------------- main
def bench_speed_terms(quick: bool) -> None:
    section("5. seed satellite RHS: closed-form speed terms vs automatic differentiation")
    sc = load_model(MODEL)
    slew = load_scenario(ROOT / "designs" / "scenarios" / "slew_30deg.toml", orbit=sc.orbit)
    wheels = slew.actuators.wheels.wheel_set()
    K, rounds = 200, (11 if quick else 101)
    rng = np.random.default_rng(0)
    built = {}
    for ad in (False, True):
        plant = NonlinearPlant(sc, gravity_gradient=False, wheels=wheels, ad_reference=ad)
        L = plant.layout
        x = plant.initial_state()
        x[L.s] = rng.normal(size=L.ns) * 0.01
        x[L.u] = rng.normal(size=L.nu) * 0.01
        x[L.wheels] = rng.normal(size=L.n_wheels)
        w = rng.normal(size=L.nw) * 0.1
        dyn = plant_dynamics(plant)
        f_map, compiled = compile_function(dyn.f_graph.map(K, "serial"), opt=vector_opt())
        X, W = np.tile(x[:, None], (1, K)), np.tile(w[:, None], (1, K))
        f_map(X, W)
        built[ad] = (plant, dyn, f_map, compiled, X, W)
    times: dict[bool, list[float]] = {False: [], True: []}
    for _ in range(rounds):
        for ad, (_p, _d, f_map, _c, X, W) in built.items():
            t0 = time.perf_counter()
            f_map(X, W)
            times[ad].append((time.perf_counter() - t0) / K)
    per = {ad: statistics.median(v) for ad, v in times.items()}
    x0, w0 = built[False][4][:, 0], built[False][5][:, 0]
    xd = {ad: np.array(b[1].f(x0, w0)).ravel() for ad, b in built.items()}
    diff = np.max(np.abs(xd[False] - xd[True])) / np.max(np.abs(xd[True]))
    n_ldl = ldl_solver(built[False][0].layout.nu).n_instructions()
    for ad, label in ((True, "AD reference"), (False, "closed form (default)")):
        plant, _d, _f, compiled, *_ = built[ad]
        print(
            f"{label:>22}: f_mass_rhs {plant.f_mass_rhs.n_instructions():>6} casadi instructions "
            f"(+ LDL^T {n_ldl}); compiled x_dot {fmt_t(per[ad])} per call "
            f"(median of {rounds} x {K}{'' if compiled else ', NOT compiled'})"
        )
    print(f"x_dot agreement: {diff:.1e} relative")
    SUMMARY.append(
        (
            "5 seed RHS closed form",
            f"{fmt_t(per[False])}/call",
            f"AD {fmt_t(per[True])}/call",
            f"{per[True] / per[False]:.2f}x; instructions "
            f"{built[True][0].f_mass_rhs.n_instructions()} -> "
            f"{built[False][0].f_mass_rhs.n_instructions()}",
        )
    )


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="short horizons, fewer repeats (< 2 min)")
    p.add_argument("--horizon", type=float, help="acs simulation horizon, s (1000; quick 100)")
    p.add_argument("--peer-horizon", type=float, help="solve_ivp horizon, s (20; quick 2)")
    p.add_argument("--only", type=int, nargs="*", choices=(1, 2, 3, 4, 5), help="sections to run")
    args = p.parse_args(argv)
    T = args.horizon or (100.0 if args.quick else 1000.0)
    T_p = args.peer_horizon or (2.0 if args.quick else 20.0)
    only = set(args.only or (1, 2, 3, 4, 5))
    t_start = time.perf_counter()
    import os

    import casadi
    import scipy

    print(
        f"bench_plant ({'quick' if args.quick else 'full'}): python {sys.version.split()[0]}, "
        f"numpy {np.__version__}, scipy {scipy.__version__}, casadi {casadi.__version__}; "
        f"{os.cpu_count()} CPUs, load average at start "
        + " ".join(f"{x:.2f}" for x in os.getloadavg())
    )
    if 1 in only:
        bench_invariants(args.quick)
    if 2 in only:
        bench_rhs(args.quick)
    if 3 in only:
        bench_linearise(args.quick)
    if 4 in only:
        bench_simulation(args.quick, T, T_p)
    if 5 in only:
        bench_speed_terms(args.quick)
    section("summary (ratio = peer / acs unless stated; nothing is asserted)")
    w0 = max(len(r[0]) for r in SUMMARY)
    w1 = max(len(r[1]) for r in SUMMARY)
    w2 = max(len(r[2]) for r in SUMMARY)
    print(f"{'item':<{w0}}  {'acs':<{w1}}  {'peer':<{w2}}  ratio")
    for item, a, b, r in SUMMARY:
        print(f"{item:<{w0}}  {a:<{w1}}  {b:<{w2}}  {r}")
    print(
        f"total benchmark wall time: {fmt_t(time.perf_counter() - t_start)}; load average "
        "at end " + " ".join(f"{x:.2f}" for x in os.getloadavg())
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
