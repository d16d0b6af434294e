# ruff: noqa: E501  (fixed-width solver lines and long literal inputs)
"""Defect 1 of issue 12: NX WEIGHTCHECK blocks of reduced sets (M O + change block only).

The synthetic f06 follows the NX layout of the guide's §5: a full G-set block, then N, F and A
blocks holding only ``M O`` and the ``CHANGE WITH RESPECT TO G-SET`` percentages, with a page
break and an empty page between blocks.
"""

from __future__ import annotations

import numpy as np

from acs.cli.main import main
from acs.io.nastran import read_f06
from acs.io.nastran.importer import _mass_table
from acs.io.nastran.results import ResultKey

TITLE = "                                           O U T P U T   F R O M   W E I G H T   C H E C K"
MASS, CG = 7.181204e03, (31.95529, 364.1293, 2267.525)


def _page(n: int) -> list[str]:
    return [
        f"1    NX WEIGHTCHECK RUN                              DECEMBER  1, 2026  NX NASTRAN 10.2   PAGE {n:5d}",
        "     ",
        "0                                                                            SUBCASE 1",
    ]


def _star(vals) -> str:
    return "                      * " + " ".join(f"{v: .6E}" for v in vals) + " *"


def _mo() -> np.ndarray:
    m = MASS
    x, y, z = CG
    mo = np.zeros((6, 6))
    mo[:3, :3] = m * np.eye(3)
    skew = m * np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    mo[:3, 3:] = -skew
    mo[3:, :3] = skew
    mo[3:, 3:] = np.diag([1.0e9, 2.0e9, 3.0e9])
    return mo


def _block(dof_set: str, full: bool) -> list[str]:
    out = [TITLE, f"0                         DEGREES OF FREEDOM SET = {dof_set}",
           "0                         REFERENCE POINT =        0",
           "                                                                M O"]  # fmt: skip
    out += [_star(row) for row in _mo()]
    if not full:
        out.append("                          CHANGE WITH RESPECT TO G-SET RIGID BODY MASS/WEIGHT")
        for k in range(6):
            cells = ["              "] * 6
            cells[k] = "     0 %      "
            out.append("                      *" + "".join(cells) + "*")
        return out
    out.append("                                                                 S")
    out += [_star(r) for r in np.eye(3)]
    out += ["                               DIRECTION",
            "                          MASS AXIS SYSTEM (S)     MASS              X-C.G.        Y-C.G.        Z-C.G."]  # fmt: skip
    x, y, z = CG
    for axis, c in zip("XYZ", ((0.0, y, z), (x, 0.0, z), (x, y, 0.0)), strict=True):
        out.append(f"                                  {axis}        {MASS: .6E}  "
                   + "  ".join(f"{v: .6E}" for v in c))  # fmt: skip
    inertia = np.diag([1.0e9, 2.0e9, 3.0e9])
    out.append("                                                                I(S)")
    out += [_star(r) for r in inertia]
    out.append("                                                                I(Q)")
    out += [f"                      *  {inertia[k, k]: .6E}  *" for k in range(3)]
    out.append("                                                                 Q")
    out += [_star(r) for r in np.eye(3)]
    return out


def nx_weightcheck_lines() -> list[str]:
    lines = _page(1) + _block("G", True) + _page(2) + _block("N", False)
    lines += _page(3) + _page(4)  # an empty page between two blocks
    lines += _block("F", False) + _page(5) + _block("A", False)
    return lines + ["0                                   * * * END OF JOB * * *"]


def test_nx_reduced_set_blocks_are_read(tmp_path):
    path = tmp_path / "nx.f06"
    path.write_text("\r\n".join(nx_weightcheck_lines()) + "\r\n", encoding="latin-1")
    res = read_f06(path)
    sets = [p.dof_set for _, p in res.mass_properties]
    assert sets == ["G", "N", "F", "A"]
    g = res.mass_properties[0][1]
    assert g.total_mass == MASS
    np.testing.assert_array_equal(g.centre_of_mass, CG)
    for _, p in res.mass_properties[1:]:
        # The reduced sets keep their M O (printed digits, equal to the G set's here) and
        # nothing else: NaN marks what NX does not print.
        np.testing.assert_array_equal(p.MO, g.MO)
        assert np.isnan(p.total_mass) and np.all(np.isnan(p.IS))
    # The importer takes the G set, never a reduced set.
    assert _mass_table([res], ResultKey(0, 1)) is g


def test_nx_file_gets_past_the_weight_check(tmp_path, capsys):
    """Through the CLI the file now fails only for what it lacks (modes), exit 2."""
    path = tmp_path / "nx.f06"
    path.write_text("\n".join(nx_weightcheck_lines()) + "\n", encoding="latin-1")
    assert main(["import-nastran", str(path), "--out", str(tmp_path / "a.npz")]) == 2
    err = capsys.readouterr().err
    assert "weight check" not in err and "nx.f06" in err
    assert not (tmp_path / "a.npz").exists()
