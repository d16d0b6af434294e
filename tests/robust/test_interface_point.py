"""Defect 2 of issue 12: a MEFFMASS import without bulk data no longer takes the basic
origin silently as the interface point: it warns, and the point can be given."""

from __future__ import annotations

import numpy as np
import pytest

from acs.cli.main import main
from acs.errors import AcsInputError, DataFileError
from acs.io.nastran import ImportOptions
from acs.io.nastran.importer import _interface_point
from acs.io.nastran.results import EffectiveMassTables
from tests.robust import synth

MEFF = EffectiveMassTables(source="job.f06:120")


def test_origin_is_a_warned_guess():
    point, grid, notes = _interface_point(ImportOptions(), None, MEFF)
    assert point.tolist() == [0.0, 0.0, 0.0] and grid is None
    assert len(notes) == 1 and "job.f06:120" in notes[0] and "--interface-point" in notes[0]


def test_point_given_with_or_without_its_grid():
    point, grid, notes = _interface_point(
        ImportOptions(interface_point=(1.0, 2.0, 3.5)), None, MEFF
    )
    assert point.tolist() == [1.0, 2.0, 3.5] and grid is None and notes == ()
    opts = ImportOptions(interface_grid=7, interface_point=[0.5, 0, 0])
    point, grid, notes = _interface_point(opts, None, MEFF)
    assert point.tolist() == [0.5, 0.0, 0.0] and grid == 7 and notes == ()


def test_grid_without_deck_or_point_names_the_option():
    with pytest.raises(DataFileError, match="--interface-point"):
        _interface_point(ImportOptions(interface_grid=7), None, MEFF)


@pytest.mark.parametrize("bad", [(1.0, 2.0), (1.0, float("nan"), 0.0), "abc"])
def test_bad_point_is_refused(bad):
    with pytest.raises(AcsInputError, match="interface_point"):
        ImportOptions(interface_point=bad)


def test_cli_option_is_parsed_and_checked(tmp_path, capsys):
    f06, _, bdf = synth.write_nastran(tmp_path)
    out = tmp_path / "a.npz"
    argv = ["import-nastran", str(f06), str(bdf), "--units", "m-kg-s", "--out", str(out)]
    assert main([*argv, "--interface-point", "1,2"]) == 2
    assert "--interface-point must be X,Y,Z" in capsys.readouterr().err
    assert main([*argv, "--interface-point", "0,0,0"]) == 0
    assert np.load(out)["node_ids"].size == 3
