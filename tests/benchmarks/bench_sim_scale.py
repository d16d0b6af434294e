"""Benchmark: ``acs simulate`` at scale, the compile rule against compiling always.

Run ``python tests/benchmarks/bench_sim_scale.py [--cases m200:1 m200:10 m50:100 e8:1]``.
Not collected by pytest.

Models (written to a temporary folder, as ``bench_cli_scale.py``): ``mN`` is
``models/seed_sat.toml`` with each FE appendage raised to ``N/2`` cantilever modes; ``e8``
has eight appendages of ten modes (the seed's antenna and panel tables four times each, at
other mounting points). The scenario is the seed's free motion (hinge drive, then a bus
torque) shortened to the case's duration. ``mN`` cases run at ``--step 0.0025`` (issue 16's
figures; the default step at 200 modes is 12 us), ``e8`` at its default step (0.82 ms).

Each case runs in a fresh interpreter (what the user waits for), first with an empty
``ACS_CACHE_DIR`` (first run) and then again (warm), under two policies measured in the same
run: the default (compile when the prediction says it pays, acs.sim.compile) and its peer
``ACS_COMPILE=always`` (compile whenever the size limit allows: the previous policy). Prints
CPU seconds (user + system of the child, steadier under load than wall time), wall time, the
real-time factor (simulated / wall seconds), the ratio always / default, and the load.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "models" / "seed_sat.toml"
SCENARIO = ROOT / "models" / "scenarios" / "seed_free_motion.toml"
_ANT = "# ------------------------------------------------------------------------- antenna boom"
_PAN = "# ------------------------------------------------------------------------- solar panel"

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_cli_scale import model_file as scaled_model  # noqa: E402  (the same scaled seed)


def eight_appendages(folder: Path) -> Path:
    """Four antennas and four hinged panels of ten modes each (the seed's tables)."""
    head, rest = SEED.read_text().split(_ANT)
    ant, pan = rest.split(_PAN)
    ant = re.sub(r"^n_modes = \d+", "n_modes = 10", ant, flags=re.M)
    pan = re.sub(r"^n_modes = \d+", "n_modes = 10", pan, flags=re.M)
    parts = [head.replace('name = "seed_sat"', 'name = "eight_appendages"')]
    ant_at = [
        ("[0.8, 0.3, 0.9]", "[20.0, -35.0, 10.0]"),
        ("[-0.8, -0.3, 0.9]", "[200.0, -35.0, 10.0]"),
        ("[0.3, 0.8, -0.9]", "[110.0, 35.0, 0.0]"),
        ("[-0.3, -0.8, -0.9]", "[-70.0, 35.0, 0.0]"),
    ]
    for i, (pt, ori) in enumerate(ant_at):
        parts.append(
            ant.replace('name = "antenna"', f'name = "antenna{i}"')
            .replace("point_m = [0.8, 0.3, 0.9]", f"point_m = {pt}")
            .replace("orientation_zyx_deg = [20.0, -35.0, 10.0]", f"orientation_zyx_deg = {ori}")
        )
    for i in range(4):
        side = -1.0 if i % 2 == 0 else 1.0
        z = 0.2 if i < 2 else -0.6
        parts.append(
            pan.replace('name = "panel"', f'name = "panel{i}"')
            .replace("point_m = [0.0, -0.8, 0.2]", f"point_m = [0.0, {0.8 * side}, {z}]")
            .replace("orientation_zyx_deg = [-90.0, 0.0, 0.0]",
                     f"orientation_zyx_deg = [{90.0 * side}, 0.0, 0.0]")
            .replace("axis = [0.0, -1.0, 0.0]", f"axis = [0.0, {side}, 0.0]")
        )  # fmt: skip
    path = folder / "eight_appendages.toml"
    path.write_text("".join(parts))
    return path


def scenario(duration: float, folder: Path, *, eight: bool) -> Path:
    s = SCENARIO.read_text().replace("duration_s = 200.0", f"duration_s = {duration:g}")
    s = s.replace("t_end_s = 10.0", f"t_end_s = {min(10.0, duration) / 2:g}")
    s = s.replace("t_start_s = 20.0", f"t_start_s = {duration / 2:g}")
    s = s.replace("t_end_s = 40.0", f"t_end_s = {duration:g}")
    if eight:
        s = s.replace(
            "{ panel = 0.0 }", "{ panel0 = 0.0, panel1 = 0.0, panel2 = 0.0, panel3 = 0.0 }"
        )
        s = s.replace("{ panel = 0.5 }", "{ panel0 = 0.5 }")
    path = folder / f"scenario_{duration:g}{'_e8' if eight else ''}.toml"
    path.write_text(s)
    return path


def simulate(model: Path, scen: Path, step: str | None, cache: Path, env_extra: dict) -> dict:
    """One ``acs simulate`` in a fresh interpreter: wall, CPU-s, its JSON summary."""
    out = cache.parent / "out.csv"
    cmd = [sys.executable, "-m", "acs.cli.main", "simulate", str(model), "--scenario", str(scen),
           "--out", str(out), "--force", "--json"] + (["--step", step] if step else [])  # fmt: skip
    env = {**os.environ, "ACS_CACHE_DIR": str(cache), **env_extra}
    env.pop("ACS_NO_COMPILE", None)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run(cmd, env=env, cwd=ROOT, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    doc = json.loads(p.stdout)
    return {"wall": wall, "cpu": cpu, "doc": doc}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="+", default=["m200:1", "m200:10", "m50:100", "e8:1"])
    args = ap.parse_args()
    policies = {"rule": {}, "always": {"ACS_COMPILE": "always"}}
    print(f"load average {os.getloadavg()[0]:.1f} (2 cores); CPU-s = user + system of the run")
    print(f"{'case':>9} {'policy':>7} {'run':>6} {'CPU-s':>7} {'wall s':>7} {'x real':>7} "
          f"{'compiled':>8} {'always/rule CPU':>15}")  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for case in args.cases:
            name, dur = case.split(":")
            duration = float(dur)
            eight = name == "e8"
            model = eight_appendages(folder) if eight else scaled_model(int(name[1:]), folder)
            scen = scenario(duration, folder, eight=eight)
            step = None if eight else "0.0025"
            cpu = {}
            for pol, env in policies.items():
                cache = folder / f"cache_{name}_{dur}_{pol}"
                for run in ("first", "warm"):
                    r = simulate(model, scen, step, cache, env)
                    cpu[pol, run] = r["cpu"]
                    ratio = f"{cpu[pol, run] / cpu['rule', run]:.2f}" if pol != "rule" else ""
                    print(f"{case:>9} {pol:>7} {run:>6} {r['cpu']:7.1f} {r['wall']:7.1f} "
                          f"{duration / r['wall']:7.3f} {str(r['doc']['compiled_rhs']):>8} "
                          f"{ratio:>15}", flush=True)  # fmt: skip
            print(f"{'':>9} load average {os.getloadavg()[0]:.1f}", flush=True)


if __name__ == "__main__":
    main()
