"""Shared pieces of the sub-commands: argument parsing helpers, JSON, safe outputs."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from acs.errors import AcsInputError

if TYPE_CHECKING:
    from acs.model.truncated_model import Truncation


def add_truncation_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--truncate",
        action="append",
        default=[],
        metavar="[APP:]RULE",
        help="keep the lowest modes by RULE = modes=N | freq_hz=F | mass=X (effective-mass "
        "fraction); prefix APP: for one appendage; repeatable",
    )


def parse_truncation(items: list[str]) -> Truncation | None:
    if not items:
        return None
    from acs.model.truncated_model import Truncation  # casadi/control: only when a command runs
    from acs.model.truncation import TruncationRule

    default = None
    per: dict[str, TruncationRule] = {}
    for item in items:
        app, sep, rule = item.partition(":")
        if sep:
            per[app] = TruncationRule.parse(rule)
        else:
            default = TruncationRule.parse(item)
    return Truncation(default=default, per_appendage=per or None)


def parse_hinge_angles(items: list[str]) -> dict[str, float]:
    """``NAME=DEG`` items -> radians by name."""
    out = {}
    for item in items:
        name, sep, val = item.partition("=")
        try:
            out[name] = float(np.deg2rad(float(val)))
        except ValueError:
            sep = ""
        if not sep or not name or not np.isfinite(out.get(name, np.nan)):
            raise AcsInputError(f"--hinge-angle must be NAME=DEG, got {item!r}")
    return out


def output_path(
    path: str, *, force: bool, suffixes: tuple[str, ...], inputs: tuple = (), option: str = "--out"
) -> Path:
    """Check an output file before any computation (:func:`acs.io.atomic.check_output_file`)."""
    from acs.io.atomic import check_output_file

    return check_output_file(path, force=force, suffixes=suffixes, inputs=inputs, option=option)


def output_folder(path: Path, *, force: bool, names: tuple[str, ...], inputs: tuple = ()) -> Path:
    """Check an output folder before any computation (:func:`acs.io.atomic.check_output_folder`)."""
    from acs.io.atomic import check_output_folder

    return check_output_folder(path, force=force, names=names, inputs=inputs)


def print_json(obj: object) -> None:
    json.dump(obj, sys.stdout, indent=2, default=_default)
    sys.stdout.write("\n")


def _default(o: object) -> object:
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(type(o).__name__)


class ProgressBar:
    """A one-line progress bar on stderr, shown once a run has taken ``after`` seconds."""

    def __init__(self, label: str, *, mode: str, after: float = 1.0) -> None:
        self.label = label
        self.enabled = mode == "always" or (mode == "auto" and sys.stderr.isatty())
        self.after = 0.0 if mode == "always" else after
        self.t0 = time.perf_counter()
        self.last = -1.0
        self.shown = False

    def __call__(self, fraction: float) -> None:
        if not self.enabled:
            return
        elapsed = time.perf_counter() - self.t0
        if fraction < 1.0 and (elapsed < self.after or elapsed - self.last < 0.2):
            return
        self.last = elapsed
        width = 30
        done = int(round(width * fraction))
        eta = elapsed * (1.0 - fraction) / fraction if fraction > 0 else 0.0
        sys.stderr.write(
            f"\r{self.label} [{'#' * done}{'.' * (width - done)}] "
            f"{100 * fraction:5.1f}%  {elapsed:6.1f} s  eta {eta:6.1f} s"
        )
        if fraction >= 1.0:
            sys.stderr.write("\n")
        sys.stderr.flush()
        self.shown = True


def add_progress_arg(parser: argparse.ArgumentParser) -> None:
    """The ``--progress {auto,always,never}`` option of the long-running commands."""
    parser.add_argument(
        "--progress",
        choices=("auto", "always", "never"),
        default="auto",
        help="progress bar on stderr (auto: on a terminal, runs > 1 s)",
    )
