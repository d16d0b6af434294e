"""``acs report DESIGN... [--out DIR] [--no-fly] [--json]``: the design-review report.

For each design file: designs the controller, analyses the loop on the design plant and on
the full linear model, sweeps the hinge angle, flies the design's scenarios on the nonlinear
model and evaluates every requirement (:mod:`acs.review`); writes ``index.html`` (relative
images in ``fig/``), ``report.pdf`` and ``margins.json`` to ``reports/<design>/`` (or
``--out``; ``--out DIR`` with several designs writes ``DIR/<design>/``) and prints a summary
table. If the design has a baseline (``acs check``), the report shows the comparison.
Exit status: 0 written and every requirement met, 1 a requirement or check failed, 2 bad
input.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from acs.cli.common import add_progress_arg

NAME = "report"
HELP = "design-review report of design files: HTML, PDF and margins.json"

#: What a report folder may already hold (a previous report, acs design's output).
GENERATED = {"index.html", "report.pdf", "margins.json", "fig", "design.json", "compensator.npz"}


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("designs", type=Path, nargs="+", metavar="DESIGN", help="design file(s)")
    p.add_argument(
        "--out", type=Path, metavar="DIR", help="output folder (default: reports/<design>/)"
    )
    p.add_argument("--force", action="store_true", help="write into a non-empty --out folder")
    p.add_argument("--no-fly", action="store_true", help="skip the nonlinear flights")
    p.add_argument("--json", action="store_true", help="print the summaries as JSON")
    p.add_argument(
        "--compare",
        action="store_true",
        help="also write a page overlaying the designs (reports/compare/ or DIR/compare/)",
    )
    add_progress_arg(p)


def _out_dir(args: argparse.Namespace, name: str) -> Path:
    from acs.errors import AcsInputError

    if args.out is None:
        return Path("reports") / name
    out = args.out / name if len(args.designs) > 1 else args.out
    if out.exists() and not args.force:
        if not out.is_dir():
            raise AcsInputError("--out exists and is not a folder", where=str(out))
        foreign = sorted(p.name for p in out.iterdir() if p.name not in GENERATED)
        if foreign:
            raise AcsInputError(
                f"--out folder holds files acs did not write ({', '.join(foreign[:3])}); "
                "choose another folder or pass --force",
                where=str(out),
            )
        from acs.io.atomic import in_project_reports

        ours = sorted(p.name for p in out.iterdir() if p.name in GENERATED)
        if ours and not in_project_reports(out / ours[0], tuple(args.designs)):
            raise AcsInputError(
                f"--out folder outside the project's reports/ already holds {ours[0]}; "
                "pass --force to replace it",
                where=str(out),
            )
    from acs.io.atomic import check_output_location

    check_output_location(out / "index.html")
    return out


def summary_table(rows: list[list[str]], head: list[str]) -> str:
    widths = [max(len(str(r[k])) for r in [head, *rows]) for k in range(len(head))]
    line = "  ".join(h.ljust(w) for h, w in zip(head, widths, strict=True))
    out = [line, "  ".join("-" * w for w in widths)]
    out += ["  ".join(str(c).ljust(w) for c, w in zip(r, widths, strict=True)) for r in rows]
    return "\n".join(out)


def progress_for(name: str, mode: str):  # noqa: ANN201
    from acs.cli.common import ProgressBar

    bar = ProgressBar(name, mode=mode)

    def say(stage: str, fraction: float) -> None:
        bar.label = f"{name}: {stage:<22.22}"
        bar(min(max(fraction, 0.0), 1.0))

    return say


def run(args: argparse.Namespace) -> int:
    from acs import __version__
    from acs.analysis.results import to_builtin
    from acs.cli.reviewing import compare_baseline, load_spec, review_spec
    from acs.io.review_file import baseline_path
    from acs.report import write_report
    from acs.report.campaign_section import design_campaign_section
    from acs.report.tables import REQ_HEAD, disk_summary, disk_summary_line, requirement_rows

    # Bad input first, before minutes of computation: every design must load.
    specs = [load_spec(p, need_requirements=True) for p in args.designs]
    if args.compare and len(specs) < 2:
        from acs.errors import AcsInputError

        raise AcsInputError(f"--compare needs at least two designs, got {len(specs)}")
    reviews = []
    outs = [_out_dir(args, s.name) for s in specs]
    failed = False
    summaries = []
    for path, spec, out in zip(args.designs, specs, outs, strict=True):
        t0 = time.perf_counter()
        review, inputs = review_spec(
            spec, fly=not args.no_fly, progress=progress_for(path.stem, args.progress)
        )
        reviews.append(review)
        bpath = baseline_path(spec)
        comparison = compare_baseline(spec, review, bpath)
        files = write_report(
            review,
            out,
            version=__version__,
            inputs=inputs,
            comparison=comparison,
            baseline=str(bpath) if comparison is not None else None,
            campaign=design_campaign_section(spec.campaign) if spec.campaign else None,
        )
        elapsed = time.perf_counter() - t0
        ok = review.passed and (comparison is None or comparison.passed)
        failed |= not ok
        summaries.append(
            {
                "design": spec.name,
                "passed": ok,
                "elapsed_s": elapsed,
                "files": [str(files.html), str(files.pdf), str(files.json)],
                "requirements": [r.to_dict() for r in review.requirements],
                "multiloop_disk_margins": to_builtin(
                    {
                        k: dict(
                            zip(("alpha", "gain_margin_db", "phase_margin_deg"), v, strict=True)
                        )
                        for k, v in disk_summary(review).items()
                    }
                ),
            }
        )
        if not args.json:
            print(f"{spec.name}: {'PASS' if ok else 'FAIL'} ({elapsed:.1f} s)")
            print(summary_table(requirement_rows(review), REQ_HEAD))
            if line := disk_summary_line(review):
                print(line)
            if comparison is not None:
                print(f"baseline {bpath}: {len(comparison.regressions)} regressed")
                for c in comparison.regressions:
                    print(f"  {c.message}")
            print(f"wrote {files.html}, {files.pdf}, {files.json}\n")
    if args.compare:
        from acs.report.compare import write_comparison

        page = write_comparison(reviews, (args.out or Path("reports")) / "compare")
        if not args.json:
            print(f"wrote {page}")
    if args.json:
        text = json.dumps(summaries if len(summaries) > 1 else summaries[0], indent=2, default=str)
        sys.stdout.write(text + "\n")
    return 1 if failed else 0
