"""Benchmark: MPC time per closed-loop step (run ``python tests/benchmarks/bench_mpc.py``).

The problem of the design issue: the seed satellite truncated to 4, 20 and 50 kept modes
(half per appendage; the model's mode counts are raised in memory where needed), sampled at
10 Hz without delay, horizon N = 20, |T| <= 0.2 N m per axis, Bryson weights as in
``designs/seed_mpc.toml``, terminal cost = DARE solution. Each formulation flies the same
closed loop on the truncated sampled plant from a 3 deg attitude error on every axis (the
torque bounds are active for the first ~20 s) for ``--steps`` samples:

* ``osqp-condensed`` and ``osqp-sparse``: :class:`acs.design.mpc.MpcController` (Kalman
  estimator included in the timed step, warm-started OSQP, only vectors updated);
* ``python-control``: ``control.optimal.create_mpc_iosystem`` on the same discrete model,
  weights and bounds, with full state feedback, timed as the closed-loop simulation calls
  it (``output`` then ``dynamics``: two trajectory optimisations per step), for a few steps
  only (``--pc-steps``, and at most ``--pc-budget`` s per mode count).

Prints median and max time per step for each, the ratio to python-control, and the largest
command difference between the formulations. Not collected by pytest (the name does not
start with ``test``).
"""

from __future__ import annotations

import argparse
import copy
import math
import time
import tomllib
from pathlib import Path

import control as ct
import numpy as np

from acs.design.kalman import Gyro, ProcessNoise, Sensors, StarTracker, design_estimator
from acs.design.lqg import LqrWeights
from acs.design.mpc import MpcController, MpcSettings, design_mpc
from acs.design.mpc_qp import QpFormulation
from acs.design.synthesis_model import design_plant, sample
from acs.io.model_file import parse_model
from acs.model.truncated_model import Truncation, linear_model
from acs.model.truncation import TruncationRule

ROOT = Path(__file__).resolve().parents[2]
#: Initial attitude error on every axis (deg): large enough for the torque bounds to be
#: active for the first ~20 s of the run.
X0_DEG = 3.0
DEG = math.pi / 180.0


def spacecraft(n_modes: int):  # noqa: ANN201
    """The seed satellite with at least ``n_modes / 2`` cantilever modes per appendage."""
    doc = tomllib.loads((ROOT / "models" / "seed_sat.toml").read_text())
    doc = copy.deepcopy(doc)
    half = n_modes // 2
    for app in doc["appendage"]:
        src = app["modal_data"]
        key = "beam" if "beam" in src else "panel"
        src[key]["n_modes"] = max(int(src[key]["n_modes"]), half)
    return parse_model(doc, where="seed_sat (bench)", base_dir=ROOT / "models")


def problem(n_modes: int, horizon: int):  # noqa: ANN201
    sc = spacecraft(n_modes)
    lin, _ = linear_model(
        sc, truncation=Truncation(default=TruncationRule.parse(f"modes={n_modes // 2}"))
    )
    plant = design_plant(lin)
    sampled = sample(plant, dt=0.1, delay=0.0)
    arcsec = DEG / 3600
    sensors = Sensors(
        star_tracker=StarTracker(noise=(3 * arcsec, 3 * arcsec, 20 * arcsec)),
        gyro=Gyro(arw=0.005 * DEG / 60),
    )
    est = design_estimator(plant, sampled, sensors=sensors, noise=ProcessNoise(torque=(1e-3,) * 3))
    w = LqrWeights(
        theta_max=(0.36 * DEG,) * 3,
        omega_max=(0.09 * DEG,) * 3,
        torque_max=(0.2,) * 3,
        elastic_energy_max=1e-3,
    )
    return plant, sampled, est, w


def fly_osqp(plant, sampled, est, w, form: QpFormulation, steps: int, horizon: int):  # noqa: ANN001, ANN201
    s = MpcSettings(horizon=horizon, torque_max=(0.2,) * 3, formulation=form)
    d = design_mpc(plant, sampled, est, w, s)
    ctrl = MpcController(d)
    names = list(plant.state_names)
    iy = [names.index(n) for n in est.measurement_names]
    x = np.zeros(sampled.n)
    x[0:3] = X0_DEG * DEG
    times, us = [], []
    for _ in range(steps):
        t0 = time.perf_counter()
        u = ctrl.command(x[iy], np.zeros(3), np.zeros(3))
        times.append(time.perf_counter() - t0)
        us.append(u)
        x = sampled.Phi @ x + sampled.G0 @ u
    return np.array(times), np.array(us), ctrl, d


def fly_python_control(sampled, d, steps: int, budget: float, horizon: int):  # noqa: ANN001, ANN201
    m = d.model
    sys = ct.ss(m.Phi, m.G, np.eye(m.na), 0, dt=sampled.dt)
    # N + 1 time points: python-control sums the stage cost over x_0..x_N (and u_N, which is
    # zero at the optimum), so the terminal weight P - Q makes the two costs identical.
    timepts = np.arange(horizon + 1) * sampled.dt
    cost = ct.optimal.quadratic_cost(sys, m.Q, m.R)
    term = ct.optimal.quadratic_cost(sys, m.P - m.Q, None)
    cons = [ct.optimal.input_range_constraint(sys, -m.torque_max, m.torque_max)]
    ctrl = ct.optimal.create_mpc_iosystem(sys, timepts, cost, cons, terminal_cost=term)
    x = np.zeros(m.na)
    x[0:3] = X0_DEG * DEG
    xc = np.zeros(ctrl.nstates)
    times, us = [], []
    t_start = time.perf_counter()
    for k in range(steps):
        t0 = time.perf_counter()
        u = np.asarray(ctrl.output(k * sampled.dt, xc, x)).ravel()
        xc = np.asarray(ctrl.dynamics(k * sampled.dt, xc, x)).ravel()
        times.append(time.perf_counter() - t0)
        us.append(u)
        x = m.Phi @ x + m.G @ u
        if time.perf_counter() - t_start > budget:
            break
    return np.array(times), np.array(us)


def same_state(d, u_pc0: np.ndarray) -> float:  # noqa: ANN001
    """Largest difference between python-control's first command and the condensed OSQP
    MPC's at the same initial state (full state, no estimator)."""
    ctrl = MpcController(d)
    x = np.zeros(d.model.na)
    x[0:3] = X0_DEG * DEG
    u, _ = ctrl.solve_at(x)  # at a torque bound on every axis
    return float(np.abs(u - u_pc0).max())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--modes", type=int, nargs="+", default=[4, 20, 50])
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--horizon", type=int, default=20)
    ap.add_argument("--pc-steps", type=int, default=3)
    ap.add_argument("--pc-budget", type=float, default=120.0)
    args = ap.parse_args()
    print(f"horizon {args.horizon}, 10 Hz, |T| <= 0.2 N m, {args.steps} closed-loop steps")
    print(
        f"{'modes':>5} {'states':>6} {'method':<16} {'median ms':>10} {'p95 ms':>8} "
        f"{'max ms':>9} {'x faster than python-control':>29}"
    )
    for nm in args.modes:
        plant, sampled, est, w = problem(nm, args.horizon)
        res, stats = {}, {}
        for form in (QpFormulation.CONDENSED, QpFormulation.SPARSE):
            t, u, ctrl, d = fly_osqp(plant, sampled, est, w, form, args.steps, args.horizon)
            res[form.value] = (t, u)
            stats[form.value] = ctrl.summary()["counts"]
            its = [i.iterations for i in ctrl.log]
            sat = int(np.sum(np.any(np.isclose(np.abs(u), 0.2), axis=1)))
            stats[form.value]["iterations median/max"] = f"{np.median(its):g}/{max(its)}"
            stats[form.value]["steps at a torque bound"] = sat
        t_pc, u_pc = fly_python_control(sampled, d, args.pc_steps, args.pc_budget, args.horizon)
        pc_med = float(np.median(t_pc))
        rows = [(f"osqp-{k}", v[0]) for k, v in res.items()] + [("python-control", t_pc)]
        for name, t in rows:
            print(
                f"{nm:>5} {sampled.n:>6} {name:<16} {1e3 * np.median(t):>10.3f} "
                f"{1e3 * np.percentile(t, 95):>8.3f} {1e3 * np.max(t):>9.3f} "
                f"{pc_med / np.median(t):>29.0f}"
            )
        du = np.abs(res["condensed"][1] - res["sparse"][1]).max()
        dpc = same_state(d, u_pc[0])
        print(
            f"      condensed vs sparse max |du| over the run = {du:.2e} N m; first command "
            f"vs python-control at the same state: {dpc:.2e} N m; OSQP statuses {stats}"
        )


if __name__ == "__main__":
    main()
