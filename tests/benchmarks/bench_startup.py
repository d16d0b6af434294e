"""Benchmark: CLI start-up (run ``python tests/benchmarks/bench_startup.py [--repeat N]``).

Each case is a fresh interpreter, run ``--repeat`` times interleaved with its peers, and
reported as the median wall time and the median CPU time (user + system of the child,
less sensitive to a loaded machine than wall time). Peers measured in the same run:

* ``python -c pass`` (the interpreter alone) and ``python -c "import numpy"`` (the floor of
  any acs command: the parser uses numpy);
* ``python -c "import control"``: the floor of every command whose result is a
  python-control ``StateSpace`` (modes, linearise, design, verify, report, check).

Cases: ``acs --help``, every ``acs COMMAND --help``, and the fixed start-up of each command
as it runs: ``acs COMMAND missing.toml`` imports everything the command needs, then stops on
the missing file (exit 2) before doing any work. Targets (issue 16): ``acs --help`` < 0.5 s,
a command's fixed start-up < 1 s. Not collected by pytest.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

PY = sys.executable
ACS = [PY, "-m", "acs.cli.main"]
MISSING = "/nonexistent/missing.toml"

#: Fixed start-up of a running command: argv after ``acs`` (stops on the missing file).
RUNNING = {
    "modes": ["modes", MISSING],
    "linearise": ["linearise", MISSING, "--out", "/tmp/acs-bench-startup.npz"],
    "simulate": ["simulate", MISSING, "--scenario", MISSING, "--out", "/tmp/acs-bench.csv"],
    "design": ["design", MISSING],
    "verify": ["verify", MISSING],
    "report": ["report", MISSING, "--no-fly"],
    "check": ["check", MISSING],
}


def _run_once(cmd: list[str]) -> tuple[float, float]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--no-running", action="store_true", help="skip the running commands")
    args = ap.parse_args(argv)
    cases: dict[str, list[str]] = {
        "python -c pass": [PY, "-c", "pass"],
        "import numpy": [PY, "-c", "import numpy"],
        "import control": [PY, "-c", "import control"],
        "acs --help": [*ACS, "--help"],
    }
    from acs.cli.main import COMMANDS

    for c in COMMANDS:
        name = c.replace("_", "-")
        cases[f"acs {name} --help"] = [*ACS, name, "--help"]
    if not args.no_running:
        for name, rest in RUNNING.items():
            cases[f"acs {name} (start-up)"] = [*ACS, *rest]
    samples: dict[str, list[tuple[float, float]]] = {k: [] for k in cases}
    env_note = f"load average {os.getloadavg()[0]:.2f}"
    for _ in range(args.repeat):  # interleaved: every case sees the same machine load
        for k, cmd in cases.items():
            samples[k].append(_run_once(cmd))
    med = {
        k: (statistics.median(w for w, _ in v), statistics.median(c for _, c in v))
        for k, v in samples.items()
    }
    numpy_wall, numpy_cpu = med["import numpy"]
    control_wall, control_cpu = med["import control"]
    print(f"CLI start-up, median of {args.repeat} interleaved runs ({env_note} at start)")
    print(f"{'case':32s} {'wall s':>8s} {'cpu s':>8s} {'/numpy':>8s} {'/control':>9s}")
    for k, (w, c) in med.items():
        print(f"{k:32s} {w:8.3f} {c:8.3f} {w / numpy_wall:8.2f} {w / control_wall:9.2f}")
    print(
        f"acs --help / import numpy: wall {med['acs --help'][0] / numpy_wall:.2f}x, "
        f"cpu {med['acs --help'][1] / numpy_cpu:.2f}x"
    )
    del control_cpu
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
    sys.exit(main())
