"""``acs linearise MODEL --out FILE``: the linearised, truncated state-space model.

Writes ``FILE.npz`` (A, B, C, D and the state/input/output names) and ``FILE.mat`` beside
it (same arrays, for MATLAB: ``load('file.mat')``), and prints a summary.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from acs.cli.common import (
    add_truncation_args,
    output_path,
    parse_hinge_angles,
    parse_truncation,
    print_json,
)
from acs.model.options import Formulation, Method, Reference

NAME = "linearise"
HELP = "linearise the plant at an operating point and write the state-space model"


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("model", help="spacecraft model file (.toml)")
    add_truncation_args(p)
    p.add_argument(
        "--hinge-angle",
        action="append",
        default=[],
        metavar="NAME=DEG",
        help="hinge angle of a hinged appendage (default: its phi_ref)",
    )
    p.add_argument(
        "--operating-point",
        choices=[r.value for r in Reference],
        default="inertial",
        help="inertial hold or LVLH (nadir) pointing",
    )
    p.add_argument(
        "--small-mass",
        action="store_true",
        help="small-appendage-mass form (everything about the bus CoM)",
    )
    p.add_argument(
        "--method",
        choices=[m.value for m in Method],
        default="analytic",
        help="the analytic form (default; numpy, no casadi Jacobian) or the AD Jacobian of "
        "the nonlinear model (the reference construction; same matrices to round-off)",
    )
    p.add_argument(
        "--static-correction",
        action="store_true",
        help="add the quasi-static response of dropped modes to pointing outputs",
    )
    p.add_argument("--out", required=True, help="output .npz (a .mat is written beside it)")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    p.add_argument("--json", action="store_true", help="machine-readable summary")


def run(args: argparse.Namespace) -> int:
    # heavy imports only when the command runs (``acs --help`` stays fast)
    from acs.io.linear_model_file import write_linear_model
    from acs.io.model_file import load_model
    from acs.model.truncated_model import linear_model

    inputs = (args.model,)
    out = output_path(args.out, force=args.force, suffixes=(".npz",), inputs=inputs)
    mat = output_path(
        str(out.with_suffix(".mat")), force=args.force, suffixes=(".mat",), inputs=inputs
    )
    sc = load_model(Path(args.model))
    t0 = time.perf_counter()
    lin, reports = linear_model(
        sc,
        reference=Reference(args.operating_point),
        hinge_angles=parse_hinge_angles(args.hinge_angle),
        truncation=parse_truncation(args.truncate),
        formulation=Formulation.SMALL_MASS if args.small_mass else Formulation.EXACT,
        method=Method(args.method),
        static_correction=args.static_correction,
    )
    elapsed = time.perf_counter() - t0
    write_linear_model(out, mat, _arrays(lin))
    summary = _summary(args, sc.name, lin, reports, files=[str(out), str(mat)])
    summary["elapsed_s"] = elapsed
    if args.json:
        print_json(summary)
    else:
        _print_summary(args, summary, lin, reports)
    return 0


def _arrays(lin) -> dict[str, np.ndarray]:  # noqa: ANN001
    """The arrays of the output files: matrices, signal names, trim."""
    sys = lin.ss  # the matrices: no python-control needed
    return {
        "A": np.array(sys.A),
        "B": np.array(sys.B),
        "C": np.array(sys.C),
        "D": np.array(sys.D),
        "states": np.array(sys.state_labels),
        "inputs": np.array(sys.input_labels),
        "outputs": np.array(sys.output_labels),
        "trim_inputs": lin.trim.w0,
        "trim_shape": lin.trim.s0,
    }


def _summary(args, model: str, lin, reports, *, files: list[str]) -> dict:  # noqa: ANN001
    """The ``--json`` summary (also what the text summary prints)."""
    sys = lin.ss  # the matrices: no python-control needed
    poles = np.linalg.eigvals(np.array(sys.A))
    osc = poles[poles.imag > 1e-9]
    return {
        "model": model,
        "operating_point": args.operating_point,
        "formulation": lin.formulation.value,
        "method": lin.method.value,
        "n_states": sys.nstates,
        "n_inputs": sys.ninputs,
        "n_outputs": sys.noutputs,
        "inputs": list(sys.input_labels),
        "outputs_pointing": [o for o in sys.output_labels if o not in sys.state_labels],
        "trim_inputs": dict(zip(list(sys.input_labels), lin.trim.w0.tolist(), strict=True)),
        "elastic_freq_hz": sorted((np.abs(osc) / (2 * np.pi)).tolist()),
        "truncation": [r.to_dict() for r in reports],
        "warnings": list(lin.warnings),
        "files": files,
    }


def _print_summary(args, summary: dict, lin, reports) -> None:  # noqa: ANN001
    sys = lin.ss  # the matrices: no python-control needed
    print(
        f"{summary['model']}: {sys.nstates} states, {sys.ninputs} inputs, {sys.noutputs} "
        f"outputs ({args.operating_point}, {lin.formulation.value}, {lin.method.value}; "
        f"{1e3 * summary['elapsed_s']:.0f} ms)"
    )
    for r in reports:
        frac = ", ".join(f"{v:.3f}" for v in r.fraction_t)
        print(
            f"  {r.appendage}: kept {len(r.kept)}/{len(r.kept) + len(r.dropped)} modes, "
            f"highest kept {r.highest_kept_hz or 0:.3f} Hz, effective-mass fraction "
            f"x/y/z {frac}" + (f" ({r.note})" if r.note else "")
        )
    f = summary["elastic_freq_hz"]
    print(f"  elastic poles: {len(f)}, {min(f, default=0):.4f} .. {max(f, default=0):.4f} Hz")
    nz = [f"{k}={v:.4g}" for k, v in summary["trim_inputs"].items() if abs(v) > 0]
    if nz:
        print("  holding inputs at the operating point: " + ", ".join(nz))
    for w in lin.warnings:
        print(f"warning: {w}")
    print(f"  wrote {summary['files'][0]} and {summary['files'][1]}")
