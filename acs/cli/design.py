"""``acs design DESIGN [--json] [--out DIR] [--no-check]``: design the controller of a design
file and check it against the design's own loop requirements.

Prints the controller summary (gains, filters, poles, PBH notes), then evaluates every loop
requirement of the design (gain, phase, modulus, delay, disk margins, flexible-mode
attenuation) on the design plant the controller was designed on
(:func:`acs.review.review.review_design` without flights, full model, sweeps for the report
or step comparison). A requirement with ``over = "hinge_angles"`` is evaluated as the review
does, over the hinge sweep (every hinged appendage at once, controller fixed), not only at
the design point: the output says so and lists the angles. Scenario requirements are not
flown here (``acs verify``/``acs report`` fly them); their number is printed. ``--no-check``
skips the requirement evaluation.

Writes ``design.json`` (the summary, with the requirement results under ``"check"``) and
``compensator.npz`` to ``reports/<design>/`` (or ``--out``). Exit status: 0 designed, the
sampled closed loop on the truncated plant is stable and every loop requirement holds; 1 it
is unstable or a loop requirement fails (each named with its value and limit); 2 bad input.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from acs.cli.common import print_json

if TYPE_CHECKING:
    from acs.design.controller_design import ControllerDesign
    from acs.design.spec import DesignSpec
    from acs.model.spec import Spacecraft
    from acs.review.requirements import RequirementResult

NAME = "design"
HELP = "design the controller of a design file, check its loop requirements, write its data"


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("design", type=Path, help="design file (.toml)")
    p.add_argument(
        "--out", type=Path, metavar="DIR", help="output folder (default: reports/<design name>/)"
    )
    p.add_argument("--force", action="store_true", help="overwrite files outside reports/")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument(
        "--no-check",
        action="store_true",
        help="do not evaluate the design's loop requirements on its design plant",
    )


def run(args: argparse.Namespace) -> int:
    from acs.cli.common import output_folder
    from acs.design.controller_design import design
    from acs.design.summary import design_summary, text_lines
    from acs.io.design_file import load_design, write_design_outputs
    from acs.io.design_output import DESIGN_FILES
    from acs.io.model_file import load_model

    spec = load_design(args.design)
    out = args.out if args.out is not None else Path("reports") / spec.name
    inputs = (args.design,)
    output_folder(out, force=args.force, names=DESIGN_FILES, inputs=inputs)  # before computing
    sc = load_model(spec.model_path)
    t0 = time.perf_counter()
    d = design(spec, sc)
    summary = design_summary(d)
    summary["elapsed_s"] = time.perf_counter() - t0
    check = None if args.no_check else check_design(spec, sc, d)
    summary["check"] = check
    files = write_design_outputs(summary, d.compensator, out, force=args.force, inputs=inputs)
    files += _write_export(d, out, force=args.force)
    summary["files"] = [str(f) for f in files]
    if args.json:
        print_json(summary)
    else:
        for line in text_lines(summary):
            print(line)
        for line in check_lines(check):
            print(line)
        print(f"  wrote {', '.join(str(f) for f in files)} ({summary['elapsed_s']:.2f} s)")
    failed = check is not None and not check["passed"]
    return 0 if d.stable and not failed else 1


def _write_export(d: ControllerDesign, out: Path, *, force: bool) -> list[Path]:
    """The flight-software data of the design (docs/flight-code.md): JSON, .mat, header."""
    from acs.export.discrete import export_controller
    from acs.io.export_file import export_contents, write_files

    return write_files(
        export_contents(export_controller(d), ("json", "mat", "h")), out, force=force
    )


def check_design(spec: DesignSpec, sc: Spacecraft, d: ControllerDesign) -> dict[str, Any]:
    """Evaluate the loop requirements of ``spec`` on the design plant of ``d`` (module
    docstring); the outcome as JSON-ready data."""
    from acs.review.requirements import format_value
    from acs.review.review import ReviewSettings, review_design

    settings = ReviewSettings(
        fly=False, full_model=False, hinge_sweep=False, dispersion_sweep=(), step_deg=0.0
    )
    review = review_design(spec, sc, (), settings=settings, designed=d)
    loop = [r for r in review.requirements if r.context.startswith("loop")]
    swept = [r.id for r in spec.requirements if r.params.get("over") == "hinge_angles"]
    angles = (
        [math.degrees(float(p.values[0])) for p in review.sweep.points]
        if review.sweep is not None
        else []
    )
    failed = [r for r in loop if not r.passed]
    return {
        "passed": not failed,
        "requirements": [r.to_dict() for r in loop],
        "failed": [
            {
                "id": r.id,
                "quantity": r.quantity,
                "value": r.value,
                "limit": r.limit,
                "sense": r.sense,
                "worst": r.worst,
                "text": _failure(r, format_value),
            }
            for r in failed
        ],
        "over_hinge_angles": {
            "requirements": swept,
            "hinges": list(review.sweep_hinges),
            "angles_deg": angles,
        },
        "scenario_requirements_not_flown": [
            r.id for r in spec.requirements if r.quantity.context != "loop"
        ],
        "design_plant_stable": bool(review.analysis.stability.stable),
    }


def _failure(r: RequirementResult, fmt: Any) -> str:
    op = ">=" if r.sense == "min" else "<="
    unit = f" {r.unit}" if r.unit else ""
    where = f" at {r.worst}" if r.worst else ""
    limit = r.limit if r.binding_limit is None else r.binding_limit  # the binding item's own
    why = f": {r.why}" if r.why else ""
    return (
        f"{r.id} ({r.quantity} = {fmt(r.value)}{unit}{where}; required {op} {limit:g}{unit}{why})"
    )


def check_lines(check: dict[str, Any] | None) -> list[str]:
    """The requirement check as text lines (``None``: skipped with ``--no-check``)."""
    if check is None:
        return ["  requirements: not checked (--no-check)"]
    reqs = check["requirements"]
    lines = [f"  loop requirements on the design plant ({len(reqs)}):"]
    for r in reqs:
        lines.append(f"    [{'PASS' if r['passed'] else 'FAIL'}] {r['message']}")
    over = check["over_hinge_angles"]
    if over["requirements"]:
        if over["angles_deg"]:
            a = over["angles_deg"]
            lines.append(
                f"  {', '.join(over['requirements'])}: over the hinge angle: the design point "
                f"and {len(a)} angles ({a[0]:g} .. {a[-1]:g} deg, every hinge of "
                f"{', '.join(over['hinges'])} together)"
            )
        else:
            lines.append(
                f"  {', '.join(over['requirements'])}: over the hinge angle: design point only "
                "(no sweep: the closed loop on the design plant is unstable)"
            )
    n = len(check["scenario_requirements_not_flown"])
    if n:
        lines.append(f"  {n} scenario requirements: run acs verify/acs report")
    if check["passed"]:
        lines.append(f"  design check: PASS ({len(reqs)} loop requirements met)")
    else:
        lines.append(
            f"  design check: FAIL ({len(check['failed'])} of {len(reqs)} loop requirements): "
            + "; ".join(f["text"] for f in check["failed"])
        )
    return lines
