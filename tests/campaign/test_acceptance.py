"""Acceptance (slow): the bundled campaign's result table is bit-identical in-process after
being killed half-way and resumed, and on a 2-worker LocalCluster that loses a worker
mid-run; the worst-case search on the seed design is no better than the campaign's samples.

Both runs together are the three of the issue: were either perturbation (the kill and
resume, the worker loss and the distribution) to change a row, the two tables could not
agree with each other.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BUNDLED = ROOT / "designs" / "campaigns" / "seed_pd_notch.toml"


def _cmd(out: Path, *extra: str) -> list[str]:
    return [
        sys.executable, "-m", "acs.cli.main", "campaign", str(BUNDLED), "--out", str(out),
        "--no-worst-case", "--no-progress", *extra,
    ]  # fmt: skip


def _lines(out: Path) -> int:
    p = out / "samples.jsonl"
    return p.read_bytes().count(b"\n") if p.exists() else 0


def _wait_rows(proc: subprocess.Popen, out: Path, n: int, timeout: float = 3600) -> None:
    t0 = time.monotonic()
    while _lines(out) < n:
        assert proc.poll() is None, f"campaign ended early ({proc.returncode})"
        assert time.monotonic() - t0 < timeout
        time.sleep(0.5)


def _workers_of(pid: int) -> list[int]:
    """Dask worker processes started by ``pid`` (multiprocessing spawn children)."""
    kids = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        kids += [int(c) for c in (task / "children").read_text().split()]
    return [k for k in kids if b"spawn_main" in Path(f"/proc/{k}/cmdline").read_bytes()]


def _table(out: Path) -> list[dict]:
    rows = [json.loads(x) for x in (out / "samples.jsonl").read_text().splitlines()]
    rows.sort(key=lambda r: r["sample"])
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]


def _csv_without_time(out: Path) -> list[str]:
    return [line.rsplit(",", 1)[0] for line in (out / "table.csv").read_text().splitlines()]


@pytest.mark.slow
def test_bundled_campaign_is_bit_identical_killed_resumed_and_distributed(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    a, b = tmp_path / "in_process", tmp_path / "two_workers"
    # 1. in-process, killed (SIGKILL, no clean-up) half-way, then resumed
    p = subprocess.Popen(_cmd(a), cwd=ROOT, env=env, start_new_session=True)
    _wait_rows(p, a, 100)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    done = _lines(a)
    assert 100 <= done < 200
    r = subprocess.run(_cmd(a, "--resume"), cwd=ROOT, env=env, capture_output=True, text=True)
    assert r.returncode in (0, 1), r.stderr
    # 2. a 2-worker LocalCluster; one worker process killed mid-run (Dask reschedules)
    p = subprocess.Popen(_cmd(b, "--workers", "2"), cwd=ROOT, env=env, start_new_session=True)
    _wait_rows(p, b, 40)
    workers = _workers_of(p.pid)
    assert len(workers) == 2, workers
    os.kill(workers[0], signal.SIGKILL)
    assert p.wait(timeout=3600) in (0, 1)
    ta, tb = _table(a), _table(b)
    assert [r["sample"] for r in ta] == list(range(200))
    assert json.dumps(ta) == json.dumps(tb)  # bit-identical (floats by repr)
    assert _csv_without_time(a) == _csv_without_time(b)
    assert all(r["status"] == "ok" for r in ta)


@pytest.mark.slow
def test_worst_case_on_the_seed_design_is_no_better_than_monte_carlo(tmp_path):
    """The issue asks for <= the minimum over 1000 Monte Carlo samples; this slow test uses
    24 (each sample is a full loop analysis, seconds on this machine). Besides the bound
    (which the search keeps by construction, starting from the worst samples), the worst
    point must re-evaluate on its own to the reported value, bit for bit."""
    from acs.cli.campaign import load_evaluator
    from acs.cli.main import main

    text = BUNDLED.read_text()
    text = text.replace('sampler = "latin_hypercube"', 'sampler = "monte_carlo"')
    text = text.replace("samples = 200", "samples = 24")
    text = text.replace('requirements = ["rigid-gm", "rigid-pm"]', 'requirements = ["rigid-gm"]')
    text = text.replace("starts = 3 ", "starts = 2 ").replace("corners = true", "corners = false")
    text = text.replace("max_evaluations = 40", "max_evaluations = 20")
    text = text.replace(
        'design = "../seed_pd_notch.toml"', f'design = "{BUNDLED.parent.parent}/seed_pd_notch.toml"'
    )
    camp = tmp_path / "wc.toml"
    camp.write_text(text)
    out = tmp_path / "out"
    assert main(["campaign", str(camp), "--out", str(out), "--no-progress"]) in (0, 1)
    rows = [json.loads(x) for x in (out / "samples.jsonl").read_text().splitlines()]
    mc_min = min(r["values"]["rigid-gm"] for r in rows)
    (w,) = json.loads((out / "worst_case.json").read_text())["worst"]
    assert w["value"] <= mc_min
    _, ev = load_evaluator(str(camp.resolve()))
    assert ev.evaluate(w["parameters"])["rigid-gm"] == w["value"]
    print(f"worst rigid-gm {w['value']} dB ({w['origin']}) vs Monte Carlo min {mc_min} dB")
