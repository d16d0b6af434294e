"""Acceptance (slow): the bundled campaign's result table is bit-identical in-process after
being killed half-way and resumed, and on a 2-worker LocalCluster that loses a worker
mid-run (margin requirements, fast path); the worst-case search on the seed design is no
better than 1000 Monte Carlo samples it does not see.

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


def _cmd(campaign: Path, out: Path, *extra: str) -> list[str]:
    return [
        sys.executable, "-m", "acs.cli.main", "campaign", str(campaign), "--out", str(out),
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
    # the bundled campaign's 200 samples, margin requirements only (the CI-sized version;
    # the flexible assessment is the same code path on every sample, 3x the cost)
    camp = _derived(tmp_path, "margins.toml", requirements='["rigid-gm", "rigid-pm", "modulus"]')
    a, b = tmp_path / "in_process", tmp_path / "two_workers"
    # 1. in-process, killed (SIGKILL, no clean-up) half-way, then resumed
    p = subprocess.Popen(_cmd(camp, a), cwd=ROOT, env=env, start_new_session=True)
    _wait_rows(p, a, 100)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    done = _lines(a)
    assert 100 <= done < 200
    r = subprocess.run(_cmd(camp, a, "--resume"), cwd=ROOT, env=env, capture_output=True, text=True)
    assert r.returncode in (0, 1), r.stderr
    # 2. a 2-worker LocalCluster; one worker process killed mid-run (Dask reschedules)
    p = subprocess.Popen(_cmd(camp, b, "--workers", "2"), cwd=ROOT, env=env, start_new_session=True)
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


def _derived(tmp_path: Path, name: str, **edits: str) -> Path:
    """The bundled campaign with top-level keys replaced (``key=value`` TOML text) and the
    design path made absolute, written to ``tmp_path/name``."""
    lines = BUNDLED.read_text().splitlines()
    first_table = next(i for i, x in enumerate(lines) if x.startswith("["))
    out, done = [], set()
    for i, line in enumerate(lines):
        key = line.split("=", 1)[0].strip()
        if i < first_table and key in edits and not line.startswith((" ", "#")):
            out.append(f"{key} = {edits[key]}")
            done.add(key)
        else:
            out.append(line)
    head = [f"{k} = {v}" for k, v in edits.items() if k not in done]
    text = "\n".join(out).replace(
        'design = "../seed_pd_notch.toml"', f'design = "{BUNDLED.parent.parent}/seed_pd_notch.toml"'
    )
    text = text.replace("schema_version = 1", "\n".join(["schema_version = 1", *head]), 1)
    p = tmp_path / name
    p.write_text(text + "\n")
    return p


@pytest.mark.slow
def test_worst_case_on_the_seed_design_is_no_better_than_1000_monte_carlo_samples(tmp_path):
    """The issue's acceptance: on the seed design the worst rigid-body gain margin found by
    the worst-case search is <= the minimum over 1000 Monte Carlo samples. The search does
    not see those samples: it runs on the bundled campaign (200 Latin-hypercube samples,
    another seed) — the 64 corners of the box (the hinge angle is periodic), the global
    phase (differential evolution, seeded with the worst corners and samples), then Powell
    from the worst corner, the 3 worst of its samples, the corner their rank correlations
    point at and the global phase's best — so a search no better than random sampling
    fails. (Without the global phase it found 6.48 dB against 5.23 dB for the Monte Carlo
    minimum, a single sample at an interior hinge angle near 90 deg with the lowest
    frequencies and damping: corners and local searches from 200 samples miss it.)
    Margin-only (rigid-gm), on the fast path; the worst point must re-evaluate on its own
    to the reported value, bit for bit."""
    from acs.cli.campaign import load_evaluator

    env = dict(os.environ, PYTHONPATH=str(ROOT))
    t0 = time.perf_counter()
    mc = _derived(
        tmp_path, "mc.toml", sampler='"monte_carlo"', samples="1000", seed="1",
        requirements='["rigid-gm"]',
    )  # fmt: skip
    out_mc = tmp_path / "mc"
    cmd = [sys.executable, "-m", "acs.cli.main", "campaign", str(mc), "--out", str(out_mc),
           "--no-worst-case", "--no-progress", "--workers", "2"]  # fmt: skip
    r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    assert r.returncode in (0, 1), r.stderr
    rows = [json.loads(x) for x in (out_mc / "samples.jsonl").read_text().splitlines()]
    assert len(rows) == 1000 and all(x["status"] == "ok" for x in rows)
    mc_min = min(x["values"]["rigid-gm"] for x in rows)
    t1 = time.perf_counter()
    # the bundled campaign itself (200 Latin-hypercube samples, its own seed), rigid-gm only
    search = _derived(tmp_path, "search.toml", requirements='["rigid-gm"]')
    text = search.read_text().replace(
        'requirements = ["rigid-gm", "rigid-pm"]', 'requirements = ["rigid-gm"]'
    )
    search.write_text(text.replace("max_evaluations = 40", "max_evaluations = 60"))
    out_s = tmp_path / "search"
    cmd = [sys.executable, "-m", "acs.cli.main", "campaign", str(search), "--out", str(out_s),
           "--no-progress", "--workers", "2"]  # fmt: skip
    r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    assert r.returncode in (0, 1), r.stderr
    (w,) = json.loads((out_s / "worst_case.json").read_text())["worst"]
    t2 = time.perf_counter()
    print(
        f"worst rigid-gm {w['value']!r} dB ({w['origin']}, {w['evaluations']} evaluations, "
        f"{t2 - t1:.0f} s) vs the minimum of 1000 Monte Carlo samples {mc_min!r} dB "
        f"({t1 - t0:.0f} s)"
    )
    assert w["value"] <= mc_min
    _, ev = load_evaluator(str(search.resolve()))
    assert ev.evaluate(w["parameters"])["rigid-gm"] == w["value"]
