"""``acs export``: the discrete controller of a design as flight-software data and C code.

``acs export DESIGN.toml [--format json|mat|h|c ...] [--out DIR] [--force]`` designs the
controller (as ``acs design`` does) and writes the exact discrete realisation ``acs verify``
flies (docs/flight-code.md): ``controller.json`` (schema
``acs/export/controller_export.schema.json``), ``controller.mat``, ``<name>_constants.h``
and, with ``--format c``, the C99 library ``<name>.c`` + ``<name>.h`` (an MPC: also
``osqp/``, OSQP's generated embedded solver). Default format:
``json``; default folder ``reports/<name>/export/``. Exit status: 0 written, 2 bad input.
"""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "export"
HELP = "export a design's discrete controller (JSON, .mat, C header, C99 code)"


def configure(p: argparse.ArgumentParser) -> None:
    from acs.io.export_file import FORMATS

    p.add_argument("design", type=Path, help="design file (.toml)")
    p.add_argument(
        "--format",
        choices=FORMATS,
        action="append",
        help="output format (repeatable; default json)",
    )
    p.add_argument(
        "--out", type=Path, metavar="DIR", help="output folder (default reports/<name>/export/)"
    )
    p.add_argument("--force", action="store_true", help="overwrite files outside reports/")


def run(args: argparse.Namespace) -> int:
    from acs.design.controller_design import design
    from acs.export.discrete import export_controller
    from acs.io.design_file import load_design
    from acs.io.export_file import export_contents, write_files
    from acs.io.model_file import load_model

    spec = load_design(args.design)
    sc = load_model(spec.model_path)
    cd = design(spec, sc)
    ex = export_controller(cd)
    formats = tuple(dict.fromkeys(args.format or ["json"]))
    out = args.out if args.out is not None else Path("reports") / spec.name / "export"
    mpc_c = ex.flown == "mpc" and "c" in formats
    data = tuple(f for f in formats if not (mpc_c and f == "c"))
    paths = write_files(export_contents(ex, data), out, force=args.force)
    if mpc_c:
        paths += _write_mpc_c(cd, ex.name, out, force=args.force)
    print(
        f"acs export: {spec.name} ({ex.family}, {1 / ex.dt:g} Hz, "
        f"{ex.state_space.A.shape[0]} states): wrote {', '.join(str(p) for p in paths)}"
    )
    return 0


def _write_mpc_c(cd, name: str, out: Path, *, force: bool) -> list[Path]:  # noqa: ANN001
    """The MPC C library and OSQP's generated solver (:mod:`acs.export.mpc_code`)."""
    from acs.errors import AcsInputError
    from acs.export.c_literals import c_identifier
    from acs.export.mpc_code import mpc_c_sources

    c = c_identifier(name).lower()
    mine = [out / f"{c}.c", out / f"{c}.h", out / "osqp"]
    if not (force or "reports" in out.resolve().parts):
        for p in mine:
            if p.exists():
                raise AcsInputError(f"--out: {p} exists; pass --force to overwrite it")
    out.mkdir(parents=True, exist_ok=True)
    mpc_c_sources(cd.details, name, out)
    return mine
