"""``acs simulate MODEL --scenario FILE --out FILE.csv``: open-loop nonlinear simulation."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from acs.cli.common import ProgressBar, output_path, print_json

NAME = "simulate"
HELP = "open-loop nonlinear simulation with piecewise-constant inputs (CSV output)"


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("model", help="spacecraft model file (.toml)")
    p.add_argument("--scenario", required=True, help="open-loop scenario file (.toml)")
    p.add_argument("--out", required=True, help="output .csv")
    p.add_argument(
        "--step",
        type=float,
        default=None,
        help="integrator step in s (overrides the scenario's integrator_step_s)",
    )
    p.add_argument("--force", action="store_true", help="overwrite an existing output file")
    p.add_argument("--json", action="store_true", help="machine-readable summary")


def run(args: argparse.Namespace) -> int:
    # heavy imports only when the command runs (``acs --help`` stays fast)
    from acs.io.model_file import load_model
    from acs.io.openloop_file import load_openloop, write_openloop_csv
    from acs.sim.open_loop import OpenLoopFailure, simulate_open_loop

    out = output_path(
        args.out, force=args.force, suffixes=(".csv",), inputs=(args.model, args.scenario)
    )
    sc = load_model(Path(args.model))
    plant, run_ = load_openloop(Path(args.scenario)).build(sc)
    if args.step is not None:
        from dataclasses import replace

        run_ = replace(run_, step=args.step)
    t0 = time.perf_counter()
    bar = ProgressBar("simulate", mode="never" if args.json else "auto", after=2.0)
    try:
        res = simulate_open_loop(
            plant,
            run_,
            progress=lambda done, total: bar(done / max(total, 1)),
            # one line: is the right-hand side compiled for this run, and why
            tell=lambda msg: print(f"acs simulate: {msg}", file=sys.stderr, flush=True),
        )
    except OpenLoopFailure as exc:
        print(f"acs simulate: simulation failed: {args.scenario}: {exc}", file=sys.stderr)
        return 1
    elapsed = time.perf_counter() - t0
    names, data = res.columns()
    write_openloop_csv(out, names, data)
    E, H = res.energy, np.linalg.norm(res.momentum, axis=1)
    summary = {
        "model": sc.name,
        "rows": int(res.t.size),
        "columns": len(names),
        "duration_s": float(res.t[-1]),
        "elapsed_s": elapsed,
        "energy_rel_change": float((E[-1] - E[0]) / E[0]) if E[0] else None,
        "momentum_rel_change": float(np.linalg.norm(res.momentum[-1] - res.momentum[0]) / H[0])
        if H[0]
        else None,
        "relinearisations": res.n_relinearisations,
        "compiled_rhs": res.compiled,
        "compile": res.compile_decision.as_dict() if res.compile_decision else None,
        "warnings": list(plant.warnings)
        + [
            f"hinge {n!r} left its angle_limits at t = {t:g} s (no end stop is modelled)"
            for n, t in res.limit_crossings.items()
        ],
        "file": str(out),
    }
    if args.json:
        print_json(summary)
        return 0
    print(
        f"{sc.name}: simulated {summary['duration_s']:g} s in {elapsed:.2f} s "
        f"({res.t.size} rows x {len(names)} columns) -> {out}"
    )
    if summary["energy_rel_change"] is not None:
        print(
            f"  energy change {summary['energy_rel_change']:+.3e} (relative; damping and "
            "inputs change it)"
        )
    if summary["momentum_rel_change"] is not None:
        print(f"  angular momentum change {summary['momentum_rel_change']:.3e} (relative)")
    for w in summary["warnings"]:
        print(f"warning: {w}")
    return 0
