"""Benchmark: open-loop ``acs simulate`` engine vs the previous one (``python
tests/benchmarks/bench_open_loop.py``).

Both integrate the same plant with the same ETDRK4 step and refresh policy, in the same run:

* ``engine``: :func:`acs.sim.open_loop.simulate_open_loop` - the closed-loop interval
  integrator (matrices set once per relinearisation, a compiled ``mapaccum`` of
  ``STEPS_PER_CALL`` steps, several output samples per call);
* ``per-sample``: the previous loop, :class:`acs.sim.etd.ETDRK4` ``advance`` once per output
  sample (matrices converted numpy -> casadi every call, step block not compiled).

Case: the seed satellite (every mode kept, damping and orbit removed) in free motion from
the conservation test's initial state (bus rates ~1 deg/s, hinge swinging, two modes
excited), ``--duration`` s at ``--step`` s, output every 0.1 s. Prints wall time (median of
``--repeat``; the first run of the engine includes any compilation and is shown apart), the
ratio, the real-time factor, the energy drift of each and their largest state difference.
The peer is the old path; the comparison with Basilisk is ``bench_basilisk.py``. Not
collected by pytest.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from acs.model.nonlinear import NonlinearPlant  # noqa: E402
from acs.sim.etd import ETDRK4  # noqa: E402
from acs.sim.open_loop import OpenLoopRun, simulate_open_loop  # noqa: E402
from acs.sim.plant_dynamics import plant_dynamics  # noqa: E402
from tests.model.conftest_models import seed_sat  # noqa: E402
from tests.model.test_conservation import undamped  # noqa: E402


def setup(duration: float, step: float) -> tuple[NonlinearPlant, OpenLoopRun]:
    plant = NonlinearPlant(undamped(seed_sat()))
    L = plant.layout
    x0 = plant.initial_state(omega=np.deg2rad([0.5, 1.0, -0.5]), phi_dot={"panel": 0.01})
    x0[L.s.start + 1] = 0.01
    x0[L.s.start + 1 + 12 + 1] = 0.01
    return plant, OpenLoopRun(x0=x0, duration=duration, output_step=0.1, step=step)


def per_sample(plant: NonlinearPlant, run: OpenLoopRun) -> tuple[np.ndarray, np.ndarray]:
    """The previous open-loop loop (no inputs in this case)."""
    L = plant.layout
    n_out = int(round(run.duration / run.output_step))
    sub = max(1, int(np.ceil(run.output_step / run.step - 1e-9)))
    dyn = plant_dynamics(plant)
    integ = ETDRK4(
        dyn.f,
        dyn.jac,
        h=run.output_step / sub,
        angle_idx=np.arange(L.s.start, L.s.start + L.nh),
        rate_idx=np.arange(L.u.start, L.u.start + 3 + L.nh),
        quat_idx=L.quat,
        policy=run.policy,
    )
    X = np.empty((n_out + 1, L.nx))
    X[0] = run.x0
    w = np.zeros(L.nw)
    for k in range(n_out):
        X[k + 1] = integ.advance(X[k], w, sub)[:, -1]
    T, V = (np.array(a).ravel() for a in plant.f_energy.map(n_out + 1)(X.T))
    return X, T + V


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--step", type=float, default=0.0025)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    plant, run = setup(args.duration, args.step)
    t0 = time.perf_counter()
    res = simulate_open_loop(plant, run)
    first = time.perf_counter() - t0
    t_new, t_old = [], []
    for _ in range(args.repeat):  # interleaved
        t0 = time.perf_counter()
        res = simulate_open_loop(plant, run)
        t_new.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        X_old, E_old = per_sample(plant, run)
        t_old.append(time.perf_counter() - t0)
    new, old = statistics.median(t_new), statistics.median(t_old)
    dE_new = float(np.max(np.abs(res.energy - res.energy[0])) / res.energy[0])
    dE_old = float(np.max(np.abs(E_old - E_old[0])) / E_old[0])
    dx = float(np.max(np.abs(res.x - X_old)))
    print(
        f"seed satellite free motion, {args.duration:g} s at h = {1e3 * args.step:g} ms, "
        f"{plant.layout.nx} states, compiled RHS/loop: {res.compiled}/{res.compiled_loop}, "
        f"relinearisations "
        f"{res.n_relinearisations}"
    )
    print(f"engine     first run {first:7.2f} s (compilation included, if any)")
    print(
        f"engine     median {new:7.2f} s ({args.duration / new:7.1f}x real time), "
        f"energy drift {dE_new:.2e}"
    )
    print(
        f"per-sample median {old:7.2f} s ({args.duration / old:7.1f}x real time), "
        f"energy drift {dE_old:.2e}"
    )
    print(f"speed-up {old / new:.2f}x; largest state difference {dx:.2e}")


if __name__ == "__main__":
    main()
