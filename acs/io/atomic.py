"""Atomic outputs: a file, or a set of files, appears whole or not at all.

Every output is written to a temporary file in the folder of its final name (same file
system, so the rename is atomic), then renamed over it. A :class:`ResultSet` collects
several such files and renames them together when its ``with`` block ends without an
exception, with SIGINT deferred during the renames (a Ctrl-C then takes effect right after
the last one). On an exception, or a Ctrl-C before the renames, the temporary files are
removed and the previous outputs (if any) are left untouched.

:func:`check_output_location` checks, before any computation, that an output can be
created where it is asked for (the nearest existing folder is a writable folder: a probe
file is created and removed there).
"""

from __future__ import annotations

import contextlib
import os
import signal
import tempfile
import threading
from collections.abc import Iterator
from pathlib import Path

from acs.errors import AcsInputError

__all__ = [
    "ResultSet",
    "atomic_path",
    "check_output_file",
    "check_output_folder",
    "check_output_location",
    "in_project_reports",
]


class ResultSet:
    """Files that are renamed into place together (see the module docstring).

    Use as ``with ResultSet() as rs: write(rs.path(final1)); write(rs.path(final2))``;
    :meth:`path` returns the temporary path to write ``final`` to. Missing folders are
    created when the first file is asked for.
    """

    def __init__(self) -> None:
        self._pending: list[tuple[Path, Path]] = []
        self._made: list[Path] = []  # folders created here, removed again by discard()

    def path(self, final: Path | str) -> Path:
        """The temporary path for ``final`` (same folder, same suffix: numpy keeps it)."""
        final = Path(final)
        missing = []
        folder = final.parent.absolute()
        while not folder.exists():
            missing.append(folder)
            folder = folder.parent
        for d in reversed(missing):
            d.mkdir()
            self._made.append(d)
        fd, tmp = tempfile.mkstemp(
            prefix=f".{final.stem}.", suffix=f".part{final.suffix}", dir=final.parent
        )
        os.close(fd)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp's 0600 -> what open() would have given
        self._pending.append((Path(tmp), final))
        return Path(tmp)

    def __enter__(self) -> ResultSet:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:  # noqa: ANN001
        if exc_type is None:
            self.commit()
        else:
            self.discard()

    def discard(self) -> None:
        """Remove the temporary files (the finals are untouched)."""
        for tmp, _ in self._pending:
            with contextlib.suppress(OSError):
                tmp.unlink()
        self._pending.clear()
        for d in reversed(self._made):
            with contextlib.suppress(OSError):
                d.rmdir()  # only if still empty
        self._made.clear()

    def commit(self) -> list[Path]:
        """Rename every temporary file over its final name, SIGINT deferred meanwhile."""
        finals = [final for _, final in self._pending]
        with _sigint_deferred():
            try:
                for tmp, final in self._pending:
                    os.replace(tmp, final)
            except BaseException:
                self.discard()
                raise
            self._pending.clear()
            self._made.clear()
        return finals


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_path(final: Path | str) -> Iterator[Path]:
    """A temporary path to write ``final`` to; renamed over it when the block succeeds."""
    with ResultSet() as rs:
        yield rs.path(final)


@contextlib.contextmanager
def _sigint_deferred() -> Iterator[None]:
    """Hold SIGINT during the block, re-raise it as KeyboardInterrupt at the end."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if caught:
        raise KeyboardInterrupt


def check_output_location(path: Path | str, *, option: str = "--out") -> None:
    """Raise :class:`AcsInputError` unless ``path`` (a file or folder to create) can be written.

    Walks up to the nearest existing ancestor: it must be a folder (not a file) in which a
    probe file can be created (read-only, immutable or full folders fail here, before the
    computation, rather than after it).
    """
    p = Path(path).absolute()
    if p.exists() and not p.is_dir() and not os.access(p, os.W_OK):
        raise AcsInputError(f"{option} {str(path)!r}: the existing file is not writable")
    folder = p.parent if not p.is_dir() else p
    while not folder.exists():
        folder = folder.parent
    if not folder.is_dir():
        raise AcsInputError(f"{option} {str(path)!r}: {str(folder)!r} is a file, not a folder")
    try:
        fd, probe = tempfile.mkstemp(prefix=".acs-probe.", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise AcsInputError(
            f"{option} {str(path)!r}: cannot write in {str(folder)!r} ({exc.strerror or exc})"
        ) from None


def in_project_reports(path: Path | str, inputs: tuple[Path | str, ...] = ()) -> bool:
    """True when ``path`` lies inside the project's own ``reports/`` folder.

    That folder is ``reports/`` in the working directory, or beside an input file (the
    design or model) or beside its folder (``designs/x.toml`` -> ``reports/`` of the
    project). Any other folder named ``reports`` is the user's: nothing there is replaced
    without ``--force``.
    """
    p = Path(path).absolute().resolve()
    roots = {Path.cwd() / "reports"}
    for f in inputs:
        folder = Path(f).absolute().resolve().parent
        roots |= {folder / "reports", folder.parent / "reports"}
    return any(p != r and p.is_relative_to(r) for r in (r.resolve() for r in roots))


def check_output_file(
    path: Path | str,
    *,
    force: bool,
    suffixes: tuple[str, ...],
    inputs: tuple = (),
    option: str = "--out",
) -> Path:
    """Check an output file before any computation: a known suffix; an existing file is
    replaced only with ``force`` or inside the project's own ``reports/`` folder
    (:func:`in_project_reports`); the location is writable (:func:`check_output_location`)."""
    p = Path(path)
    if p.suffix.lower() not in suffixes:
        raise AcsInputError(f"{option} must end in {' or '.join(suffixes)}, got {str(path)!r}")
    if p.is_dir():
        raise AcsInputError(f"{option} {str(path)!r} is a directory")
    if p.exists() and not (force or in_project_reports(p, inputs)):
        raise AcsInputError(f"{option} {str(path)!r} exists; use --force to overwrite it")
    check_output_location(p, option=option)
    return p


def check_output_folder(
    path: Path | str, *, force: bool, names: tuple[str, ...], inputs: tuple = ()
) -> Path:
    """:func:`check_output_file` for a folder that will receive the files ``names``."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise AcsInputError(f"--out {str(path)!r} is not a folder")
    existing = [str(p / n) for n in names if (p / n).exists()]
    if existing and not (force or in_project_reports(p / names[0], inputs)):
        raise AcsInputError(f"--out: {existing[0]} exists; use --force to overwrite it")
    check_output_location(p / (names[0] if names else "x"))
    return p
