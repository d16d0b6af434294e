"""``acs verify``: fly scenarios in closed loop on the full nonlinear model.

``acs verify MODEL_OR_DESIGN --scenario SCENARIO.toml [--out DIR] [--json]``. With a model
file every scenario brings its own ``[controller]`` (the PD test law); with a design file
(when the design package provides ``acs.io.design_file``) the design's controller flies its
own scenarios unless ``--scenario`` is given. Outputs (CSV, NPZ, JSON per scenario) go to
``--out`` or a new folder under ``reports/verify/``; existing files are never overwritten.
Exit status: 0 all checks passed, 1 a check failed or the simulation failed, 2 bad input.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import json
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from acs.cli.common import ProgressBar, add_progress_arg
from acs.errors import AcsInputError

NAME = "verify"
HELP = "closed-loop verification of a design (or a model with a PD law) on the nonlinear model"


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "target",
        type=Path,
        metavar="MODEL_OR_DESIGN",
        help="spacecraft model file or design file (TOML)",
    )
    parser.add_argument(
        "--scenario",
        type=Path,
        action="append",
        metavar="SCENARIO.toml",
        help="scenario file (repeatable; required for a model file)",
    )
    parser.add_argument(
        "--out",
        type=Path,
        metavar="DIR",
        help="output folder (default: a new folder under reports/verify/)",
    )
    parser.add_argument("--json", action="store_true", help="print the summaries as JSON")
    parser.add_argument("--seed", type=int, help="noise seed (default: the scenario's)")
    parser.add_argument(
        "--controller",
        choices=("python", "c"),
        default="python",
        help="fly the Python controller (default) or its generated C code, compiled with the "
        "system C compiler and loaded via ctypes (software in the loop, docs/flight-code.md)",
    )
    add_progress_arg(parser)


def _read_toml(path: Path) -> dict[str, object]:
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise AcsInputError("file not found", where=str(path)) from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise AcsInputError(f"cannot read as TOML ({exc})", where=str(path)) from None


def _out_dir(args: argparse.Namespace, label: str) -> Path:
    if args.out is not None:
        return args.out
    base = Path("reports") / "verify" / label
    out, i = base, 2
    while out.exists():
        out = base.with_name(f"{base.name}-{i}")
        i += 1
    return out


def _check_outputs(args: argparse.Namespace, model: str, names: list[str]) -> dict[str, Path]:
    """Output folder per scenario, checked before any flight: no existing result files,
    a writable location."""
    from acs.io.atomic import check_output_location
    from acs.io.result_file import result_paths

    dirs = {}
    for name in names:
        out = _out_dir(args, f"{model}-{name}")
        for p in result_paths(out, name):
            if p.exists():
                raise AcsInputError(f"--out: refusing to overwrite {p} (results are kept)")
        if out.exists() and not out.is_dir():
            raise AcsInputError(f"--out {str(out)!r} is not a folder")
        check_output_location(out / f"{name}.csv")
        dirs[name] = out
    return dirs


def _seconds(v: float | None, missing: str = "not settled") -> str:
    return missing if v is None else f"{v:.4g} s"


def _text_summary(res, paths) -> str:  # noqa: ANN001
    import numpy as np

    m = res.metrics
    deg = 180.0 / np.pi
    lines = [
        f"scenario {res.scenario!r}: model {res.model!r}, controller {res.controller!r}, "
        f"{res.info['duration_s']:.6g} s at {1 / res.info['sample_period_s']:.6g} Hz, "
        f"delay {res.info['delay_samples']:g} sample, "
        f"{res.info['real_time_factor']:.0f}x real time"
    ]
    if m.settle_band is not None:
        lines.append(
            f"  settling {_seconds(m.settling_time)} from the manoeuvre start "
            f"({m.manoeuvre_start:.4g} s), tracking settling "
            f"{_seconds(m.tracking_settling_time)} from the reference end "
            f"({m.manoeuvre_end:.4g} s); band {m.settle_band * deg:.3g} deg"
        )
    if m.overshoot is not None:
        lines.append(
            f"  step ({m.manoeuvre_angle * deg:.4g} deg): overshoot {100 * m.overshoot:.3g} %, "
            f"rise (10-90 %) {_seconds(m.rise_time, '-')}, peak time "
            f"{_seconds(m.peak_time, '-')} from the manoeuvre start"
        )
    w0, w1, rw = m.window
    lines.append(
        f"  bus pointing: peak {m.bus.peak * deg:.4g} deg, APE {m.bus.ape * deg:.4g} "
        f"deg, RPE {m.bus.rpe * deg:.4g} deg, RMS {m.bus.rms * deg:.4g} deg "
        f"(window {w0:.4g}-{w1:.4g} s, RPE window {rw:g} s)"
    )
    for k, s in m.nodes.items():
        lines.append(
            f"  {k}: peak {s.peak * deg:.4g} deg, APE {s.ape * deg:.4g} deg, RPE "
            f"{s.rpe * deg:.4g} deg"
        )
    for k, (d, node) in m.peak_modal_deflection.items():
        lines.append(f"  {k}: peak elastic deflection {d * 1e3:.4g} mm at node {node}")
    lines.append("  torque demand peak [N m]: " + ", ".join(f"{v:.3g}" for v in m.torque_peak))
    if m.wheel_momentum_peak is not None:
        lines.append(
            f"  wheels: torque peak {m.wheel_torque_peak:.3g} N m, momentum peak "
            f"{m.wheel_momentum_peak:.3g} N m s, speed peak "
            f"{m.wheel_speed_peak * 60 / (2 * np.pi):.4g} rpm"
        )
    lines.append(
        f"  saturation: torque {m.torque_saturation_time:.4g} s, momentum "
        f"{m.momentum_saturation_time:.4g} s, drives {m.drive_saturation_time:.4g} s"
    )
    for c in res.checks:
        lines.append(f"  [{'PASS' if c.passed else 'FAIL'}] {c.message}")
    for p in paths:
        lines.append(f"  wrote {p}")
    return "\n".join(lines)


@dataclass(frozen=True, kw_only=True)
class _Job:
    """One flight: the scenario, its controller, hardware (``None``: ideal) and delay."""

    scenario: Any
    controller: Any
    actuators: Any
    sensors: Any
    delay: int | None


def run(args: argparse.Namespace) -> int:
    from acs.io.scenario_file import load_scenario

    sc, design, scenario_paths = _load_target(args)
    if args.seed is not None and args.seed < 0:
        raise AcsInputError(f"--seed must be >= 0, got {args.seed}")
    scenarios = [load_scenario(p, orbit=sc.orbit) for p in scenario_paths]
    if design is not None:
        jobs = _design_jobs(sc, design, scenarios)
    else:
        jobs = [_pd_job(sc, scn) for scn in scenarios]
    out_dirs = _check_outputs(args, sc.name, [job.scenario.name for job in jobs])  # before flying
    if args.controller == "c":
        from acs.export.sil import c_controller

        jobs = [
            dataclasses.replace(
                j, controller=c_controller(j.controller, delay_s=(j.delay or 0.0) * j.controller.dt)
            )
            for j in jobs
        ]
    summaries, failed = _fly(args, sc, jobs, out_dirs)
    if args.json:
        print(json.dumps(summaries if len(summaries) != 1 else summaries[0], indent=2))
    return 1 if failed else 0


def _load_target(args: argparse.Namespace) -> tuple[Any, Any, list[Path]]:
    """``(spacecraft, design spec or None, scenario paths)`` of a model or design file."""
    from acs.io.model_file import load_model

    doc = _read_toml(args.target)
    if "bus" in doc:
        if not args.scenario:
            raise AcsInputError(
                "a model file needs --scenario SCENARIO.toml (scenarios of a "
                "design file run by default)"
            )
        return load_model(args.target), None, list(args.scenario)
    try:
        mod = importlib.import_module("acs.io.design_file")
    except ModuleNotFoundError:
        raise AcsInputError(
            "not a model file (no [bus] table), and design files are not supported by this "
            "version (acs.io.design_file is missing)",
            where=str(args.target),
        ) from None
    design = mod.load_design(args.target)
    return load_model(design.model_path), design, list(args.scenario or design.scenario_paths)


def _pd_job(sc: Any, scn: Any) -> _Job:
    """A model file's flight: the scenario's own ``[controller]`` (a PD on the locked inertia)."""
    from acs.design.pid import pd_controller
    from acs.verify.simulator import build_plant, locked_inertia

    if scn.controller is None:
        raise AcsInputError(
            "no [controller] table: with a model file every scenario needs one (kind = 'pd')",
            where=scn.source,
        )
    actuators = scn.actuators
    plant, _ = build_plant(
        sc,
        gravity_gradient=scn.gravity_gradient,
        wheels=None if actuators is None else actuators.wheels,
    )
    x0 = plant.initial_state(phi=dict(scn.initial.hinge_angles))
    spec = scn.controller
    ctrl = pd_controller(
        locked_inertia(plant, x0),
        bandwidth_hz=spec.bandwidth_hz,
        zeta=spec.zeta,
        dt=spec.sample_period,
        feedforward=spec.feedforward,
    )
    return _Job(
        scenario=scn, controller=ctrl, actuators=actuators, sensors=scn.sensors, delay=scn.delay
    )


def _design_jobs(sc: Any, design: Any, scenarios: list[Any]) -> list[_Job]:
    """A design file's flights: designed once, a fresh controller per scenario."""
    from acs.design.controller_design import design as design_controller
    from acs.verify.precedence import flight_hardware

    if not scenarios:
        return []
    designed = design_controller(design, sc)
    jobs = []
    for scn in scenarios:
        if scn.controller is not None:
            print(
                f"acs verify: note: {scn.source}: [controller] ignored, the design "
                f"{design.name!r} provides the controller",
                file=sys.stderr,
            )
        hw = flight_hardware(design, scn)  # acs.verify.precedence: the one rule
        jobs.append(
            _Job(
                scenario=scn,
                controller=designed.new_controller(),
                actuators=hw.actuators,
                sensors=hw.sensors,
                delay=hw.delay,
            )
        )
    return jobs


def _fly(
    args: argparse.Namespace, sc: Any, jobs: list[_Job], out_dirs: dict[str, Path]
) -> tuple[list[dict[str, Any]], bool]:
    """Fly every job, write its results, print its summary: ``(summaries, any failed)``."""
    from acs.io.scenario_file import write_result
    from acs.verify.simulator import SimulationFailure
    from acs.verify.simulator import simulate_closed_loop as simulate

    summaries: list[dict[str, Any]] = []
    failed = False
    for job in jobs:
        scn = job.scenario
        bar = ProgressBar(f"{scn.name}", mode=args.progress)
        for w in scn.warnings:
            print(f"acs verify: warning: {w}", file=sys.stderr)
        try:
            res = simulate(
                sc,
                scn,
                job.controller,
                actuators=job.actuators,
                sensors=job.sensors,
                delay=job.delay,
                seed=args.seed,
                progress=bar,
            )
        except SimulationFailure as exc:
            print(f"acs verify: scenario {scn.name!r}: simulation failed: {exc}", file=sys.stderr)
            failed = True
            summaries.append({"scenario": scn.name, "passed": False, "failure": str(exc)})
            continue
        paths = write_result(res, out_dirs[scn.name], stem=scn.name)
        for e in res.events:
            print(f"acs verify: {scn.name}: {e.kind}: {e.message}", file=sys.stderr)
        failed |= not res.passed
        summary = res.summary()
        summary["files"] = [str(p) for p in paths]
        summaries.append(summary)
        if not args.json:
            print(_text_summary(res, paths))
    return summaries, failed
