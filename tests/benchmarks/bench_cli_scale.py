"""Benchmark: ``acs modes`` and ``acs linearise`` end to end versus the mode count.

Run ``python tests/benchmarks/bench_cli_scale.py [--modes 10 50 100 200] [--repeat 1]``.
Not collected by pytest.

The seed satellite (``models/seed_sat.toml``) with each FE appendage raised to ``n/2``
cantilever modes (``n_modes`` of its ``[appendage.modal_data.*]`` table, acs's own FE
generator, as ``bench_linearise_scale.py``), written to a temporary model file; each command
runs in a fresh interpreter (``python -m acs.cli.main``), so the time is what a user waits:
start-up, model build (FE eigen-solution, invariants), linearisation, output. The seed model
itself is the first row. Peer in the same run: ``python -c "import numpy"`` (the floor of
any command). Prints the median wall time, the load average, and the growth exponent between
successive sizes (issue 16: < 10 s at 200 modes, growth no worse than n^2, seed < 1 s).
"""

from __future__ import annotations

import argparse
import math
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "models" / "seed_sat.toml"


def model_file(n_modes: int, folder: Path) -> Path:
    """The seed model with at least ``n_modes / 2`` modes per FE appendage."""
    half = n_modes // 2
    text = re.sub(
        r"^n_modes = (\d+)",
        lambda m: f"n_modes = {max(int(m.group(1)), half)}",
        SEED.read_text(),
        flags=re.M,
    )
    path = folder / f"seed_{n_modes}.toml"
    path.write_text(text)
    return path


def timed(cmd: list[str]) -> tuple[float, float]:
    """Wall time and CPU time (user + system of the child: steadier under load)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, cwd=ROOT)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def median_of(cmd: list[str], repeat: int) -> tuple[float, float]:
    runs = [timed(cmd) for _ in range(repeat)]
    return statistics.median(r[0] for r in runs), statistics.median(r[1] for r in runs)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--modes", type=int, nargs="+", default=[10, 50, 100, 200])
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    py = [sys.executable]
    acs = [*py, "-m", "acs.cli.main"]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        cases = [("seed", SEED)] + [(str(n), model_file(n, folder)) for n in args.modes]
        floor = median_of([*py, "-c", "import numpy"], 3)
        print(
            f"python -c 'import numpy': {floor[0]:.2f} s wall, {floor[1]:.2f} CPU-s; "
            f"load average {os.getloadavg()[0]:.1f}"
        )
        print(
            f"{'modes':>6} {'modes s':>8} {'CPU-s':>6} {'linearise s':>11} {'CPU-s':>6} "
            f"{'growth CPU m/l':>14} {'load':>5}"
        )
        prev = None
        for label, path in cases:
            t_m, c_m = median_of([*acs, "modes", str(path), "--json"], args.repeat)
            out = folder / f"lin_{label}.npz"
            cmd = [*acs, "linearise", str(path), "--out", str(out), "--force", "--json"]
            t_l, c_l = median_of(cmd, args.repeat)
            growth = ""
            if label != "seed" and prev is not None:
                n0, m0, l0 = prev
                n = int(label)
                growth = (
                    f"{math.log(c_m / m0) / math.log(n / n0):.2f}/"
                    f"{math.log(c_l / l0) / math.log(n / n0):.2f}"
                )
            if label != "seed":
                prev = (int(label), c_m, c_l)
            load = os.getloadavg()[0]
            print(
                f"{label:>6} {t_m:>8.2f} {c_m:>6.2f} {t_l:>11.2f} {c_l:>6.2f} {growth:>14} "
                f"{load:>5.1f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
