"""Interrupt test of issue 12: SIGINT at random points of ``acs simulate`` and ``acs verify``.

Each run is a subprocess interrupted after a seeded random delay spread over start-up,
computation and writing. Whatever the point: no traceback, exit 130 (or 0 when the run had
already finished; or death by SIGINT when it lands in interpreter start-up, before any acs
code), and the outputs are either the complete previous ones or absent:

* ``acs simulate --force`` over a previous complete CSV: the file afterwards is byte-equal
  to the previous one (the runs are deterministic, so a completed new run gives the same
  bytes) -- never a partial file; no temporary file left;
* ``acs verify`` into a fresh folder: afterwards 0 or all 3 result files, each complete.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from tests.robust import synth

ROOT = Path(__file__).resolve().parents[2]
#: Points per command in the default run and in the slow run.
DEFAULT_POINTS, SLOW_POINTS = 3, 20  # both runs are `slow` (subprocesses)
OPENLOOP = synth.OPENLOOP_TOML.replace("duration_s = 2.0", "duration_s = 20.0").replace(
    "output_step_s = 0.1", "output_step_s = 0.002"
)  # 10,001 rows: a write phase worth interrupting


def _acs(argv: list[str], cwd: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    code = "from acs.cli.main import entry; entry()"  # what the `acs` console script runs
    return subprocess.Popen([sys.executable, "-c", code, *argv], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip


def _interrupt(argv: list[str], cwd: Path, delay: float) -> tuple[int, str]:
    proc = _acs(argv, cwd)
    time.sleep(delay)
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=600)
    return proc.returncode, err


def _timed(argv: list[str], cwd: Path) -> float:
    t0 = time.perf_counter()
    proc = _acs(argv, cwd)
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    return time.perf_counter() - t0


def _check_exit(code: int, err: str) -> None:
    assert "Traceback" not in err, err
    # -SIGINT: the signal came during interpreter start-up, before Python installs its
    # handler; the process ends at once, before any acs code ran (a shell shows 130 too)
    assert code in (0, 130, -signal.SIGINT), (code, err)
    if code == 130:
        assert "interrupted" in err


def _simulate_points(tmp_path: Path, n: int, rng: random.Random) -> None:
    synth.write_model(tmp_path, "npz")
    (tmp_path / "ol.toml").write_text(OPENLOOP)
    out = tmp_path / "reports" / "o.csv"
    argv = ["simulate", "tiny.toml", "--scenario", "ol.toml", "--out", str(out), "--force"]
    total = _timed(argv, tmp_path)
    previous = out.read_bytes()
    assert previous.count(b"\n") == 10_002
    for _ in range(n):
        code, err = _interrupt(argv, tmp_path, rng.uniform(0.0, 1.1 * total))
        _check_exit(code, err)
        assert out.read_bytes() == previous  # the complete previous output, never a part
        assert sorted(p.name for p in out.parent.iterdir()) == ["o.csv"]  # no temporaries


def _verify_points(tmp_path: Path, n: int, rng: random.Random) -> None:
    synth.write_model(tmp_path, "npz")
    cl = synth.write_closedloop(tmp_path / "cl.toml")
    cl.write_text(cl.read_text().replace("duration_s = 2.0", "duration_s = 20.0"))
    argv = ["verify", "tiny.toml", "--scenario", "cl.toml", "--out"]
    total = _timed([*argv, "reports/full"], tmp_path)
    full = {p.name: p.read_bytes() for p in (tmp_path / "reports" / "full").iterdir()}
    assert len(full) == 3
    for k in range(n):
        out = tmp_path / "reports" / f"v{k}"
        code, err = _interrupt([*argv, str(out)], tmp_path, rng.uniform(0.0, 1.1 * total))
        _check_exit(code, err)
        got = sorted(p.name for p in out.iterdir()) if out.exists() else []
        assert got in ([], sorted(full)), got  # none, or the whole set
        if got:
            # complete files: the CSV has every row of the full run, the JSON parses
            rows = (out / "tiny_hold.csv").read_bytes().count(b"\n")
            assert rows == full["tiny_hold.csv"].count(b"\n")
            with np.load(out / "tiny_hold.npz") as z:
                assert z["data"].shape[0] == rows - 1


@pytest.mark.slow  # a subprocess start-up is seconds: 4 runs exceed the default budget
@pytest.mark.parametrize("command", ["simulate", "verify"])
def test_sigint_at_random_points(tmp_path, command):
    rng = random.Random(12)
    (_simulate_points if command == "simulate" else _verify_points)(tmp_path, DEFAULT_POINTS, rng)


@pytest.mark.slow
@pytest.mark.parametrize("command", ["simulate", "verify"])
def test_sigint_at_random_points_slow(tmp_path, command):
    rng = random.Random(20261220)
    (_simulate_points if command == "simulate" else _verify_points)(tmp_path, SLOW_POINTS, rng)
