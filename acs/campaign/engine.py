"""Run the samples of a campaign in-process or on a Dask cluster.

Every sample is a pure function of its index: its parameter values come from the campaign
design (:meth:`acs.campaign.spec.CampaignSpec.values`, per-sample seeds from
``SeedSequence.spawn`` for Monte Carlo) and its evaluation depends on nothing else, so the
rows are the same for any number of workers and any completion order. A sample that raises
is returned as a row with ``status = "error"`` and the exception's text; it does not stop
the campaign. Rows are handed to ``on_row`` as they complete (the store appends them to the
results file, :mod:`acs.io.campaign_results`), which is what makes an interrupted campaign
resumable.

Dask is imported only when a cluster is used: ``workers=N`` starts a
:class:`distributed.LocalCluster` of ``N`` single-threaded worker processes (closed at the
end), ``scheduler=ADDRESS`` connects to a running scheduler (``dask scheduler``; its workers
must see the same files at the same paths).
"""

from __future__ import annotations

import math
import os
import time
import traceback
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

from acs.errors import AcsInputError

#: One result row (JSON-ready): ``sample``, ``parameters``, ``values``, ``status``,
#: ``error``, ``wall_s``.
Row = dict[str, Any]


class Evaluates(Protocol):
    def evaluate(self, values: Mapping[str, float]) -> Mapping[str, Any]: ...


@dataclass(frozen=True, kw_only=True)
class Task:
    """A picklable sample task: ``make()`` returns the (per-process cached) evaluator."""

    make: Callable[[], Evaluates]
    names: tuple[str, ...]

    def __call__(self, k: int, row_values: tuple[float, ...]) -> Row:
        params = dict(zip(self.names, (float(v) for v in row_values), strict=True))
        t0 = time.perf_counter()
        try:
            values = dict(self.make().evaluate(params))
            status, error = "ok", ""
        except Exception as exc:  # noqa: BLE001 - a raising sample is data, not a crash
            values, status = {}, "error"
            tb = traceback.extract_tb(exc.__traceback__)
            where = f" ({tb[-1].filename.rsplit('/', 1)[-1]}:{tb[-1].lineno})" if tb else ""
            error = f"{type(exc).__name__}: {exc}{where}"
        return {
            "sample": int(k),
            "parameters": params,
            "values": values,
            "status": status,
            "error": error,
            "wall_s": time.perf_counter() - t0,
        }


def run_samples(
    task: Task,
    samples: Iterable[tuple[int, tuple[float, ...]]],
    *,
    on_row: Callable[[Row], None],
    workers: int | None = None,
    scheduler: str | None = None,
) -> None:
    """Evaluate ``samples`` with ``task`` and hand each row to ``on_row`` as it completes.

    In-process and in the order given when neither ``workers`` nor ``scheduler`` is given,
    else on Dask (imported only then), in completion order; ``on_row`` always runs in the
    calling process. A sample that raises is a row with ``status = "error"``.

    Parameters
    ----------
    task
        The sample task: ``task(index, values)`` returns the row.
    samples
        ``(index, parameter values)`` pairs.
    on_row
        Called with each completed row (e.g. the store's ``append``).
    workers
        Start a ``distributed.LocalCluster`` of this many single-threaded worker processes
        (closed at the end).
    scheduler
        Address of a running Dask scheduler to connect to instead.

    Raises
    ------
    AcsInputError
        The scheduler cannot be reached.
    """
    todo = list(samples)
    if workers is None and scheduler is None:
        for k, v in todo:
            on_row(task(k, v))
        return
    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler is None:
        import dask.config

        with dask.config.set({"distributed.nanny.pre-spawn-environ": _worker_environ()}):
            cluster = LocalCluster(
                n_workers=int(workers or 1),
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
            )
        client = Client(cluster)
    else:
        try:
            client = Client(scheduler, timeout=30)
        except (OSError, ValueError, TypeError) as exc:
            raise AcsInputError(f"--scheduler {scheduler!r}: cannot connect ({exc})") from None
    try:
        futures = [
            client.submit(task, k, v, key=f"acs-sample-{k}-{id(task)}", pure=False) for k, v in todo
        ]
        for fut in as_completed(futures):
            on_row(fut.result())
            fut.release()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


#: BLAS/OpenMP thread settings; OpenBLAS reads them when it loads.
THREAD_VARIABLES = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")


def _worker_environ() -> dict[str, Any]:
    """The nanny's pre-spawn environment with this process's BLAS thread settings instead
    of Dask's ``1``: OpenBLAS loaded with another thread count sums in another order
    (results differ in the last bits, measured), so local workers load it as this process
    did, and their rows equal the in-process ones bit for bit."""
    import dask.config

    env = {
        k: v
        for k, v in dict(dask.config.get("distributed.nanny.pre-spawn-environ")).items()
        if k not in THREAD_VARIABLES
    }
    env.update({k: os.environ[k] for k in THREAD_VARIABLES if k in os.environ})
    return env


class Progress:
    """``done/total, failures, ETA`` on one line (``write`` receives the text)."""

    def __init__(self, total: int, done: int, write: Callable[[str], None]) -> None:
        self.total, self.done, self.failed, self.write = total, done, 0, write
        self.start, self.new = time.perf_counter(), 0

    def __call__(self, row: Row) -> None:
        self.done += 1
        self.new += 1
        bad = row["status"] != "ok" or any(
            k.endswith(".passed") and v is False for k, v in row["values"].items()
        )
        self.failed += bad
        rate = self.new / max(time.perf_counter() - self.start, 1e-9)
        eta = (self.total - self.done) / rate if rate > 0 else math.inf
        self.write(f"\r{self.done}/{self.total} samples, {self.failed} failing, ETA {eta:6.0f} s")


__all__ = ["Progress", "Row", "Task", "run_samples"]
