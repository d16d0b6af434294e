"""Benchmark: MPC step overhead over raw condensed OSQP (run it with python).

Same problem as ``bench_mpc.py`` (seed satellite at 4/20/50 kept modes, 10 Hz, N = 20,
|T| <= 0.2 N m, 3 deg initial error: the torque bounds are active for the first ~20 s).
Three solvers run interleaved step by step, so every one sees the same machine load:

* ``acs``: :meth:`acs.design.mpc.MpcController.command` (condensed) - estimator update,
  incremental QP update (:mod:`acs.design.mpc_update`), shifted warm start, solve, clip,
  log, estimator time update;
* ``acs full update``: the same controller sending q, l and u every step (the QP-vector
  part of the old path; the other per-step savings of this change are in both);
* ``raw OSQP``: an OSQP instance with the same P, A, bounds and settings, given the same
  ``xi0`` as the controller at that step: ``update(q=Fx @ xi0)``, ``solve()``; nothing else.

Prints the median and 95th percentile time per step, the median OSQP iterations and the
ratios to raw OSQP (targets of issue 16: acs <= 0.2 ms at 4/20/50 modes and <= 1.3x raw).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import osqp

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_mpc import DEG, X0_DEG, problem  # noqa: E402

from acs.design.mpc import MpcController, MpcSettings, design_mpc  # noqa: E402
from acs.design.mpc_qp import QpFormulation  # noqa: E402


def _full(ctrl: MpcController):  # noqa: ANN202
    def changes(xi0, alpha, u_ff, omega_ref, h0):  # noqa: ANN001, ANN202
        v = ctrl.qp.vectors(xi0, alpha, u_ff, omega_ref, h0)
        return {"q": v.q, "l": v.l, "u": v.u}

    return changes


def run(n_modes: int, steps: int, horizon: int) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    plant, sampled, est, w = problem(n_modes, horizon)
    s = MpcSettings(horizon=horizon, torque_max=(0.2,) * 3, formulation=QpFormulation.CONDENSED)
    d = design_mpc(plant, sampled, est, w, s)
    fast, old = MpcController(d), MpcController(d)
    old._update.changes = _full(old)
    qp = fast.qp
    raw = osqp.OSQP()
    v0 = qp.vectors(np.zeros(d.model.na), *(np.zeros(3),) * 4)
    raw.setup(
        qp.P,
        v0.q,
        qp.A,
        v0.l,
        v0.u,
        eps_abs=s.eps_abs,
        eps_rel=s.eps_rel,
        max_iter=s.max_iter,
        polishing=s.polishing,
        warm_starting=True,
        verbose=False,
    )
    Fx = np.ascontiguousarray(qp.Fx)
    xis: list[np.ndarray] = []
    inner = fast._solve

    def spy(xi0, *a):  # noqa: ANN001, ANN002, ANN202
        xis.append(xi0)
        return inner(xi0, *a)

    fast._solve = spy
    names = list(plant.state_names)
    iy = [names.index(n) for n in est.measurement_names]
    x = np.zeros(sampled.n)
    x[0:3] = X0_DEG * DEG
    z3 = np.zeros(3)
    t = {k: [] for k in ("acs", "acs full update", "raw OSQP")}
    its = {k: [] for k in t}
    for _ in range(steps):
        t0 = time.perf_counter()
        u = fast.command(x[iy], z3, z3)
        t1 = time.perf_counter()
        old.command(x[iy], z3, z3)
        t2 = time.perf_counter()
        raw.update(q=Fx @ xis[-1])
        r = raw.solve()
        t3 = time.perf_counter()
        t["acs"].append(t1 - t0)
        t["acs full update"].append(t2 - t1)
        t["raw OSQP"].append(t3 - t2)
        its["acs"].append(fast.log[-1].iterations)
        its["acs full update"].append(old.log[-1].iterations)
        its["raw OSQP"].append(int(r.info.iter))
        x = sampled.Phi @ x + sampled.G0 @ u
    return {k: (np.array(t[k]), np.array(its[k])) for k in t}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--modes", type=int, nargs="+", default=[4, 20, 50])
    ap.add_argument("--steps", type=int, default=600)
    ap.add_argument("--horizon", type=int, default=20)
    args = ap.parse_args()
    print(f"horizon {args.horizon}, 10 Hz, |T| <= 0.2 N m, {args.steps} closed-loop steps")
    print(f"{'modes':>5} {'solver':<16} {'median ms':>10} {'p95 ms':>8} {'iter':>5} {'/raw':>6}")
    for nm in args.modes:
        res = run(nm, args.steps, args.horizon)
        raw_med = float(np.median(res["raw OSQP"][0]))
        for name, (tt, it) in res.items():
            med = float(np.median(tt))
            print(
                f"{nm:>5} {name:<16} {1e3 * med:>10.4f} {1e3 * np.percentile(tt, 95):>8.4f} "
                f"{np.median(it):>5g} {med / raw_med:>6.2f}"
            )


if __name__ == "__main__":
    main()
