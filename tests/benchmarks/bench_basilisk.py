"""Benchmark: ``acs simulate`` against Basilisk on a hub + hinged rigid panel
(``python tests/benchmarks/bench_basilisk.py [--duration 1000] [--repeat 3]``).

The case (``tests/sim/hub_panel.py``): a 750 kg hub (CoM offset, full inertia tensor) and a
40 kg rigid panel on a tilted hinge with a spring (50 N m/rad) and a damper (0.1 N m s/rad),
free motion from body rates ~1 deg/s and a 5 deg hinge angle, ``--duration`` s, output every
0.1 s. The same physics on both sides:

* **Basilisk** (``pip install bsk``; an optional peer: without it the Basilisk runs are
  skipped with a message): ``spacecraft.Spacecraft`` hub with a
  ``spinningBodyOneDOFStateEffector`` (mass, inertia about its CoM, hinge point and axis,
  spring ``k``, damper ``c``), Basilisk's default RK4 at 10 ms (the run timed) and at 1 ms
  (its fine reference), states recorded every 0.1 s;
* **acs**: a model file and a scenario written to a temporary folder (docs/model-format.md
  §6.6, docs/scenarios.md), run through ``acs simulate`` end to end (a fresh interpreter:
  start-up, model, simulation, CSV) and through the Python API in process (warm: the first
  run, which may compile, is shown apart), at its default step and at ``--acs-steps``; the
  fine reference is the API at 1 ms with the refresh thresholds alone (``refresh=None``).

Printed per run: wall and CPU seconds of the simulation itself (Basilisk's
``ExecuteSimulation``; acs's ``simulate_open_loop``, or the CLI's ``elapsed_s`` and the whole
process), times real time, the ratio against Basilisk RK4 at 10 ms measured in the same run,
and the largest hinge-angle and attitude errors over the output grid against both fine
references. The cross-check of the two fine references (acs 1 ms against Basilisk 1 ms) is
the independent oracle that both model the same physics. The load average is printed:
absolute times on a shared machine are inflated; the ratios are the figures to compare.
Not collected by pytest.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from tests.sim.hub_panel import HubPanel, attitude_error, model_toml, scenario_toml  # noqa: E402

OUTPUT_STEP = 0.1


class Track:
    """Hinge angle and attitude quaternion (scalar first) on the output grid."""

    def __init__(self, theta: np.ndarray, quat: np.ndarray) -> None:
        self.theta, self.quat = np.asarray(theta), np.asarray(quat)

    def errors(self, ref: Track) -> tuple[float, float]:
        n = min(self.theta.size, ref.theta.size)
        d_theta = float(np.max(np.abs(self.theta[:n] - ref.theta[:n])))
        d_att = float(np.max(attitude_error(self.quat[:n], ref.quat[:n])))
        return d_theta, d_att


# -- Basilisk ------------------------------------------------------------------------------


def basilisk_available() -> bool:
    try:
        import Basilisk  # noqa: F401
    except ImportError:
        return False
    return True


def basilisk_run(c: HubPanel, *, step: float, duration: float) -> tuple[Track, float, float]:
    """Basilisk RK4 (its default integrator) at ``step``; (track, wall s, CPU s) of
    ``ExecuteSimulation``."""
    from Basilisk.simulation import spacecraft, spinningBodyOneDOFStateEffector
    from Basilisk.utilities import RigidBodyKinematics, SimulationBaseClass, macros

    def col(v: tuple[float, ...]) -> list[list[float]]:
        return [[float(x)] for x in v]

    sim = SimulationBaseClass.SimBaseClass()
    proc = sim.CreateNewProcess("dynamics")
    proc.addTask(sim.CreateNewTask("task", macros.sec2nano(step)))
    sc = spacecraft.Spacecraft()
    sc.ModelTag = "hub"
    sc.hub.mHub = c.hub_mass
    sc.hub.r_BcB_B = col(c.hub_com)
    sc.hub.IHubPntBc_B = [list(r) for r in c.hub_inertia]
    sc.hub.sigma_BNInit = col((0.0, 0.0, 0.0))
    sc.hub.omega_BN_BInit = col(c.omega0)
    panel = spinningBodyOneDOFStateEffector.SpinningBodyOneDOFStateEffector()
    panel.ModelTag = "panel"
    panel.mass = c.panel_mass
    panel.IPntSc_S = [list(r) for r in c.panel_inertia]
    panel.dcm_S0B = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]  # S0 = B
    panel.r_ScS_S = col(c.panel_com)
    panel.r_SB_B = col(c.hinge_point)
    panel.sHat_S = col(c.hinge_axis)
    panel.k, panel.c = c.spring, c.damper
    panel.thetaInit, panel.thetaDotInit = c.theta0, c.theta_dot0
    sc.addStateEffector(panel)
    sim.AddModelToTask("task", sc)
    sim.AddModelToTask("task", panel)
    rec_sc = sc.scStateOutMsg.recorder(macros.sec2nano(OUTPUT_STEP))
    rec_panel = panel.spinningBodyOutMsg.recorder(macros.sec2nano(OUTPUT_STEP))
    sim.AddModelToTask("task", rec_sc)
    sim.AddModelToTask("task", rec_panel)
    sim.InitializeSimulation()
    sim.ConfigureStopTime(macros.sec2nano(duration))
    w0, c0 = time.perf_counter(), time.process_time()
    sim.ExecuteSimulation()
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    sigma = np.array(rec_sc.sigma_BN)
    # Euler parameters of sigma_BN: the attitude of B relative to N, acs's q_IB convention
    # (the cross-check of the fine references confirms it: a conjugate would differ by
    # twice the attitude)
    quat = np.array([RigidBodyKinematics.MRP2EP(s) for s in sigma])
    return Track(np.array(rec_panel.theta), quat), wall, cpu


# -- acs -----------------------------------------------------------------------------------


def acs_setup(c: HubPanel, folder: Path, duration: float) -> tuple[Path, Path]:
    model, scenario = folder / "hub_panel.toml", folder / "free_motion.toml"
    model.write_text(model_toml(c), encoding="utf-8")
    scenario.write_text(scenario_toml(c, duration=duration, output_step=OUTPUT_STEP), "utf-8")
    return model, scenario


def acs_api(model: Path, scenario: Path, *, step: float | None, refresh: bool = True):  # noqa: ANN201
    """In process; (track, wall s, CPU s, result, step used)."""
    from acs.io.model_file import load_model
    from acs.io.openloop_file import load_openloop
    from acs.sim.open_loop import simulate_open_loop

    plant, run = load_openloop(scenario).build(load_model(model))
    if step is not None:
        run = replace(run, step=step)
    if not refresh:
        run = replace(run, refresh=None)
    w0, c0 = time.perf_counter(), time.process_time()
    res = simulate_open_loop(plant, run)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    L = plant.layout
    return Track(res.x[:, L.s.start], res.x[:, L.quat]), wall, cpu, res, run.step


def acs_cli(model: Path, scenario: Path, out: Path, *, step: float | None):  # noqa: ANN201
    """``acs simulate`` in a fresh interpreter; (track, simulation wall s, process wall s,
    process CPU s)."""
    cmd = [sys.executable, "-m", "acs.cli.main", "simulate", str(model), "--scenario",
           str(scenario), "--out", str(out), "--force", "--json"]  # fmt: skip
    if step is not None:
        cmd += ["--step", repr(step)]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    w0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, check=True, cwd=ROOT)
    wall = time.perf_counter() - w0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    summary = json.loads(proc.stdout)
    with out.open(encoding="utf-8") as fh:
        names = fh.readline().strip().split(",")
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    col = {n: i for i, n in enumerate(names)}
    quat = data[:, [col["quat_w"], col["quat_x"], col["quat_y"], col["quat_z"]]]
    return Track(data[:, col["panel_phi"]], quat), float(summary["elapsed_s"]), wall, cpu


# -- report --------------------------------------------------------------------------------


def line(name: str, wall: float, cpu: float | None, duration: float,
         peer: tuple[float, float] | None, errs: list[tuple[float, float]]) -> str:  # fmt: skip
    cpu_s = f"{cpu:7.3f}" if cpu is not None else "      -"
    ratio = f"{peer[0] / wall:6.2f}x" if peer else "      -"
    ratio_cpu = f"{peer[1] / cpu:6.2f}x" if peer and cpu else "      -"
    acc = "  ".join(f"{a:8.1e} {b:8.1e}" for a, b in errs)
    return f"{name:36s} {wall:7.3f} {cpu_s} {duration / wall:7.0f}x {ratio} {ratio_cpu}  {acc}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=1000.0)
    ap.add_argument("--repeat", type=int, default=3, help="timed runs (median)")
    ap.add_argument("--acs-steps", type=float, nargs="*", default=[0.01, 0.05])
    ap.add_argument("--no-cli", action="store_true", help="skip the end-to-end CLI runs")
    args = ap.parse_args()
    c, T, R = HubPanel(), args.duration, args.repeat
    print(f"hub + hinged rigid panel, {T:g} s free motion, output every {OUTPUT_STEP} s; "
          f"load average {os.getloadavg()[0]:.1f} ({os.cpu_count()} cores)")  # fmt: skip
    rows: list[tuple[str, float, float | None, Track]] = []
    bsk_ref = bsk_peer = None
    if basilisk_available():
        from importlib.metadata import version

        print(f"Basilisk {version('bsk')}")
        bsk_ref, _, _ = basilisk_run(c, step=0.001, duration=T)
        runs = [basilisk_run(c, step=0.01, duration=T) for _ in range(R)]
        wall = statistics.median(r[1] for r in runs)
        cpu = statistics.median(r[2] for r in runs)
        bsk_peer = (wall, cpu)
        rows.append(("Basilisk RK4 10 ms", wall, cpu, runs[0][0]))
    else:
        print("Basilisk not installed (pip install bsk): the peer is skipped")
    with tempfile.TemporaryDirectory() as tmp:
        model, scenario = acs_setup(c, Path(tmp), T)
        acs_ref = acs_api(model, scenario, step=0.001, refresh=False)[0]
        for step in [None, *args.acs_steps]:
            first = acs_api(model, scenario, step=step)
            timed = [acs_api(model, scenario, step=step) for _ in range(R)]
            h = first[4]
            label = f"acs API {1e3 * h:g} ms" + (" (default)" if step is None else "")
            res = first[3]
            print(f"{label}: first run {first[1]:.2f} s wall (compilation included, if "
                  f"any); relinearisations {res.n_relinearisations}, refreshes skipped "
                  f"{res.n_refresh_skipped}, compiled RHS/loop {res.compiled}/"
                  f"{res.compiled_loop}")  # fmt: skip
            wall = statistics.median(r[1] for r in timed)
            cpu = statistics.median(r[2] for r in timed)
            rows.append((label, wall, cpu, timed[0][0]))
            if not args.no_cli:
                out = Path(tmp) / "out.csv"
                acs_cli(model, scenario, out, step=step)  # warm (compilation, caches)
                cli = [acs_cli(model, scenario, out, step=step) for _ in range(R)]
                sim_wall = statistics.median(r[1] for r in cli)
                proc_wall = statistics.median(r[2] for r in cli)
                proc_cpu = statistics.median(r[3] for r in cli)
                name = f"acs simulate {1e3 * h:g} ms" + (" (default)" if step is None else "")
                rows.append((name + " [sim]", sim_wall, None, cli[0][0]))
                rows.append((name + " [process]", proc_wall, proc_cpu, cli[0][0]))
    refs = [("acs 1 ms", acs_ref)] + ([("Basilisk 1 ms", bsk_ref)] if bsk_ref else [])
    head = "  ".join(f"{'vs ' + n:>17s}" for n, _ in refs)
    print(f"\n{'run':36s} {'wall s':>7s} {'CPU s':>7s} {'x real':>8s} {'vs BSK':>7s} "
          f"{'vs BSK':>7s}  {head}")  # fmt: skip
    print(f"{'':36s} {'':7s} {'':7s} {'time':>8s} {'wall':>7s} {'CPU':>7s}  "
          + "  ".join(f"{'hinge':>8s} {'attitude':>8s}" for _ in refs) + "  (rad)")  # fmt: skip
    for name, wall, cpu, track in rows:
        errs = [track.errors(ref) for _, ref in refs]
        print(line(name, wall, cpu, T, bsk_peer, errs))
    if bsk_ref is not None:
        d_theta, d_att = acs_ref.errors(bsk_ref)
        print(f"\ncross-check, acs 1 ms vs Basilisk 1 ms: hinge {d_theta:.1e} rad, attitude "
              f"{d_att:.1e} rad" + ("" if max(d_theta, d_att) < 1e-9 else
                                    "  ** DISAGREE: not the same physics **"))  # fmt: skip


if __name__ == "__main__":
    main()
