"""Write ``examples/tutorial/panel_modes.csv``: the tutorial satellite's solar panel.

The panel's cantilever modes (clamped at the hinge yoke) as the structures team would hand
them over: nodal positions and masses, the mode shapes at every node, frequencies and damping,
in the nodal CSV layout of ``docs/model-format.md`` §6.1. Here the built-in grillage
generator (:class:`acs.model.fe.PanelSpec`) stands in for their finite-element model; a
Nastran run would go through ``acs import-nastran`` instead (``docs/nastran.md``).

Run from the repository root (or give ``--out``)::

    python examples/tutorial/make_panel_csv.py
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from acs.io.nodal_csv import write_nodal_csv
from acs.model.fe import PanelSpec, generate

#: 2.0 m x 1.0 m honeycomb panel, 0.2 m yoke, 3 kg/m^2; a 4 x 2 grid (15 nodes, 10 free)
#: and the lowest 4 modes keep the file small (first bending 1.36 Hz).
PANEL = PanelSpec(
    length=2.0,
    width=1.0,
    root_offset=0.2,
    areal_density=3.0,
    D=300.0,
    nu=0.3,
    in_plane_EA_per_width=2.0e7,
    n_x=4,
    n_y=2,
    n_modes=4,
    zeta=0.005,
)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    here = Path(__file__).resolve().parent
    parser.add_argument("--out", type=Path, default=here / "panel_modes.csv")
    args = parser.parse_args(argv)
    modes = generate(PANEL)
    write_nodal_csv(args.out, modes)
    freqs = ", ".join(f"{w / (2 * math.pi):.3f}" for w in modes.Omega)
    print(f"wrote {args.out.name}: {len(modes.node_ids)} nodes, modes at {freqs} Hz")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
