"""``acs campaign FILE [--workers N | --scheduler ADDR] [--samples N] [--resume] [--out DIR]
[--sample K]``.

Runs a robustness campaign (``docs/campaigns.md``): every sample's loop requirements on the
relinearised perturbed plant, in-process by default, on a local Dask cluster of ``N`` worker
processes with ``--workers N``, or on a running cluster with ``--scheduler ADDR``. Rows go
to ``--out`` (default ``reports/campaigns/<name>``) as they complete; ``--resume`` continues
an interrupted campaign there. ``--sample K`` re-evaluates sample ``K`` alone and prints
every requirement row. Then the statistics (``summary.json``) and, when the campaign has a
``[worst_case]`` table, the worst-case search (``worst_case.json``).

Exit status: 0 done (and every requirement's failure probability within the campaign's
``max_failure_probability``), 1 a requirement's upper Clopper-Pearson bound exceeds it, 2 bad
input.
"""

from __future__ import annotations

import argparse
import functools
import sys
from pathlib import Path

from acs.memo import memoised

NAME = "campaign"
HELP = "Monte Carlo / worst-case robustness campaign of a design (in-process or on Dask)"


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("campaign", type=Path, metavar="FILE", help="campaign file (TOML)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=int, metavar="N", help="start a local Dask cluster")
    g.add_argument("--scheduler", metavar="ADDR", help="use a running Dask scheduler")
    p.add_argument("--samples", type=int, metavar="N", help="override the sample count")
    p.add_argument("--resume", action="store_true", help="continue the results in --out")
    p.add_argument("--out", type=Path, metavar="DIR", help="results folder")
    p.add_argument("--sample", type=int, metavar="K", help="re-evaluate sample K, full output")
    p.add_argument(
        "--worst",
        metavar="REQ",
        help="re-evaluate the worst point of REQ found by the last worst-case search in --out",
    )
    p.add_argument("--no-worst-case", action="store_true", help="skip the worst-case search")
    p.add_argument("--no-progress", action="store_true", help="no progress line")


@memoised("cli.campaign_evaluators", maxsize=4)
def load_evaluator(campaign_path: str, samples: int | None = None):  # noqa: ANN201
    """``(campaign, evaluator)`` of a campaign file, kept per process (:mod:`acs.memo`: read
    the files, design the controller; the engine sends it to the workers)."""
    from dataclasses import replace

    from acs.campaign.evaluate import Evaluator, loop_requirements
    from acs.design.controller_design import design
    from acs.io.campaign_file import check_against_design, load_campaign
    from acs.io.design_file import load_design
    from acs.io.model_file import load_model

    c = load_campaign(Path(campaign_path))
    if samples is not None:
        c = replace(c, samples=samples)
    spec = load_design(c.design_path)
    sc = load_model(spec.model_path)
    check_against_design(c, spec, sc)
    designed = design(spec, sc)
    flights = None
    if c.flights:
        from acs.campaign.flights import Flights
        from acs.io.scenario_file import load_scenario

        flown = tuple(
            r
            for r in spec.requirements
            if r.quantity.context == "scenario" and (not c.requirements or r.id in c.requirements)
        )
        scenarios = tuple(load_scenario(p, orbit=sc.orbit) for p in spec.scenario_paths)
        flights = Flights(
            sc=sc, spec=spec, design=designed, scenarios=scenarios, requirements=flown,
            seed=c.seed,
        )  # fmt: skip
    ev = Evaluator(
        sc=sc,
        design=designed,
        requirements=loop_requirements(spec.requirements, c.requirements),
        analysis=c.analysis,
        flights=flights,
    )
    return c, ev


def _evaluator_only(campaign_path: str, samples: int | None = None):  # noqa: ANN201
    return load_evaluator(campaign_path, samples)[1]


@memoised("cli.campaign_loop_evaluators", maxsize=4)
def _loop_only(campaign_path: str, samples: int | None = None, only: tuple[str, ...] = ()):  # noqa: ANN201
    """The evaluator without its flights and, when ``only`` names some, with those loop
    requirements alone (the worst-case search's: a margin-only search does not pay for
    the flexible-mode assessment)."""
    from dataclasses import replace

    ev = load_evaluator(campaign_path, samples)[1]
    reqs = tuple(r for r in ev.requirements if not only or r.id in only)
    return replace(ev, flights=None, requirements=reqs)


def _header(c, ev) -> dict:  # noqa: ANN001
    from acs.campaign.distributions import Sampler
    from acs.io.campaign_results import file_hash

    return {
        "campaign": c.name,
        "sampler": c.sampler.value,
        "seed": c.seed,
        "samples": c.count,
        "extendable": c.sampler in (Sampler.MONTE_CARLO, Sampler.SOBOL),
        "analysis": c.analysis,
        "parameters": list(c.names),
        "quantities": list(ev.quantities),
        "sha256": {
            "campaign": file_hash(c.path),
            "design": file_hash(c.design_path),
            "model": file_hash(ev.design.spec.model_path),
        },
    }


def _one(c, ev, k: int) -> int:  # noqa: ANN001
    from acs.errors import AcsInputError

    if not 0 <= k < c.count:
        raise AcsInputError(f"--sample must be in [0, {c.count - 1}], got {k}")
    values = dict(zip(c.names, (float(v) for v in c.values(range(k, k + 1))[0]), strict=True))
    return _show(ev, values, f"{c.name}: sample {k}", sample=k)


def _worst_point(c, ev, out: Path, rid: str) -> int:  # noqa: ANN001
    import json

    from acs.errors import AcsInputError

    path = out / "worst_case.json"
    if not path.is_file():
        raise AcsInputError(f"no worst-case search in {out} (run the campaign first)")
    found = {w["id"]: w for w in json.loads(path.read_text(encoding="utf-8"))["worst"]}
    if rid not in found:
        raise AcsInputError(f"--worst: no worst point of {rid!r} in {path}; have {sorted(found)}")
    values = {n: float(found[rid]["parameters"][n]) for n in c.names}
    return _show(ev, values, f"{c.name}: worst point of {rid} ({found[rid]['origin']})")


def _show(ev, values: dict, title: str, sample: int = 0) -> int:  # noqa: ANN001
    from acs.review.requirements import format_value

    print(title)
    for n, v in values.items():
        print(f"  {n} = {v!r}")
    a, results = ev.results(values, sample)
    if a is not None:
        print(f"  closed loop {'stable' if a.stability.stable else 'UNSTABLE'}")
    for r in results:
        tag = "PASS" if r.passed else "FAIL"
        print(f"  [{tag}] {r.id}: {format_value(r.value)} {r.unit} ({r.worst}) {r.message}")
    return 0 if all(r.passed for r in results) else 1


def run(args: argparse.Namespace) -> int:
    from acs.campaign.engine import Engine

    if args.workers is not None and args.workers < 1:
        from acs.errors import AcsInputError

        raise AcsInputError(f"--workers must be >= 1, got {args.workers}")
    one = args.sample is not None or args.worst is not None
    # the cluster starts (workers spawn and import) while this process designs
    with Engine(
        workers=None if one else args.workers, scheduler=None if one else args.scheduler
    ) as engine:
        return _run(args, engine)


def _run(args: argparse.Namespace, engine) -> int:  # noqa: ANN001
    from acs.campaign.engine import Progress, Task
    from acs.campaign.summary import campaign_summary
    from acs.errors import AcsInputError
    from acs.io.campaign_results import ResultStore, write_json, write_table

    if args.samples is not None and args.samples < 1:
        raise AcsInputError(f"--samples must be >= 1, got {args.samples}")
    path = str(args.campaign.resolve())
    c, ev = load_evaluator(path, args.samples)
    out = args.out or Path("reports") / "campaigns" / c.name
    if args.sample is not None:
        return _one(c, ev, args.sample)
    only = c.worst_case.requirements if c.worst_case is not None else ()
    if args.worst is not None:
        return _worst_point(c, _loop_only(path, args.samples, only), out, args.worst)
    store = ResultStore(out, _header(c, ev), resume=args.resume)
    todo = [k for k in range(c.count) if k not in store.rows]
    task = Task(
        make=functools.partial(_evaluator_only, path, args.samples), names=c.names, pass_sample=True
    )
    values = c.values()
    quiet = args.no_progress or not sys.stderr.isatty()

    def write(text: str) -> None:
        if not quiet:
            sys.stderr.write(text)

    bar = Progress(c.count, len(store.rows), write)

    def on_row(row: dict) -> None:
        store.append(row)
        bar(row)

    try:
        engine.run(task, [(k, tuple(values[k])) for k in todo], on_row=on_row)
    finally:
        store.close()
        if not quiet:
            sys.stderr.write("\n")
    rows = [r for r in store.sorted_rows() if r["sample"] < c.count]  # --samples may shrink
    write_table(out, rows, c.names, [q for r in ev.quantities for q in (r, f"{r}.passed")])
    reqs = [(r.id, r.sense, r.limit) for r in ev.all_requirements]
    summary = campaign_summary(c.name, reqs, rows, c.names, c.statistics)
    write_json(out / "summary.json", summary)
    _print_summary(summary)
    if c.worst_case is not None and not args.no_worst_case:
        loop_task = Task(
            make=functools.partial(_loop_only, path, args.samples, only), names=c.names
        )
        _worst_cases(c, loop_task.make(), rows, out, loop_task, engine)
    print(f"results: {out}")
    return 1 if summary["passed"] is False else 0


def _print_summary(s: dict) -> None:
    print(f"{s['campaign']}: {s['samples']} samples, {s['errors']} raised")
    for q in s["requirements"]:
        sm = q["summary"]
        lo, hi = q["interval"]
        verdict = {True: "PASS", False: "FAIL", None: "----"}[q["passed"]]
        top = ", ".join(f"{p} ({r:+.2f})" for p, r in q["sensitivity"][:2] if r is not None)
        print(
            f"  [{verdict}] {q['id']} ({q['sense']} {q['limit']:g}): min {sm['min']}, mean "
            f"{sm['mean']}, max {sm['max']}; failing {q['failures']}/{s['samples']} "
            f"(CI {lo:.4f}..{hi:.4f}, upper {q['upper_bound']:.4f}); most influential: {top}"
        )
    cl = s["claim"]
    print(
        f"  claiming {cl['probability']:.4%} at {cl['confidence']:.0%} confidence needs "
        f"{cl['samples_needed_zero_failures']} samples without a failure"
    )


def _worst_cases(c, ev, rows, out: Path, task, engine) -> None:  # noqa: ANN001
    """The ``[worst_case]`` search of each named requirement (:mod:`acs.campaign.worst`):
    the corners and the global phase's generations through the engine (in parallel on a
    cluster; every point evaluated once for all the requirements), the local searches here."""
    import math
    import zlib

    import numpy as np

    from acs.campaign.engine import run_points
    from acs.campaign.worst import GlobalSearch, box_corners, periodic_parameters, worst_case
    from acs.io.campaign_results import write_json

    wc = c.worst_case
    bounds = c.bounds()
    periodic = periodic_parameters(c.names, bounds)
    reqs = {r.id: r for r in ev.requirements}
    seen: dict[tuple[float, ...], dict | None] = {}  # point -> its values (None: raised)

    def batch(xs) -> list[dict | None]:  # noqa: ANN001
        keys = [tuple(map(float, x)) for x in xs]
        new = list(dict.fromkeys(k for k in keys if k not in seen))
        for k, r in zip(new, run_points(engine, task, new), strict=True):
            seen[k] = r["values"] if r["status"] == "ok" else None
        return [seen[k] for k in keys]

    corners = box_corners(bounds, periodic) if wc.corners else []
    corner_rows = batch(corners)
    found = []
    for rid in wc.requirements or tuple(reqs):
        sign = 1.0 if reqs[rid].sense == "min" else -1.0

        def signed(v: dict | None, rid: str = rid, sign: float = sign) -> float:
            return -math.inf if v is None or v.get(rid) is None else sign * float(v[rid])

        def f(x: np.ndarray, signed=signed) -> float:  # noqa: ANN001
            return signed(ev.evaluate(dict(zip(c.names, map(float, x), strict=True))))

        ok = sorted((r for r in rows if r["status"] == "ok"), key=lambda r: signed(r["values"]))
        g = GlobalSearch(
            evaluations=wc.global_evaluations, population=wc.population,
            seed=(c.seed, zlib.crc32(rid.encode())),
        )  # fmt: skip
        w = worst_case(
            f, bounds, starts=_starts(c, ok, signed, bounds, wc.starts), corners=bool(corners),
            corner_values=[signed(v) for v in corner_rows] or None, periodic=periodic,
            max_evaluations=wc.max_evaluations, global_search=g,
            evaluate_many=lambda xs, signed=signed: [signed(v) for v in batch(xs)],
        )  # fmt: skip
        value = None if not math.isfinite(w.value) else sign * w.value
        n = w.evaluations + len(corners)
        found.append(
            {
                "id": rid,
                "value": value,
                "limit": reqs[rid].limit,
                "passed": value is not None
                and (value >= reqs[rid].limit if sign > 0 else value <= reqs[rid].limit),
                "parameters": dict(zip(c.names, map(float, w.x), strict=True)),
                "origin": w.origin,
                "evaluations": n,
                "global_evaluations": w.global_evaluations,
                "campaign_min" if sign > 0 else "campaign_max": (
                    ok[0]["values"].get(rid) if ok else None
                ),
            }
        )
        print(
            f"  worst {rid}: {value} ({w.origin}, {n} evaluations, {w.global_evaluations} global)"
        )
    write_json(out / "worst_case.json", {"campaign": c.name, "worst": found})


def _starts(c, ok: list, signed, bounds, n: int) -> list:  # noqa: ANN001
    """The ``n`` worst samples (``ok``, worst first) and the corner their rank correlations
    point at from the worst one (:func:`acs.campaign.worst.sensitivity_corner`)."""
    import numpy as np

    from acs.campaign.statistics import spearman
    from acs.campaign.worst import sensitivity_corner

    starts = [np.array([r["parameters"][k] for k in c.names]) for r in ok[:n]]
    if starts:
        y = [signed(r["values"]) for r in ok]
        rho = [spearman([r["parameters"][k] for r in ok], y) for k in c.names]
        starts.append(sensitivity_corner(starts[0], bounds, rho))
    return starts
