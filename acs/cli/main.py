"""``acs`` command-line entry point.

Each sub-command lives in its own module ``acs.cli.<name>`` exposing ``NAME``, ``HELP``,
``configure(parser)`` and ``run(args) -> int``. Exit codes: 0 success, 1 a failed check,
2 bad input (one-line message, no traceback).
"""

from __future__ import annotations

import argparse
import importlib
import sys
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
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: --help (0) or a usage error (2)
        return int(exc.code or 0)
    if not getattr(args, "command", None):
        parser.print_help()
        return 2
    try:
        return int(args._run(args))
    except AcsInputError as exc:
        print(f"acs {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("acs: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into e.g. `head`: not an error of acs
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
