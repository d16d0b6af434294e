"""The tutorial's inputs (examples/tutorial/) are consistent with what they claim to be."""

from __future__ import annotations

import runpy
from pathlib import Path

import numpy as np

from acs.io.model_file import load_model
from acs.io.nodal_csv import read_nodal_csv
from acs.model.fe import generate

HERE = Path(__file__).resolve().parents[2] / "examples" / "tutorial"


def test_committed_panel_csv_is_the_generator_output(tmp_path: Path) -> None:
    """panel_modes.csv is what make_panel_csv.py writes: read back, it equals the grillage
    modes (the CSV prints floats with repr precision: round-trip to 1e-12 relative)."""
    script = runpy.run_path(str(HERE / "make_panel_csv.py"))
    fresh = generate(script["PANEL"])
    committed = read_nodal_csv(HERE / "panel_modes.csv")
    for name in ("r", "m", "phi_t", "phi_r", "Omega", "zeta"):
        np.testing.assert_allclose(
            getattr(committed, name),
            getattr(fresh, name),
            rtol=1e-12,
            atol=1e-15,
            err_msg=name,
        )
    # and the script writes exactly that file, anywhere it is told to
    assert script["main"](["--out", str(tmp_path / "p.csv")]) == 0
    assert (tmp_path / "p.csv").read_text() == (HERE / "panel_modes.csv").read_text()


def test_tutorial_model_uses_the_csv_and_the_beam_generator() -> None:
    sc = load_model(HERE / "tutorial_sat.toml")
    panel, antenna = sc.appendage("panel"), sc.appendage("antenna")
    committed = read_nodal_csv(HERE / "panel_modes.csv")
    np.testing.assert_array_equal(panel.modes.Omega, committed.Omega)
    assert len(antenna.modes.Omega) == 4 and len(panel.modes.Omega) == 4
