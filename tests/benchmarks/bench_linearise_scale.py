"""Benchmark: ``linear_model`` scaling with the mode count, analytic vs AD (run with python).

The seed satellite with its FE appendages raised to ``n/2`` cantilever modes each (``n`` =
10, 50, 100, 200 by default; acs's own FE generator, as in ``bench_mpc.py``), linearised in
inertial hold with every mode kept. For each ``n``: the model build (``parse_model``: the FE
eigen-solution and invariants), ``linear_model(..., method=ANALYTIC)`` and, up to
``--ad-max`` modes, ``linear_model(..., method=AD)`` (casadi Jacobians), interleaved,
median of ``--repeat``. Prints times, the AD/analytic ratio, and the growth exponent between
successive sizes (target of issue 16: < 10 s at 200 modes, growth no worse than n^2).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_mpc import spacecraft  # noqa: E402

from acs.model.linearise import Method  # noqa: E402
from acs.model.truncated_model import linear_model  # noqa: E402


def _timed(fn):  # noqa: ANN001, ANN202
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--modes", type=int, nargs="+", default=[10, 50, 100, 200])
    ap.add_argument("--ad-max", type=int, default=50)
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    print(
        f"{'modes':>5} {'states':>6} {'build s':>8} {'analytic s':>10} {'AD s':>8} {'AD/an':>6}"
        f" {'growth an':>9}"
    )
    prev = None
    for n in args.modes:
        t_build, sc = _timed(lambda n=n: spacecraft(n))
        t_an, t_ad = [], []
        for _ in range(args.repeat):
            dt, (lin, _) = _timed(lambda sc=sc: linear_model(sc, method=Method.ANALYTIC))
            t_an.append(dt)
            if n <= args.ad_max:
                t_ad.append(_timed(lambda sc=sc: linear_model(sc, method=Method.AD))[0])
        an = statistics.median(t_an)
        ad = statistics.median(t_ad) if t_ad else math.nan
        growth = math.log(an / prev[1]) / math.log(n / prev[0]) if prev else math.nan
        print(
            f"{n:>5} {lin.sys.nstates:>6} {t_build:>8.2f} {an:>10.2f} {ad:>8.2f} "
            f"{ad / an:>6.1f} {growth:>9.2f}"
        )
        prev = (n, an)


if __name__ == "__main__":
    main()
