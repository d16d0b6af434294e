# ruff: noqa: E501  (fixed-width solver lines and long literal inputs)
"""Defect 4 of issue 12: inputs that raised tracebacks now give exit 2 naming file and field."""

from __future__ import annotations

import json

import numpy as np
import pytest

from acs.cli.main import main
from tests.robust import synth


def _run(capsys, argv) -> tuple[int, str]:
    code = main([str(a) for a in argv])
    return code, capsys.readouterr().err


def test_forty_digit_grid_id(tmp_path, capsys):
    """The issue's reproduction: OverflowError in f06_eigen.py."""
    path, _, bdf = synth.write_nastran(tmp_path)
    huge = "1" + "0" * 39
    path.write_text(path.read_text().replace(f"{2:14d}      G", f"{huge:>14s}      G", 1))
    out = tmp_path / "a.npz"
    code, err = _run(capsys, ["import-nastran", path, bdf, "--units", "m-kg-s", "--out", out])
    assert code == 2 and path.name in err and "Traceback" not in err
    assert not out.exists()


def test_bulk_integer_beyond_32_bits(tmp_path, capsys):
    f06, _, bdf = synth.write_nastran(tmp_path)
    bdf.write_text(bdf.read_text().replace("GRID,3,0", "GRID,3" + "0" * 30 + ",0"))
    code, err = _run(
        capsys, ["import-nastran", f06, bdf, "--units", "m-kg-s", "--out", tmp_path / "a.npz"]
    )
    assert code == 2 and "tiny.bdf" in err and "32-bit" in err


@pytest.mark.parametrize("array", ["positions", "masses", "mode_shapes", "frequencies_hz"])
def test_npz_values_beyond_1e100(tmp_path, capsys, array):
    model = synth.write_model(tmp_path, "npz")
    with np.load(tmp_path / "wing.npz") as data:
        arrays = {k: np.array(data[k]) for k in data.files}
    arrays[array] = arrays[array].astype(float)
    arrays[array].flat[-1] = 1e300
    np.savez(tmp_path / "wing.npz", **arrays)
    code, err = _run(capsys, ["modes", model])
    assert code == 2 and "wing.npz" in err and array in err and "1e+300" in err


def test_interface_participation_exceeding_the_mass(tmp_path, capsys):
    """Participation factors that make the appendage (and coupled) mass matrix indefinite."""
    model = synth.write_model(tmp_path, "json")
    iface = synth.interface_dict()
    iface["participation_t"][2] = [5.0, 5.0]  # effective mass 50 kg of a 4 kg appendage
    (tmp_path / "wing.json").write_text(json.dumps(iface))
    code, err = _run(capsys, ["modes", model])
    assert code == 2 and "appendage 'wing'" in err and "wing.json" in err
    assert "positive semi-definite" in err


def test_point_masses_on_the_hinge_axis(tmp_path, capsys):
    """Masses on the hinge axis, no rotary inertia: a singular coupled mass matrix."""
    model = synth.write_model(tmp_path, "npz")
    model.write_text(model.read_text().replace("axis = [0.0, 0.0, 1.0]", "axis = [1.0, 0.6, 0.0]"))
    m = synth.nodal_modes()
    from acs.io.nodal import write_nodal_npz
    from acs.model.spec import NodalModes

    on_axis = np.array([[1.0, 0.6, 0.0], [2.0, 1.2, 0.0]])
    write_nodal_npz(tmp_path / "wing.npz", NodalModes(
        node_ids=m.node_ids, r=on_axis, m=m.m, phi_t=m.phi_t, Omega=m.Omega, zeta=m.zeta))  # fmt: skip
    code, err = _run(capsys, ["linearise", model, "--out", tmp_path / "reports" / "l.npz"])
    assert code == 2 and "appendage 'wing'" in err and "hinge axis" in err
