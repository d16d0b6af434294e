"""``acs check DESIGN... [--baseline FILE] [--update-baseline] [--junit FILE] [--json]``.

Evaluates every requirement of each design (loop requirements on the design plant, scenario
requirements on nonlinear flights), the built-in stability checks (design plant, full linear
model) and compares the margins and requirement values against the design's baseline
(``[check] baseline`` or ``<design>.baseline.json`` beside the design file; ``--baseline``
for a single design) with per-quantity tolerances (:mod:`acs.review.baseline`, overridable in
``[check.tolerances]``). Baselines change only with ``--update-baseline``, which rewrites the
baseline file and nothing else.

Exit status: 0 every item passed, 1 a requirement failed or a margin regressed beyond
tolerance (the message names the loop, the quantity, old and new values), 2 bad input.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

from acs.cli.common import add_progress_arg

NAME = "check"
HELP = "check requirements and margin regressions of design files against their baselines"


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("designs", type=Path, nargs="+", metavar="DESIGN", help="design file(s)")
    p.add_argument("--baseline", type=Path, metavar="FILE", help="baseline file (one design)")
    p.add_argument(
        "--update-baseline", action="store_true", help="write the current values as the baseline"
    )
    p.add_argument("--junit", type=Path, metavar="FILE", help="also write JUnit XML")
    p.add_argument("--force", action="store_true", help="overwrite an existing --junit file")
    p.add_argument("--no-fly", action="store_true", help="skip flights (scenario requirements)")
    p.add_argument("--json", action="store_true", help="print the outcome as JSON")
    add_progress_arg(p)


def run(args: argparse.Namespace) -> int:
    from acs.cli.report import progress_for
    from acs.cli.reviewing import check_spec, load_spec, update_baseline
    from acs.errors import AcsInputError
    from acs.io.junit_file import write_junit

    if args.baseline is not None and len(args.designs) > 1:
        raise AcsInputError("--baseline takes one design; several designs use their own")
    if args.baseline is not None and args.baseline.suffix.lower() == ".toml":
        raise AcsInputError("--baseline must be a baseline JSON file", where=str(args.baseline))
    if args.update_baseline and args.no_fly:
        raise AcsInputError("--update-baseline needs the flights: drop --no-fly")
    # bad input first, before the computation
    specs = [load_spec(p, need_requirements=True) for p in args.designs]
    if args.junit is not None:
        from acs.cli.common import output_path

        output_path(
            str(args.junit), force=args.force, suffixes=(".xml",), inputs=tuple(args.designs),
            option="--junit",
        )  # fmt: skip
    failed = False
    suites, outcomes = [], []
    for path, spec in zip(args.designs, specs, strict=True):
        t0 = time.perf_counter()
        baseline = args.baseline
        if args.update_baseline and baseline is not None and not baseline.exists():
            baseline = None  # created below at this path
        chk = check_spec(
            spec,
            baseline=baseline,
            fly=not args.no_fly,
            progress=progress_for(path.stem, args.progress),
        )
        if args.update_baseline and args.baseline is not None:
            chk = dataclasses.replace(chk, baseline=args.baseline)
        elapsed = time.perf_counter() - t0
        items = list(chk.items)
        note = ""
        if args.update_baseline:
            written = update_baseline(chk)
            note = f"baseline written: {written}"
            items = [i for i in items if i.name != "baseline"]
        ok = all(i.passed for i in items if not i.skipped)
        failed |= not ok
        suites.append((chk.spec.name, elapsed, items))
        outcomes.append(
            {
                "design": chk.spec.name,
                "passed": ok,
                "elapsed_s": elapsed,
                "items": [i.__dict__ for i in items],
                "baseline": str(chk.baseline),
                "note": note,
            }
        )
        if not args.json:
            n_fail = sum(1 for i in items if not i.passed and not i.skipped)
            print(
                f"{chk.spec.name}: {'PASS' if ok else 'FAIL'} ({len(items)} items, "
                f"{n_fail} failed, {elapsed:.1f} s)"
            )
            for i in items:
                tag = "SKIP" if i.skipped else ("PASS" if i.passed else "FAIL")
                print(f"  [{tag}] {i.message}")
            if note:
                print(f"  {note}")
    if args.junit is not None:
        write_junit(args.junit, suites)
    if args.json:
        sys.stdout.write(
            json.dumps(outcomes if len(outcomes) > 1 else outcomes[0], indent=2) + "\n"
        )
    return 1 if failed else 0
