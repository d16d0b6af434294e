"""The campaign engine: identical rows in-process and on a 2-worker LocalCluster (a worker
killed mid-run), errors recorded, resume after an interrupted store."""

from __future__ import annotations

import functools
import json

import cloudpickle
import numpy as np
import pytest

from acs.campaign.engine import Task, run_samples
from acs.errors import AcsInputError
from acs.io.campaign_results import ResultStore, read_rows
from tests.campaign import synthetic

cloudpickle.register_pickle_by_value(synthetic)

N = 200  # on 2 workers: 4 samples per task (batch_size), so batching is exercised


def _samples():
    rng = np.random.default_rng(5)
    return [(k, tuple(map(float, rng.uniform(0, 1, 2)))) for k in range(N)]


def _strip(rows):
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]


def _run(task, **kw):
    rows = []
    run_samples(task, _samples(), on_row=rows.append, **kw)
    return sorted(rows, key=lambda r: r["sample"])


def test_in_process_and_local_cluster_rows_are_identical(tmp_path):
    task = Task(make=functools.partial(synthetic.make, 0.9), names=("a", "b"))
    here = _run(task)
    marker = tmp_path / "killed"
    killer = Task(make=functools.partial(synthetic.make, 0.9, str(marker)), names=("a", "b"))
    # a real dask.distributed.LocalCluster: 2 worker processes, closed by run_samples
    from acs.campaign.engine import batch_size

    assert batch_size(N, 2) > 1
    there = _run(killer, workers=2)
    assert marker.exists(), "no worker was killed: the test did not exercise a worker loss"
    assert len(there) == N and [r["sample"] for r in there] == list(range(N))
    # bit-identical rows (wall time aside), whatever the worker and completion order
    assert json.dumps(_strip(here)) == json.dumps(_strip(there))
    errors = [r for r in here if r["status"] == "error"]
    assert errors and all("ValueError: a = " in r["error"] and not r["values"] for r in errors)
    assert all(r["parameters"]["a"] > 0.9 for r in errors)


def test_resume_after_a_cut_line(tmp_path):
    task = Task(make=synthetic.make, names=("a", "b"))
    header = {"campaign": "t", "samples": N}
    ref = _run(task)
    store = ResultStore(tmp_path, header, resume=False)
    for row in ref[: N // 2]:
        store.append(row)
    store.close()
    with open(tmp_path / "samples.jsonl", "a") as fh:
        fh.write('{"sample": 99, "param')  # killed mid-line
    with pytest.raises(AcsInputError, match="--resume"):
        ResultStore(tmp_path, header, resume=False)
    with pytest.raises(AcsInputError, match="another campaign"):
        ResultStore(tmp_path, {"campaign": "other", "samples": N}, resume=True)
    store = ResultStore(tmp_path, header, resume=True)
    assert sorted(store.rows) == list(range(N // 2))
    todo = [(k, v) for k, v in _samples() if k not in store.rows]
    run_samples(task, todo, on_row=store.append)
    store.close()
    assert json.dumps(_strip(read_rows(tmp_path))) == json.dumps(_strip(ref))


def _worker_settings() -> dict:
    import os

    import dask.config

    return {
        "env": {k: os.environ.get(k) for k in ("MALLOC_TRIM_THRESHOLD_", "OPENBLAS_NUM_THREADS")},
        "profile": dask.config.get("distributed.worker.profile.enabled"),
    }


def test_local_workers_run_as_this_process(monkeypatch):
    """A local worker allocates and uses BLAS as the calling process (Dask's nanny would set
    ``MALLOC_TRIM_THRESHOLD_=65536`` and one BLAS thread) and runs without Dask's
    statistical profiler: both measured to slow a sample (15 % and 1.4x)."""
    from acs.campaign.engine import Engine

    monkeypatch.delenv("MALLOC_TRIM_THRESHOLD_", raising=False)
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "1")
    with Engine(workers=1) as engine:
        got = engine.client().run(_worker_settings)
    (settings,) = got.values()
    assert settings == {
        "env": {"MALLOC_TRIM_THRESHOLD_": None, "OPENBLAS_NUM_THREADS": "1"},
        "profile": False,
    }


@pytest.mark.parametrize(
    ("n", "threads", "size"),
    [(40, 2, 1), (200, 2, 4), (160, 2, 4), (100, 2, 3), (5, 8, 1), (10**6, 1, 4)],
)
def test_batch_size_rule(n, threads, size):
    """Up to 4 samples per task and at least 16 tasks per worker thread (the rule's text)."""
    from acs.campaign.engine import batch_size

    got = batch_size(n, threads)
    assert got == size
    assert 1 <= got <= 4 and (got == 1 or n // got >= 16 * threads)
