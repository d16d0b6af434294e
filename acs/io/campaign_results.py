"""The results of a campaign on disk: JSON lines, one row per sample, appended as the
samples complete.

Layout of ``--out DIR``:

``campaign.json``
    What the rows belong to: campaign name, sampler, seed, sample count, parameter names,
    the SHA-256 of the campaign, design and model files. A resume checks it and refuses
    rows of another campaign.
``samples.jsonl``
    One JSON object per line and per sample, in completion order: ``sample`` (index),
    ``parameters`` (name -> value, SI), ``values`` (requirement id -> value, ``id.passed``
    -> verdict, ``stable``), ``status`` (``ok``/``error``), ``error``, ``wall_s``. Each line
    is flushed and synced when written; a line cut by a kill is dropped on resume.
``table.csv``
    The same rows sorted by sample index, written (atomically) when the campaign ends.
``summary.json``
    The statistics (:mod:`acs.campaign.summary`).

JSON lines rather than Parquet: no extra dependency, append-only and crash-tolerant line
by line, and Python's float ``repr`` round-trips every double exactly, so tables from
different runs compare bit for bit.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from acs.errors import AcsInputError

HEADER = "campaign.json"
ROWS = "samples.jsonl"
TABLE = "table.csv"


def file_hash(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


class ResultStore:
    """Append-only store of the rows of one campaign in the folder ``out``.

    Writes ``campaign.json`` (the header) and appends to ``samples.jsonl``, one line per
    row, flushed and synced as written; the layout is in the module docstring.

    Parameters
    ----------
    out
        The results folder (created if absent).
    header
        What the rows belong to (campaign name, sampler, seed, hashes...). On resume every
        key must equal the stored header's, except ``samples`` when ``header["extendable"]``.
    resume
        Continue the rows already in ``out``: the complete lines are loaded into
        :attr:`rows` and a line cut by a kill is truncated away.

    Raises
    ------
    AcsInputError
        ``out`` already holds results and ``resume`` is false, or they belong to another
        campaign.
    """

    def __init__(self, out: Path, header: dict[str, Any], *, resume: bool) -> None:
        self.out = Path(out)
        self.path = self.out / ROWS
        self.rows: dict[int, dict[str, Any]] = {}
        hp = self.out / HEADER
        if self.path.exists() or hp.exists():
            if not resume:
                raise AcsInputError(
                    f"{self.out} already holds campaign results; use --resume to continue "
                    "them or --out for a new folder"
                )
            old = json.loads(hp.read_text(encoding="utf-8")) if hp.exists() else {}
            # more samples extend a Monte Carlo or Sobol design (the old rows stay valid);
            # any other change means other rows
            free = ("samples",) if header.get("extendable") else ()
            diff = [k for k in header if k not in free and old.get(k) != header[k]]
            if diff:
                raise AcsInputError(
                    f"{hp}: the results belong to another campaign (differs in "
                    f"{', '.join(diff)}); use a new --out"
                )
            self._load()
        self.out.mkdir(parents=True, exist_ok=True)
        _atomic_write(hp, json.dumps(header, indent=2) + "\n")
        self._fh = open(self.path, "a", encoding="utf-8")  # noqa: SIM115 - closed by close()

    def _load(self) -> None:
        if not self.path.exists():
            return
        data = self.path.read_bytes()
        good = 0
        for line in data.splitlines(keepends=True):
            if not line.endswith(b"\n"):
                break  # cut by a kill mid-write
            try:
                row = json.loads(line)
            except ValueError:
                break
            self.rows[int(row["sample"])] = row
            good += len(line)
        if good != len(data):
            with open(self.path, "r+b") as fh:
                fh.truncate(good)

    def append(self, row: dict[str, Any]) -> None:
        self._fh.write(json.dumps(row, allow_nan=False) + "\n")
        self._fh.flush()
        os.fsync(self._fh.fileno())
        self.rows[int(row["sample"])] = row

    def close(self) -> None:
        self._fh.close()

    def sorted_rows(self) -> list[dict[str, Any]]:
        return [self.rows[k] for k in sorted(self.rows)]


def read_rows(out: Path) -> list[dict[str, Any]]:
    """The complete rows of a results folder, sorted by sample index."""
    rows: dict[int, dict[str, Any]] = {}
    for line in (Path(out) / ROWS).read_bytes().splitlines(keepends=True):
        if line.endswith(b"\n"):
            row = json.loads(line)
            rows[int(row["sample"])] = row
    return [rows[k] for k in sorted(rows)]


def write_table(
    out: Path, rows: Sequence[dict[str, Any]], names: Sequence[str], quantities: Iterable[str]
) -> Path:
    """``table.csv``: sample, parameters, every value, status, error, wall time."""
    qs = list(quantities)
    path = Path(out) / TABLE
    tmp = path.with_suffix(".csv.tmp")
    with open(tmp, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["sample", *names, *qs, "status", "error", "wall_s"])
        for r in rows:
            w.writerow(
                [r["sample"]]
                + [repr(r["parameters"][n]) for n in names]
                + ["" if r["values"].get(q) is None else repr(r["values"][q]) for q in qs]
                + [r["status"], r["error"], f"{r['wall_s']:.3f}"]
            )
    os.replace(tmp, path)
    return path


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def write_json(path: Path, obj: Any) -> None:
    _atomic_write(Path(path), json.dumps(obj, indent=2, allow_nan=False) + "\n")


__all__ = ["ResultStore", "file_hash", "read_rows", "write_json", "write_table"]
