"""Run the samples of a campaign in-process or on a Dask cluster.

Every sample is a pure function of its index: its parameter values come from the campaign
design (:meth:`acs.campaign.spec.CampaignSpec.values`, per-sample seeds from
``SeedSequence.spawn`` for Monte Carlo) and its evaluation depends on nothing else, so the
rows are the same for any number of workers and any completion order. A sample that raises
is returned as a row with ``status = "error"`` and the exception's text; it does not stop
the campaign. Rows are handed to ``on_row`` as they complete (the store appends them to the
results file, :mod:`acs.io.campaign_results`), which is what makes an interrupted campaign
resumable. On a cluster the samples go out a few per task (:func:`batch_size`), and their
rows arrive together.

Dask is imported only when a cluster is used: ``workers=N`` starts a
:class:`distributed.LocalCluster` of ``N`` single-threaded worker processes (closed at the
end), ``scheduler=ADDRESS`` connects to a running scheduler (``dask scheduler``; its workers
must run the same acs version). The evaluator (the designed controller, the nominal model)
is built once in the calling process and sent to every worker (``Client.scatter``,
broadcast): no worker reads a file or redesigns, and a worker that replaces a lost one
fetches it from the others.
"""

from __future__ import annotations

import asyncio
import math
import os
import time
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
    #: call ``evaluate(values, sample=k)`` (an evaluator whose flights draw per-sample noise)
    pass_sample: bool = False

    def __call__(
        self, k: int, row_values: tuple[float, ...], evaluator: Evaluates | None = None
    ) -> Row:
        """The row of sample ``k``; ``evaluator`` (the one sent to every worker) or, when
        None, ``make()``'s. ``wall_s`` times the evaluation alone."""
        params = dict(zip(self.names, (float(v) for v in row_values), strict=True))
        t0 = time.perf_counter()
        try:
            ev = self.make() if evaluator is None else evaluator
            t0 = time.perf_counter()
            values = dict(
                ev.evaluate(params, sample=k) if self.pass_sample else ev.evaluate(params)  # type: ignore[call-arg]
            )
            status, error = "ok", ""
        except Exception as exc:  # noqa: BLE001 - a raising sample is data, not a crash
            values, status = {}, "error"
            where = _where(exc)
            error = f"{type(exc).__name__}: {exc}{where}"
        return {
            "sample": int(k),
            "parameters": params,
            "values": values,
            "status": status,
            "error": error,
            "wall_s": time.perf_counter() - t0,
        }


def _where(exc: BaseException) -> str:
    """`` (module:line)`` of the innermost frame of ``exc`` (by module name, which is the
    same in every process; a file name is not for code a worker received by value)."""
    tb = exc.__traceback__
    if tb is None:
        return ""
    while tb.tb_next is not None:
        tb = tb.tb_next
    module = tb.tb_frame.f_globals.get("__name__", "?")
    return f" ({module}:{tb.tb_lineno})"


#: How often a batch is sent before the cluster's failure is the campaign's.
MAX_TRIES = 4

#: Imported by every local worker as it starts (while the calling process designs the
#: controller), so that receiving the evaluator does not import the numerical stack then.
PRELOAD = ("acs.campaign.evaluate",)


class Engine:
    """Where samples run: in-process (``workers`` and ``scheduler`` None), on a local
    cluster of ``workers`` processes, or on the running cluster at ``scheduler``.

    :meth:`start` starts the local cluster (or connects) in a background thread, so that
    the workers spawn and import while the caller reads the files and designs; every
    :meth:`run` then shares that cluster, and the evaluator is sent to the workers once
    (not rebuilt per worker). Use as a context manager (:meth:`close` shuts a local
    cluster).
    """

    def __init__(self, *, workers: int | None = None, scheduler: str | None = None) -> None:
        self.workers, self.scheduler = workers, scheduler
        self._pool: Any = None
        self._client: Any = None
        self._cluster: Any = None
        self._shared: dict[int, Any] = {}
        self._batches = 0  # numbers every run's keys: an earlier run's may not be forgotten yet

    @property
    def local(self) -> bool:
        return self.workers is None and self.scheduler is None

    def start(self) -> Engine:
        if not self.local and self._pool is None:
            from concurrent.futures import ThreadPoolExecutor

            self._pool = ThreadPoolExecutor(max_workers=1)
            self._pool_future = self._pool.submit(self._connect)
        return self

    def _connect(self) -> Any:
        from distributed import Client, LocalCluster

        if self.scheduler is not None:
            try:
                return None, Client(self.scheduler, timeout=30)
            except (OSError, ValueError, TypeError) as exc:
                raise AcsInputError(
                    f"--scheduler {self.scheduler!r}: cannot connect ({exc})"
                ) from None
        import dask.config

        cfg = {
            "distributed.nanny.pre-spawn-environ": _worker_environ(),
            "distributed.worker.preload": list(PRELOAD),
            # the statistical profiler samples the task thread's stack every 10 ms under
            # the GIL: measured 1.4x the evaluation time per sample on 2 workers
            "distributed.worker.profile.enabled": False,
        }
        with dask.config.set(cfg):
            cluster = LocalCluster(
                n_workers=int(self.workers or 1),
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
            )
        return cluster, Client(cluster)

    def client(self) -> Any:
        """The Dask client (waits for :meth:`start`)."""
        if self._client is None:
            self.start()
            self._cluster, self._client = self._pool_future.result()
        return self._client

    def run(
        self,
        task: Task,
        samples: Iterable[tuple[int, tuple[float, ...]]],
        *,
        on_row: Callable[[Row], None],
    ) -> None:
        """Evaluate ``samples`` (``(index, parameter values)``) with ``task``, calling
        ``on_row`` in the calling process as each completes."""
        todo = list(samples)
        if self.local:
            for k, v in todo:
                on_row(task(k, v))
            return
        from distributed import as_completed

        client = self.client()
        ev = task.make()
        size = batch_size(len(todo), sum(client.nthreads().values()))
        self._batches += 1
        chunks = {todo[i][0]: todo[i : i + size] for i in range(0, len(todo), size)}
        tries = dict.fromkeys(chunks, 0)

        def submit(first: int, fresh: bool = False) -> Any:
            tries[first] += 1
            return client.submit(
                _batch, task, chunks[first], self._share(client, ev, fresh=fresh),
                key=f"acs-samples-{first}-{id(task)}-{self._batches}-{tries[first]}", pure=False,
            )  # fmt: skip

        futures = {submit(first): first for first in chunks}
        done = as_completed(list(futures))
        for fut in done:
            first = futures.pop(fut)
            try:
                rows = fut.result()
            except (Exception, asyncio.CancelledError):  # noqa: BLE001 - see below
                # a sample's own error is a row (Task); this is the cluster's: a batch lost
                # with its worker, or the evaluator's copies gone with it. Sent again, with
                # the evaluator sent again too; the rows do not depend on where they ran.
                if tries[first] >= MAX_TRIES:
                    raise
                new = submit(first, fresh=True)
                futures[new] = first
                done.add(new)
                continue
            for row in rows:
                on_row(row)
            fut.release()

    def _share(self, client: Any, ev: Evaluates, *, fresh: bool = False) -> Any:
        """The evaluator's future on the cluster: built here, sent once to every worker (not
        rebuilt per worker: the design is seconds of work, and every worker then evaluates
        the same object); ``fresh`` sends it again."""
        if fresh or id(ev) not in self._shared:
            self._shared[id(ev)] = (ev, client.scatter(ev, broadcast=True, hash=False))
        return self._shared[id(ev)][1]

    def close(self) -> None:
        if self._pool is None:
            return
        try:
            if self._client is None:
                self._cluster, self._client = self._pool_future.result()
        except Exception:  # noqa: BLE001 - a failed start has nothing to close
            self._cluster = self._client = None
        self._pool.shutdown()
        self._pool = None
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        self._client = self._cluster = None
        self._shared.clear()

    def __enter__(self) -> Engine:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()


def _batch(
    task: Task, todo: list[tuple[int, tuple[float, ...]]], evaluator: Evaluates
) -> list[Row]:
    """The rows of a few samples, evaluated one after the other on a worker."""
    return [task(k, v, evaluator) for k, v in todo]


def batch_size(n_samples: int, n_threads: int) -> int:
    """Samples per cluster task: up to 4, and at least 16 tasks per worker thread. One
    task per sample costs the calling process (scheduler and client) a few ms of CPU per
    sample, taken from the workers on a small machine (measured: 0.77 CPU-s for 160
    samples, 0.39 CPU-s with 4 per task); with 16 tasks per thread the last one to finish
    keeps the others waiting for at most 1/16 of the run; a lost worker loses at most one
    task's samples (recomputed elsewhere, to the same rows)."""
    return max(1, min(4, n_samples // (16 * max(n_threads, 1))))


def run_points(engine: Engine, task: Task, points: Iterable[tuple[float, ...]]) -> list[Row]:
    """The rows of ``points`` (parameter values), in their order, through ``engine``
    (numbered from 0 in the order given)."""
    rows: dict[int, Row] = {}
    todo = [(k, tuple(map(float, x))) for k, x in enumerate(points)]
    engine.run(task, todo, on_row=lambda r: rows.__setitem__(r["sample"], r))
    return [rows[k] for k in range(len(todo))]


def run_samples(
    task: Task,
    samples: Iterable[tuple[int, tuple[float, ...]]],
    *,
    on_row: Callable[[Row], None],
    workers: int | None = None,
    scheduler: str | None = None,
) -> None:
    """:meth:`Engine.run` on an engine of its own (closed at the end)."""
    with Engine(workers=workers, scheduler=scheduler) as engine:
        engine.run(task, samples, on_row=on_row)


#: BLAS/OpenMP thread settings (OpenBLAS reads them when it loads) and glibc's trim
#: threshold, which Dask's nanny sets for its workers.
INHERITED_VARIABLES = (
    "OMP_NUM_THREADS",
    "MKL_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MALLOC_TRIM_THRESHOLD_",
)


def _worker_environ() -> dict[str, Any]:
    """The nanny's pre-spawn environment with this process's settings of
    :data:`INHERITED_VARIABLES` instead of Dask's: OpenBLAS loaded with another thread
    count sums in another order (results differ in the last bits, measured), so local
    workers load it as this process did, and their rows equal the in-process ones bit for
    bit; Dask's ``MALLOC_TRIM_THRESHOLD_=65536`` returns freed memory to the system at every
    large array and made a sample 15 % slower (measured in-process with and without it), so
    workers allocate as this process does."""
    import dask.config

    env = {
        k: v
        for k, v in dict(dask.config.get("distributed.nanny.pre-spawn-environ")).items()
        if k not in INHERITED_VARIABLES
    }
    env.update({k: os.environ[k] for k in INHERITED_VARIABLES if k in os.environ})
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


__all__ = ["Engine", "Progress", "Row", "Task", "batch_size", "run_points", "run_samples"]
