"""Benchmark: closed-loop verification speed and accuracy (run it with python).

The example: the seed satellite (bus + 12-mode antenna + hinged 15-mode panel, every mode
kept: 72 plant states + 4 wheel momenta), the bundled 30 deg slew scenario (4-wheel pyramid
with friction, PD with feedforward at 10 Hz) stretched to ``--duration`` s (slew 5-95 s,
then hold). Timed in the same run:

* the verification engine (ETDRK4, one step per 0.1 s sample; the PD law is linear, so the
  fused loop runs: 50 samples per casadi call), in casadi's virtual machine and compiled to
  C (cached build, timed separately), and the ETD2RK option (compiled); each the median
  wall time of ``--repeat`` runs (the machine is shared: medians, and the load is printed);
* the reference loop: the same closed loop (same controller, sensors, allocation, friction
  and drive loops: :class:`acs.sim.integrator.SolveIvpIntegrator`) with
  ``scipy.integrate.solve_ivp`` (RK45, rtol 1e-6, atol 1e-9) per sample, over
  ``--ref-duration`` s (the cost per simulated second is steady: stiffness-limited steps),
  extrapolated to ``--duration`` unless ``--full-ref``;
* accuracy: the pointing error histories against a tight solve_ivp run (DOP853, rtol 1e-10,
  atol 1e-12) over the reference window.

Also times the nadir-pointing scenario (gravity gradient, panel rotating at orbit rate,
sensor noise) with the engine. Not collected by pytest.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import time
from pathlib import Path

import numpy as np

from acs.design.pid import pd_controller
from acs.io.model_file import load_model
from acs.io.scenario_file import load_scenario
from acs.sim.integrator import IntegrationMethod
from acs.verify.scenario import IntegratorSettings
from acs.verify.simulator import build_plant, locked_inertia, simulate_closed_loop

ROOT = Path(__file__).resolve().parents[2]


def run(sc, scn, ctrl, *, repeat: int = 1, **integ):  # noqa: ANN001, ANN003, ANN201
    """``(result, wall time)``; with ``repeat`` the median wall time of that many runs."""
    s = dataclasses.replace(scn, integrator=IntegratorSettings(**integ))
    walls = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = simulate_closed_loop(sc, s, ctrl)
        walls.append(time.perf_counter() - t0)
    return res, float(np.median(walls))


def pointing(res) -> np.ndarray:  # noqa: ANN001
    return np.column_stack([res.columns("theta_"), res.columns("antenna_boresight_")[:, :3]])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=1000.0)
    ap.add_argument("--ref-duration", type=float, default=100.0)
    ap.add_argument("--full-ref", action="store_true", help="reference over --duration too")
    ap.add_argument("--no-tight", action="store_true", help="skip the tight accuracy run")
    ap.add_argument(
        "--repeat", type=int, default=5, help="engine runs per configuration (median reported)"
    )
    args = ap.parse_args()
    load0 = os.getloadavg()
    sc = load_model(ROOT / "models" / "seed_sat.toml")
    slew = load_scenario(ROOT / "designs" / "scenarios" / "slew_30deg.toml", orbit=sc.orbit)
    scn = dataclasses.replace(
        slew,
        duration=args.duration,
        checks=dataclasses.replace(slew.checks, allow_torque_saturation=True),
    )
    t0 = time.perf_counter()
    plant, dyn = build_plant(sc, gravity_gradient=False, wheels=scn.actuators.wheels)
    ctrl = pd_controller(
        locked_inertia(plant, plant.initial_state()),
        bandwidth_hz=0.03,
        zeta=0.7,
        dt=0.1,
        feedforward=True,
    )
    print(
        f"plant: {plant.layout.nx} states ({plant.layout.ns - plant.layout.nh} modes, "
        f"{plant.layout.n_wheels} wheels), compiled RHS: {dyn.compiled}, "
        f"setup {time.perf_counter() - t0:.2f} s; load average {load0[0]:.2f} "
        f"on {os.cpu_count()} cores"
    )
    n = int(round(args.duration / 0.1))

    rep = max(1, args.repeat)
    run(sc, dataclasses.replace(scn, duration=0.2), ctrl)  # one-off graph building
    res_mx, w_mx = run(sc, scn, ctrl, repeat=rep)
    print(
        f"engine (casadi VM)      {args.duration:g} s in {w_mx:7.2f} s: "
        f"{args.duration / w_mx:7.0f}x real time, {1e6 * w_mx / n:6.0f} us/sample, "
        f"{res_mx.info['relinearisations']} relinearisations"
    )
    t0 = time.perf_counter()
    _, w_first = run(sc, dataclasses.replace(scn, duration=0.2), ctrl, compile=True)
    build = time.perf_counter() - t0
    res_c, w_c = run(sc, scn, ctrl, compile=True, repeat=rep)
    print(
        f"engine (compiled C)     {args.duration:g} s in {w_c:7.2f} s: "
        f"{args.duration / w_c:7.0f}x real time, {1e6 * w_c / n:6.0f} us/sample "
        f"(first build/cache load {build:.1f} s); max |diff| to the VM run "
        f"{np.max(np.abs(res_c.data - res_mx.data)):.1e}"
    )

    run(
        sc,
        dataclasses.replace(scn, duration=0.2),
        ctrl,
        compile=True,
        method=IntegrationMethod.ETD2RK,
    )  # build / load the compiled ETD2RK interval
    res_2, w_2 = run(sc, scn, ctrl, compile=True, method=IntegrationMethod.ETD2RK, repeat=rep)
    print(
        f"engine ETD2RK (C)       {args.duration:g} s in {w_2:7.2f} s: "
        f"{args.duration / w_2:7.0f}x real time, {1e6 * w_2 / n:6.0f} us/sample; max pointing "
        f"diff to ETDRK4 {np.max(np.abs(pointing(res_2) - pointing(res_mx))):.1e} rad"
    )

    ref_T = args.duration if args.full_ref else min(args.ref_duration, args.duration)
    short = dataclasses.replace(scn, duration=ref_T)
    res_ref, w_ref = run(
        sc,
        short,
        ctrl,
        method=IntegrationMethod.SOLVE_IVP,
        scipy_method="RK45",
        rtol=1e-6,
        atol=1e-9,
    )
    per_s = w_ref / ref_T
    print(
        f"solve_ivp RK45 loop     {ref_T:g} s in {w_ref:7.2f} s: {1 / per_s:7.2f}x real "
        f"time -> {per_s * args.duration:.0f} s for {args.duration:g} s "
        f"({'measured' if ref_T == args.duration else 'extrapolated'})"
    )
    best = min(w_mx, w_c)  # ETDRK4 (ETD2RK is the faster, less accurate option)
    print(
        f"speed-up over the solve_ivp loop: {per_s * args.duration / best:.0f}x "
        f"(VM: {per_s * args.duration / w_mx:.0f}x)"
    )

    if not args.no_tight:
        res_t, w_t = run(
            sc,
            short,
            ctrl,
            method=IntegrationMethod.SOLVE_IVP,
            scipy_method="DOP853",
            rtol=1e-10,
            atol=1e-12,
        )
        k = res_t.data.shape[0]
        p_t = pointing(res_t)
        for label, r in (
            ("engine ETDRK4", res_mx),
            ("engine ETD2RK", res_2),
            ("solve_ivp RK45", res_ref),
        ):
            d = np.max(np.abs(pointing(r)[:k] - p_t))
            q = np.max(np.abs(r.columns("antenna_q")[:k] - res_t.columns("antenna_q")))
            print(
                f"accuracy {label:15s} vs DOP853 rtol 1e-10 over {ref_T:g} s: pointing "
                f"(bus + boresight) {d:.2e} rad, antenna modal coords {q:.2e} "
                f"(peak pointing {np.max(np.abs(p_t)):.3g} rad)"
            )
        print(f"(tight run: {w_t:.1f} s)")

    nadir = load_scenario(
        ROOT / "designs" / "scenarios" / "nadir_array_tracking.toml", orbit=sc.orbit
    )
    nadir = dataclasses.replace(nadir, duration=args.duration)
    plant_n, _ = build_plant(sc, gravity_gradient=True, wheels=nadir.actuators.wheels)
    ctrl_n = pd_controller(
        locked_inertia(plant_n, plant_n.initial_state()),
        bandwidth_hz=0.03,
        zeta=0.7,
        dt=0.1,
        feedforward=True,
    )
    res_n, w_n = run(sc, nadir, ctrl_n, repeat=rep)
    print(
        f"nadir + GG + array drive + sensor noise, {args.duration:g} s: {w_n:.2f} s, "
        f"{args.duration / w_n:.0f}x real time, {res_n.info['relinearisations']} "
        "relinearisations"
    )
    print(f"load average now {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
