"""Fenced code blocks of README.md and docs/*.md: extraction and the runners of the doc test.

Fence info strings (the word after the opening fence):

* ``python`` — executed, every block of a page in one namespace, in page order;
* ``sh`` — each ``acs ...`` line runs through :func:`acs.cli.main.main`, each
  ``python FILE.py ...`` line runs the script in-process; other lines (``pip``, ``venv``,
  ``pytest``) are skipped with the reason of :data:`SKIPPED_COMMANDS`;
* ``toml`` / ``json`` / ``yaml`` — parsed; a complete model, design or scenario file
  (with ``schema_version``) is loaded by its loader;
* ``text`` — illustrative (layouts, formats, messages): not run. ``text output`` right after
  a ``sh`` or ``python`` block is that block's printed output: its numbers are compared with
  what the block prints now (:func:`compare_numbers`);
* a language followed by ``illustrative`` (e.g. ``sh illustrative`` for a command on the
  user's own files) is parsed but not run.

A block without an info string is an error: the page must say what it is.
"""

from __future__ import annotations

import contextlib
import io
import math
import re
import runpy
import shlex
import sys
from dataclasses import dataclass
from glob import glob
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
PAGES = (REPO / "README.md", *sorted((REPO / "docs").glob("*.md")))

#: First word of a shell line that is not run, and why.
SKIPPED_COMMANDS = {
    "python3": "environment set-up (venv/pip), done by the test environment itself",
    "pip": "environment set-up, done by the test environment itself",
    ".venv/bin/pip": "environment set-up, done by the test environment itself",
    ".venv/bin/python": "runs pytest: the test suite itself",
    "pytest": "runs pytest: the test suite itself (designs/ items equal acs check's)",
    "dask": "starts a Dask scheduler or worker: a long-running service, not a step",
}

_FENCE = re.compile(r"^(\s*)```(.*)$")


@dataclass(frozen=True, kw_only=True)
class Block:
    """One fenced block: page, 1-based line of its opening fence, info words, body."""

    page: Path
    line: int
    info: tuple[str, ...]
    text: str

    @property
    def lang(self) -> str:
        return self.info[0] if self.info else ""

    @property
    def runnable(self) -> bool:
        return self.lang in ("python", "sh") and "illustrative" not in self.info

    @property
    def is_output(self) -> bool:
        return self.info[:2] == ("text", "output")

    def where(self) -> str:
        return f"{self.page.relative_to(REPO)}:{self.line}"


def blocks(page: Path) -> list[Block]:
    """Every fenced block of a markdown page, in order."""
    lines = page.read_text(encoding="utf-8").splitlines()
    found: list[Block] = []
    i = 0
    while i < len(lines):
        m = _FENCE.match(lines[i])
        if m:
            indent = len(m.group(1))
            j = i + 1
            while j < len(lines) and not re.match(r"^\s*```\s*$", lines[j]):
                j += 1
            body = "\n".join(line[indent:] for line in lines[i + 1 : j])
            found.append(Block(page=page, line=i + 1, info=tuple(m.group(2).split()), text=body))
            i = j
        i += 1
    return found


# ----------------------------------------------------------------------------- running


def run_python(block: Block, namespace: dict) -> str:
    """Execute a python block in ``namespace``; its stdout."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(block.text, block.where(), "exec"), namespace)  # noqa: S102 - our docs
    return out.getvalue()


def shell_commands(block: Block) -> list[list[str]]:
    """The commands of a sh block: comments dropped, ``&&`` chains split, globs expanded
    (against the current directory)."""
    commands: list[list[str]] = []
    for raw in block.text.replace("\\\n", " ").splitlines():
        words = shlex.split(raw, comments=True)
        while words:
            cut = words.index("&&") if "&&" in words else len(words)
            cmd, words = words[:cut], words[cut + 1 :]
            expanded: list[str] = []
            for w in cmd:
                expanded.extend((sorted(glob(w)) or [w]) if any(c in w for c in "*?[") else [w])
            if expanded:
                commands.append(expanded)
    return commands


def run_command(cmd: list[str]) -> tuple[int | None, str]:
    """Run one shell command in-process: ``(exit code, stdout)``; ``(None, reason)`` for a
    command that is not run."""
    head = cmd[0]
    if head in ("acs", ".venv/bin/acs"):
        from acs.cli.main import main

        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            code = main(cmd[1:])
        return code, out.getvalue()
    if head in ("python", "python3") and len(cmd) > 1 and cmd[1].endswith(".py"):
        out = io.StringIO()
        argv = sys.argv
        sys.argv = cmd[1:]
        try:
            with contextlib.redirect_stdout(out):
                runpy.run_path(cmd[1], run_name="__main__")
            code = 0
        except SystemExit as exc:
            code = int(exc.code or 0)
        finally:
            sys.argv = argv
        return code, out.getvalue()
    if head in SKIPPED_COMMANDS:
        return None, SKIPPED_COMMANDS[head]
    raise AssertionError(f"unknown command {' '.join(cmd)!r}: add it to SKIPPED_COMMANDS")


# ----------------------------------------------------------------------------- comparing

#: Printed values that change from run to run: wall times and paths.
_VOLATILE = (
    re.compile(r"\d+(\.\d+)?\s*m?s\)"),  # "(0.72 s)", "(238.0 s)", "ad; 336 ms)"
    re.compile(r"\d+(\.\d+)?x real time"),
    re.compile(r"\S*/\S*\.(toml|csv|npz|json|mat|xml|html|pdf|png)\b"),  # file paths
)
_NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?|[-+]?inf\b")


def numbers(text: str) -> list[float]:
    """The numbers of a transcript, volatile values removed."""
    for pattern in _VOLATILE:
        text = pattern.sub(" ", text)
    return [float(x) for x in _NUMBER.findall(text)]


def _close(a: float, b: float) -> bool:
    # Transcripts print 4 significant figures: a last-digit change (other BLAS, other
    # machine) is rel 1e-3; values below 1e-9 are round-off residuals (Riccati residuals
    # and the like) and only have to stay below it.
    if math.isinf(a) or math.isinf(b):
        return a == b
    return math.isclose(a, b, rel_tol=2e-3, abs_tol=1e-9)


def compare_numbers(expected_text: str, actual_text: str, *, where: str) -> None:
    """Every number of the documented output in what the block printed now, in order.

    Without ``...`` in the documented output the counts must be equal too; with it the
    documented numbers must be a subsequence of the printed ones (the page elides lines).
    """
    want, got = numbers(expected_text), numbers(actual_text)
    if "..." not in expected_text and len(want) != len(got):
        raise AssertionError(
            f"{where}: the documented output has {len(want)} numbers, the block printed "
            f"{len(got)} now:\n{actual_text}"
        )
    k = 0
    for n, w in enumerate(want):
        while k < len(got) and not _close(w, got[k]):
            k += 1
        if k == len(got):
            raise AssertionError(
                f"{where}: documented number #{n + 1} ({w!r}) not printed any more; the "
                f"block printed now:\n{actual_text}"
            )
        k += 1
