"""``acs import-nastran``: Nastran SOL 103 output -> appendage NPZ, with a summary.

With eigenvectors (f06 ``DISPLACEMENT(PRINT)``, punch or OP2) and grid positions (the deck,
or the f06 bulk data echo) it writes nodal modal data (:func:`acs.io.nodal.write_nodal_npz`).
With MEFFMASS tables only it writes an interface model as JSON, the model file's
``interface_file`` layout (:func:`acs.io.nastran.write_interface_json`). See docs/nastran.md.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from acs.errors import AcsInputError
from acs.io.atomic import atomic_path, check_output_file
from acs.io.nastran.options import UnitSystem

NAME = "import-nastran"
HELP = "import appendage modes from Nastran SOL 103 output (f06, pch, op2 + bulk data)"


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "files", nargs="+", type=Path, metavar="FILE", help=".f06, .pch, .op2 and .bdf/.dat files"
    )
    parser.add_argument(
        "--out",
        required=True,
        type=Path,
        help="file to write: .npz (nodal modes) or .json (interface model, MEFFMASS only)",
    )
    parser.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    parser.add_argument(
        "--units",
        metavar="UNITS",
        help=f"unit system of the files: {', '.join(u.value for u in UnitSystem)} "
        "(default: from PARAM UNITSYS)",
    )
    parser.add_argument("--interface-grid", type=int, metavar="ID", help="clamp/hinge grid id")
    parser.add_argument(
        "--interface-point",
        metavar="X,Y,Z",
        help="clamp/hinge point in the files' length unit, basic axes (MEFFMASS imports "
        "without bulk data; with --interface-grid: that grid's position)",
    )
    parser.add_argument("--modes", type=int, metavar="N", help="keep at most N elastic modes")
    parser.add_argument("--max-freq-hz", type=float, metavar="F", help="drop modes above F Hz")
    parser.add_argument(
        "--rigid-body-hz",
        type=float,
        default=0.01,
        metavar="F",
        help="modes below F Hz are rigid-body modes and are dropped (default 0.01)",
    )
    parser.add_argument("--wtmass", type=float, help="PARAM WTMASS override")
    parser.add_argument(
        "--distributed-mass", type=float, default=0.0, metavar="KG",
        help="extra mass in kg spread evenly over the structural grids",
    )  # fmt: skip
    parser.add_argument("--zeta", type=float, help="modal damping ratio of every mode")
    parser.add_argument("--subcase", type=int, help="subcase to import (default: the only one)")
    parser.add_argument("--superelement", type=int, default=0, help="superelement (default 0)")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")


def run(args: argparse.Namespace) -> int:
    from acs.io.nastran import ImportOptions, import_nastran, write_interface_json
    from acs.io.nodal import write_nodal_npz

    units = None if args.units is None else UnitSystem.parse(args.units, where="--units")
    extra = {} if args.zeta is None else {"zeta": args.zeta}
    point = None
    if args.interface_point is not None:
        try:
            point = tuple(float(v) for v in args.interface_point.split(","))
        except ValueError:
            point = None
        if point is None or len(point) != 3:
            raise AcsInputError(f"--interface-point must be X,Y,Z, got {args.interface_point!r}")
    options = ImportOptions(
        units=units,
        wtmass=args.wtmass,
        interface_grid=args.interface_grid,
        interface_point=point,
        n_modes=args.modes,
        max_freq_hz=args.max_freq_hz,
        rigid_body_hz=args.rigid_body_hz,
        distributed_mass_kg=args.distributed_mass,
        subcase=args.subcase,
        superelement=args.superelement,
        **extra,
    )
    out: Path = check_output_file(
        str(args.out), force=args.force, suffixes=(".npz", ".json"), inputs=tuple(args.files)
    )
    result = import_nastran(args.files, options)
    want = ".npz" if result.modes is not None else ".json"
    if out.suffix.lower() != want:
        kind = "nodal modes (NPZ)" if want == ".npz" else "an interface model (JSON)"
        raise AcsInputError(f"these files give {kind}: --out must end in {want}, got {str(out)!r}")
    with atomic_path(out) as tmp:
        if result.modes is not None:
            write_nodal_npz(tmp, result.modes)
        else:
            assert result.interface is not None
            write_interface_json(tmp, result.interface)
    summary = result.summary
    if args.json:
        print(json.dumps({**summary.to_dict(), "out": str(out)}, indent=2))
    else:
        print(summary.format())
        print(f"wrote {out}")
    return 0
