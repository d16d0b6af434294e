"""Benchmark: linear evaluation of the bundled campaign, in-process against 2 workers.

Run ``python tests/benchmarks/bench_campaign.py [--samples N]`` from the repository root.
Prints measured figures, each next to its peer of the same run; nothing is asserted.

1. Per-sample cost of the general path (``analysis = "full"``: casadi relinearisation and
   the review's ``analyse_loop``) against the fast path (``"fast"``, the default), with every
   requirement of the design and margin-only (rigid-gm, rigid-pm, modulus).
2. Samples per second of the first ``N`` samples of ``designs/campaigns/seed_pd_notch.toml``
   on the fast path, margin-only and with every requirement, in-process and on a 2-worker
   ``LocalCluster`` (its start-up, with the evaluator sent to the workers, timed apart),
   with the speed-up and the samples per core-second. The figures depend on the load of
   the machine (printed first): run it on an idle one.
"""

from __future__ import annotations

import argparse
import functools
import os
import statistics
import tempfile
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BUNDLED = ROOT / "designs" / "campaigns" / "seed_pd_notch.toml"
MARGINS = ("rigid-gm", "rigid-pm", "modulus")


def _margin_only(folder: Path) -> Path:
    reqs = ", ".join(f'"{r}"' for r in MARGINS)
    text = BUNDLED.read_text().replace("samples = 200", f"samples = 200\nrequirements = [{reqs}]")
    text = text.replace('design = "../', f'design = "{BUNDLED.parent.parent}/')
    p = folder / "margins.toml"
    p.write_text(text)
    return p


def _per_sample(ev, X, names) -> float:  # noqa: ANN001
    t = []
    for x in X:
        v = dict(zip(names, map(float, x), strict=True))
        t0 = time.perf_counter()
        ev.evaluate(v)
        t.append(time.perf_counter() - t0)
    return statistics.median(t)


def _rates(path: Path, n: int, label: str) -> None:
    from acs.campaign.engine import Engine, Task, run_samples
    from acs.cli.campaign import _evaluator_only, load_evaluator

    c, _ = load_evaluator(str(path))
    X = c.values(range(n))
    task = Task(make=functools.partial(_evaluator_only, str(path)), names=c.names)
    samples = [(k, tuple(X[k])) for k in range(n)]
    rows: list = []
    t = time.perf_counter()
    run_samples(task, samples, on_row=rows.append)
    t_in = time.perf_counter() - t
    rows2: list = []
    t = time.perf_counter()
    with Engine(workers=2) as engine:
        engine.run(task, samples[:2], on_row=lambda r: None)  # start-up, evaluator sent
        t_up = time.perf_counter() - t
        t = time.perf_counter()
        engine.run(task, samples, on_row=rows2.append)
        t_2 = time.perf_counter() - t
    eval_2 = sum(r["wall_s"] for r in rows2)
    print(f"[{label}] in-process: {n} samples in {t_in:.1f} s = {n / t_in:.3f} samples/s")
    print(
        f"[{label}] 2 workers:  {n} samples in {t_2:.1f} s = {n / t_2:.3f} samples/s after a "
        f"start-up of {t_up:.1f} s (cluster, evaluator sent, 2 samples); evaluation time "
        f"summed over both workers {eval_2:.1f} s = {n / eval_2:.3f} samples per worker-second"
    )
    print(f"[{label}] speed-up 2 workers / in-process: {t_in / t_2:.2f}x")
    print(f"[{label}] samples per core-second (in-process): {n / t_in:.3f}")

    def strip(rs: list) -> list:
        rs = sorted(rs, key=lambda r: r["sample"])
        return [{k: v for k, v in x.items() if k != "wall_s"} for x in rs]

    print(f"[{label}] rows identical in-process and on 2 workers: {strip(rows) == strip(rows2)}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=40)
    ap.add_argument("--skip-full", action="store_true", help="no per-sample full-path figure")
    n = ap.parse_args().samples
    from acs.cli.campaign import load_evaluator

    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    t0 = time.perf_counter()
    c, ev = load_evaluator(str(BUNDLED))
    print(f"setup (read files, design the controller): {time.perf_counter() - t0:.2f} s")
    X = c.values(range(4))
    mo = tuple(r for r in ev.requirements if r.id in MARGINS)
    fast_all = _per_sample(ev, X, c.names)
    fast_mo = _per_sample(replace(ev, requirements=mo), X, c.names)
    print(f"per sample, fast path: every requirement {fast_all:.3f} s, margin-only {fast_mo:.3f} s")
    if not ap.parse_args().skip_full:
        full_all = _per_sample(replace(ev, analysis="full"), X, c.names)
        full_mo = _per_sample(replace(ev, analysis="full", requirements=mo), X, c.names)
        print(
            f"per sample, full path: every requirement {full_all:.3f} s, margin-only "
            f"{full_mo:.3f} s; fast/full speed-up {full_all / fast_all:.2f}x (every "
            f"requirement), {full_mo / fast_mo:.2f}x (margin-only)"
        )
    with tempfile.TemporaryDirectory() as tmp:
        _rates(_margin_only(Path(tmp)), n, "margin-only")
    _rates(BUNDLED, max(n // 4, 8), "every requirement")


if __name__ == "__main__":
    main()
