"""Benchmark: linear evaluation of the bundled campaign, in-process against 2 workers.

Run ``python tests/benchmarks/bench_campaign.py [--samples N]`` from the repository root.
Prints measured figures, each next to its peer of the same run; nothing is asserted.

1. Per-sample cost split: relinearisation (perturbed spacecraft -> truncated linear model ->
   design plant -> loop) against the loop analysis and requirement evaluation.
2. Samples per second of the first ``N`` samples of ``designs/campaigns/seed_pd_notch.toml``
   (every loop requirement, the flexible-mode assessment included) in-process and on a
   2-worker ``LocalCluster`` (cluster start-up and the workers' one-off design included,
   and reported apart), with the speed-up and the samples per core-second.
"""

from __future__ import annotations

import argparse
import functools
import statistics
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BUNDLED = ROOT / "designs" / "campaigns" / "seed_pd_notch.toml"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=16)
    n = ap.parse_args().samples

    from acs.campaign.engine import Task, run_samples
    from acs.cli.campaign import _evaluator_only, load_evaluator

    t0 = time.perf_counter()
    c, ev = load_evaluator(str(BUNDLED))
    print(f"setup (read files, design the controller): {time.perf_counter() - t0:.2f} s")
    X = c.values(range(n))
    names = c.names

    relin, total = [], []
    for x in X[:4]:
        v = dict(zip(names, map(float, x), strict=True))
        t = time.perf_counter()
        ev.loop(v)
        t1 = time.perf_counter()
        ev.evaluate(v)
        t2 = time.perf_counter()
        relin.append(t1 - t)
        total.append(t2 - t1)
    r, a = statistics.median(relin), statistics.median(total)
    print(
        f"per sample: relinearisation {r:.3f} s, full evaluation (relinearisation + analysis +"
        f" requirements) {a:.3f} s; relinearisation share {r / a:.1%}"
    )

    task = Task(make=functools.partial(_evaluator_only, str(BUNDLED)), names=names)
    samples = [(k, tuple(X[k])) for k in range(n)]
    rows: list = []
    t = time.perf_counter()
    run_samples(task, samples, on_row=rows.append)
    t_in = time.perf_counter() - t
    rows2: list = []
    t = time.perf_counter()
    run_samples(task, samples, on_row=rows2.append, workers=2)
    t_2 = time.perf_counter() - t
    eval_2 = sum(r["wall_s"] for r in rows2)
    print(f"in-process: {n} samples in {t_in:.1f} s = {n / t_in:.3f} samples/s")
    print(
        f"2 workers:  {n} samples in {t_2:.1f} s = {n / t_2:.3f} samples/s (worker evaluation "
        f"time summed over both workers {eval_2:.1f} s; wall time also holds cluster start-up and"
        " each worker's design)"
    )
    print(f"speed-up 2 workers / in-process: {t_in / t_2:.2f}x")
    print(f"samples per core-second (in-process): {n / t_in:.3f}")
    same = [
        {k: v for k, v in x.items() if k != "wall_s"}
        for x in sorted(rows, key=lambda r: r["sample"])
    ] == [
        {k: v for k, v in x.items() if k != "wall_s"}
        for x in sorted(rows2, key=lambda r: r["sample"])
    ]
    print(f"rows identical in-process and on 2 workers: {same}")


if __name__ == "__main__":
    main()
