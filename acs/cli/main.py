"""``acs`` command-line entry point.

Each sub-command lives in its own module ``acs.cli.<name>`` exposing ``NAME``, ``HELP``,
``configure(parser)`` and ``run(args) -> int``. Exit codes: 0 success, 1 a failed check or a
numerical failure (:class:`~acs.errors.AcsNumericalError`, e.g. a Riccati solve without a
stabilising solution), 2 bad input (one-line message, no traceback).
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
import threading
from collections.abc import Sequence

from acs import __version__
from acs.errors import AcsInputError, AcsNumericalError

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


def entry() -> None:
    """The ``acs`` console script: :func:`main`, then the process ends.

    A Ctrl-C after :func:`main` returned (its outputs are complete by then) but before the
    interpreter has finished exits 130 quietly too, instead of Python's default
    ``KeyboardInterrupt`` traceback.
    """
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, lambda signum, frame: interrupted(hard=True))
    sys.exit(main())


class _SigintWatch(list):
    """Records SIGINTs (and still raises KeyboardInterrupt); true once one arrived."""

    def restore(self) -> None:
        if self.previous is not None:
            signal.signal(signal.SIGINT, self.previous)
            sys.unraisablehook = self.previous_hook


def _watch_sigint() -> _SigintWatch:
    watch = _SigintWatch()
    watch.previous = None
    if threading.current_thread() is threading.main_thread():

        def handler(signum, frame):  # noqa: ANN001
            watch.append(signum)
            raise KeyboardInterrupt

        def unraisable(u):  # noqa: ANN001
            # The KeyboardInterrupt of a SIGINT that landed in a weakref callback or a
            # __del__ (importlib's module-lock callback, found by the interrupt test) is
            # "ignored" by Python: printed with a traceback, and the run goes on. Deliver
            # the interrupt again instead, from a thread a moment later (delivered here, it
            # would be raised inside this hook and ignored again); it reaches main's handler.
            if isinstance(u.exc_value, KeyboardInterrupt) and watch:
                threading.Thread(target=_redeliver_sigint, daemon=True).start()
                return
            watch.previous_hook(u)

        watch.previous = signal.signal(signal.SIGINT, handler)
        watch.previous_hook = sys.unraisablehook
        sys.unraisablehook = unraisable
    return watch


def _redeliver_sigint() -> None:
    import _thread
    import time

    time.sleep(0.01)  # past the callback that swallowed the first KeyboardInterrupt
    _thread.interrupt_main(signal.SIGINT)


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
    except AcsNumericalError as exc:  # checked input, failed computation: not a user error
        print(f"acs {args.command}: numerical failure: {exc}", file=sys.stderr)
        return 1
    except FloatingPointError as exc:  # numpy under errstate(all="raise"); LinAlgError: below
        print(f"acs {args.command}: numerical failure: {_origin(exc)}: {exc}", file=sys.stderr)
        return 1
    except ValueError as exc:
        if not _numpy_failure(exc):
            raise
        print(
            f"acs {args.command}: numerical failure: {_origin(exc)}: numpy.linalg: {exc}",
            file=sys.stderr,
        )
        return 1
    except BrokenPipeError:  # output piped into e.g. `head`: not an error of acs
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:  # a late I/O error (disk full, folder removed): no traceback
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        print(f"acs {args.command}: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2


def _numpy_failure(exc: BaseException) -> bool:
    """True for a ``numpy.linalg.LinAlgError`` (a solver that failed, not bad input)."""
    np = sys.modules.get("numpy")
    return np is not None and isinstance(exc, np.linalg.LinAlgError)


def _origin(exc: BaseException) -> str:
    """``module.function`` of the innermost acs frame the error passed through."""
    tb, where = exc.__traceback__, "acs"
    while tb is not None:
        name = tb.tb_frame.f_globals.get("__name__", "")
        if name.startswith("acs.") and not name.startswith("acs.cli.main"):
            where = f"{name}.{tb.tb_frame.f_code.co_name}"
        tb = tb.tb_next
    return where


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
    entry()
