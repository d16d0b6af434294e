"""``acs`` command-line entry point.

Each sub-command lives in its own module ``acs.cli.<name>`` exposing ``NAME``, ``HELP``,
``configure(parser)`` and ``run(args) -> int``. Exit codes: 0 success, 1 a failed check,
2 bad input (one-line message, no traceback).
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
import threading
from collections.abc import Sequence

from acs import __version__
from acs.errors import AcsInputError

#: Sub-command modules, in the order ``acs --help`` lists them.
COMMANDS = (
    "modes",
    "linearise",
    "simulate",
    "import_nastran",
    "design",
    "verify",
    "export",
    "report",
    "check",
    "campaign",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="acs",
        description="Attitude-control design toolbox for satellites with flexible appendages.",
    )
    parser.add_argument("--version", action="version", version=f"acs {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for mod_name in COMMANDS:
        try:
            mod = importlib.import_module(f"acs.cli.{mod_name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"acs.cli.{mod_name}":
                continue
            raise
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        mod.configure(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    seen = _watch_sigint()
    try:
        return _main(argv)
    except KeyboardInterrupt:  # at any point, start-up included: no traceback, exit 130
        return interrupted(hard=bool(seen))
    except Exception:
        if seen:  # a Ctrl-C that a C extension turned into another error (casadi: TypeError)
            return interrupted(hard=True)
        raise
    finally:
        seen.restore()


class _SigintWatch(list):
    """Records SIGINTs (and still raises KeyboardInterrupt); true once one arrived."""

    def restore(self) -> None:
        if self.previous is not None:
            signal.signal(signal.SIGINT, self.previous)


def _watch_sigint() -> _SigintWatch:
    watch = _SigintWatch()
    watch.previous = None
    if threading.current_thread() is threading.main_thread():

        def handler(signum, frame):  # noqa: ANN001
            watch.append(signum)
            raise KeyboardInterrupt

        watch.previous = signal.signal(signal.SIGINT, handler)
    return watch


def interrupted(*, hard: bool = False) -> int:
    """Ctrl-C: one line on stderr, exit code 130 (128 + SIGINT); outputs are atomic.

    ``hard`` (a real SIGINT): leave at once with ``os._exit(130)``, skipping interpreter
    finalisation, which can abort (SIGABRT) when a C extension was interrupted mid-call.
    """
    try:
        print("acs: interrupted", file=sys.stderr)
    except (KeyboardInterrupt, OSError):
        pass
    if hard:
        import os

        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (KeyboardInterrupt, OSError, ValueError):
                pass
        os._exit(130)
    return 130


def _main(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: --help (0) or a usage error (2)
        return int(exc.code or 0)
    if not getattr(args, "command", None):
        parser.print_help()
        return 2
    _show_plausibility_warnings(args.command)
    try:
        return int(args._run(args))
    except AcsInputError as exc:
        print(f"acs {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into e.g. `head`: not an error of acs
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:  # a late I/O error (disk full, folder removed): no traceback
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        print(f"acs {args.command}: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2


def _show_plausibility_warnings(command: str) -> None:
    """Print acs's plausibility warnings as ``acs CMD: warning: message`` lines."""
    import warnings

    from acs.io.plausibility import AcsPlausibilityWarning

    shown = getattr(warnings.showwarning, "_acs_original", warnings.showwarning)

    def show(message, category, filename, lineno, file=None, line=None):  # noqa: ANN001
        if issubclass(category, AcsPlausibilityWarning):
            print(f"acs {command}: warning: {message}", file=sys.stderr)
        else:
            shown(message, category, filename, lineno, file, line)

    show._acs_original = shown  # type: ignore[attr-defined]
    warnings.showwarning = show


if __name__ == "__main__":
    sys.exit(main())
