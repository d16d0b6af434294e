"""Benchmark: where ``acs report`` spends its time (issue 16).

Run ``python tests/benchmarks/bench_report.py [--modes 200] [--no-scale] [--no-peer]``.
Not collected by pytest.

1. The seed report's phases (``designs/seed_pd_notch.toml``), in this process and serially
   (``ACS_PARALLEL=0``) so that each phase's CPU time is its own: design, nominal
   analysis, full model, hinge sweep, dispersion sweep, step, flights, then the figures,
   the PNGs and the PDF; wall and CPU seconds, share of the CPU.
2. ``acs report designs/seed_pd_notch.toml`` end to end in a fresh interpreter, warm
   (the disk cache of compiled code filled by a first run), against the peer measured in
   the same run: the previous path, ``ACS_PARALLEL=0 ACS_SINGLE_BLAS=0`` (everything in one
   process, the BLAS libraries' own thread count). Both write margins.json; the script
   says whether they are identical (tests/benchmarks/compare_margins.py; the previous
   path's BLAS threads move a few values by at most a few ULP).
3. ``acs report --no-fly`` of the PD + notch design on the seed satellite scaled to
   ``--modes`` kept modes (each FE appendage raised to n/2 modes, as
   bench_cli_scale.py), end to end; the same peer with ``--scale-peer``.

Prints the load average: the machine is shared; CPU seconds are the steadier figure.
Targets (issue 16): seed report < 20 s wall on a quiet machine, warm; 200 modes --no-fly
< 60 s.
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SEED_DESIGN = ROOT / "designs" / "seed_pd_notch.toml"
sys.path.insert(0, str(Path(__file__).parent))

from bench_cli_scale import model_file  # noqa: E402
from compare_margins import differences, ulps  # noqa: E402

PREVIOUS = {"ACS_PARALLEL": "0", "ACS_SINGLE_BLAS": "0"}


def phases() -> list[tuple[str, float, float]]:
    """(phase, wall s, CPU s) of the seed report, serially in this process."""
    os.environ["ACS_PARALLEL"] = "0"
    from acs.cli.reviewing import load_spec, review_spec
    from acs.report.figures import review_figures
    from acs.report.pdf import write_pdf

    out: list[tuple[str, float, float]] = []
    marks: list[tuple[str, float, float]] = []
    w0, c0 = time.perf_counter(), time.process_time()
    spec = load_spec(SEED_DESIGN, need_requirements=True)
    review, _ = review_spec(
        spec, progress=lambda st, f: marks.append((st, time.perf_counter(), time.process_time()))
    )
    prev = (w0, c0)
    names = {"waiting for the other core": "full model + dispersion sweep"}
    for k, (st, w, c) in enumerate(marks):
        if st in review.timings:
            label = "load files" if k == 0 else names.get(st, st)
            out.append((label, w - prev[0], c - prev[1]))
            prev = (w, c)
    with tempfile.TemporaryDirectory() as tmp:

        def timed(name: str, fn):  # noqa: ANN001, ANN202
            w, c = time.perf_counter(), time.process_time()
            r = fn()
            out.append((name, time.perf_counter() - w, time.process_time() - c))
            return r

        figs = timed("figures (built)", lambda: review_figures(review))
        timed(
            "PNG files",
            lambda: [f.figure.savefig(Path(tmp) / f"{f.name}.png", dpi=110) for f in figs],
        )
        timed("PDF", lambda: write_pdf(Path(tmp) / "r.pdf", review, figs))
    del os.environ["ACS_PARALLEL"]
    return out


def run_cli(args: list[str], env: dict[str, str] | None = None) -> tuple[float, float]:
    """Wall and CPU seconds (user + system of the child and its own children)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "acs.cli.main", *args],
        check=True,
        stdout=subprocess.DEVNULL,
        cwd=ROOT,
        env={**os.environ, **(env or {})},
    )
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def _line(name: str, now: tuple[float, float], old: tuple[float, float] | None) -> str:
    s = f"{name:34s} {now[0]:7.1f} s wall {now[1]:7.1f} CPU-s"
    if old is not None:
        s += f"   previous path {old[0]:7.1f} s wall {old[1]:7.1f} CPU-s"
        s += f"   ratio wall {old[0] / now[0]:.2f}x, CPU {old[1] / now[1]:.2f}x"
    return s


def _compare(a: Path, b: Path) -> str:
    import json

    old, new = (json.loads(p.read_text()) for p in (a, b))
    n = len(differences(old, new))
    return "identical" if n == 0 else f"{n} values differ, largest {ulps(old, new):g} ULP"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--modes", type=int, default=200)
    ap.add_argument("--no-scale", action="store_true", help="skip the scaled model")
    ap.add_argument("--no-peer", action="store_true", help="skip the previous path (seed)")
    ap.add_argument("--scale-peer", action="store_true", help="previous path at scale too")
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} at start")
    ph = phases()
    total = sum(c for _, _, c in ph)
    print("seed report phases (serial, this process):")
    for name, w, c in ph:
        print(f"  {name:28s} {w:7.2f} s wall {c:7.2f} CPU-s {100 * c / total:5.1f} %")
    print(f"  {'total':28s} {sum(w for _, w, _ in ph):7.2f} s wall {total:7.2f} CPU-s")
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        seed = ["report", str(SEED_DESIGN), "--force", "--out"]
        run_cli([*seed, str(t / "warm")])  # fills the disk cache of compiled code
        now = run_cli([*seed, str(t / "now")])
        old = None if args.no_peer else run_cli([*seed, str(t / "old")], PREVIOUS)
        print(_line("acs report seed_pd_notch (warm)", now, old))
        if old is not None:
            print(
                "  margins.json of the previous path vs now: "
                + _compare(t / "old" / "margins.json", t / "now" / "margins.json")
            )
        if not args.no_scale:
            models, designs = t / "models", t / "designs"
            models.mkdir()
            designs.mkdir()
            m = model_file(args.modes, models)
            text = SEED_DESIGN.read_text().replace("../models/seed_sat.toml", f"../models/{m.name}")
            text = re.sub(
                r'^name = "seed_pd_notch"', f'name = "seed{args.modes}_pd_notch"', text, flags=re.M
            )
            (designs / "scenarios").symlink_to(ROOT / "designs" / "scenarios")
            d = designs / f"seed{args.modes}_pd_notch.toml"
            d.write_text(text)
            cmd = ["report", str(d), "--no-fly", "--force", "--out"]
            now = run_cli([*cmd, str(t / "scale_now")])
            old = run_cli([*cmd, str(t / "scale_old")], PREVIOUS) if args.scale_peer else None
            print(_line(f"acs report --no-fly, {args.modes} modes", now, old))
    print(f"load average {os.getloadavg()[0]:.1f} at end")


if __name__ == "__main__":
    main()
