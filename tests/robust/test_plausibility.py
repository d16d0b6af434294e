"""Defect 12 of issue 12: legal values that are almost surely unit mistakes are warned about,
naming the field, never silently accepted."""

from __future__ import annotations

import numpy as np
import pytest

from acs.cli.main import main
from acs.io.model_file import load_model
from acs.io.plausibility import AcsPlausibilityWarning
from tests.robust import synth


def test_bus_com_offset_of_1e30_m(tmp_path):
    model = synth.write_model(tmp_path, "rigid")
    model.write_text(
        model.read_text().replace(
            "com_offset_m = [0.0, 0.0, 0.0]", "com_offset_m = [1e30, 0.0, 0.0]"
        )
    )
    with pytest.warns(AcsPlausibilityWarning, match=r"tiny\.toml: bus: com_offset_m = \[1e\+30"):
        load_model(model)


def test_generalised_masses_of_1e79(tmp_path):
    """Eigenvectors scaled by 1e39.5 with generalised masses 1e79: legal (normalised), absurd."""
    model = synth.write_model(tmp_path, "npz")
    with np.load(tmp_path / "wing.npz") as z:
        arrays = {k: np.array(z[k]) for k in z.files}
    arrays["mode_shapes"] = arrays["mode_shapes"] * 10**39.5
    arrays["generalised_masses"] = np.full(2, 1e79)
    np.savez(tmp_path / "wing.npz", **arrays)
    with pytest.warns(AcsPlausibilityWarning, match=r"wing\.npz: generalised_masses range 1e\+79"):
        load_model(model)


def test_cli_prints_the_warning(tmp_path, capsys):
    model = synth.write_model(tmp_path, "rigid")
    model.write_text(
        model.read_text().replace("point_m = [0.5, 0.0, 0.0]", "point_m = [500000.0, 0.0, 0.0]")
    )
    main(["modes", str(model)])
    err = capsys.readouterr().err
    assert "acs modes: warning:" in err and "point_m" in err and "appendage 'wing'" in err


def test_a_normal_model_gives_no_warning(tmp_path, recwarn):
    load_model(synth.write_model(tmp_path, "npz"))
    assert not [w for w in recwarn if issubclass(w.category, AcsPlausibilityWarning)]
