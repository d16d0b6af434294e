"""Defects 5 and 6 of issue 12: bounded step counts, and non-finite results stop with exit 1."""

from __future__ import annotations

import pytest

from acs.cli.main import main
from acs.sim.budget import MAX_ROWS, MAX_STEPS
from tests.robust import synth


def _files(tmp_path, edit_ol=None, edit_cl=None):
    model = synth.write_model(tmp_path, "npz")
    ol = synth.write_openloop(tmp_path / "ol.toml")
    cl = synth.write_closedloop(tmp_path / "cl.toml")
    if edit_ol:
        text = ol.read_text()
        for i in range(0, len(edit_ol), 2):
            text = text.replace(edit_ol[i], edit_ol[i + 1])
        ol.write_text(text)
    if edit_cl:
        cl.write_text(
            cl.read_text().replace(*edit_cl)
            if isinstance(edit_cl, tuple)
            else cl.read_text() + edit_cl
        )
    return model, ol, cl


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (("integrator_step_s = 0.01", "integrator_step_s = 1e-300"), "integrator_step_s"),
        (
            (
                "duration_s = 2.0",
                "duration_s = 4.0e6",
                "output_step_s = 0.1",
                "output_step_s = 1.0",
            ),
            "integrator_step_s",
        ),  # 4e6 rows (allowed) of 100 steps each: 4e8 steps
        (("output_step_s = 0.1", "output_step_s = 1e-7"), "output_step_s"),
    ],
)
def test_open_loop_step_count_is_bounded_up_front(tmp_path, capsys, edit, field):
    """The issue's reproduction (1e-300 s step) used to run forever; now exit 2 at once."""
    model, ol, _ = _files(tmp_path, edit_ol=edit)
    out = tmp_path / "reports" / "o.csv"
    assert main(["simulate", str(model), "--scenario", str(ol), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "ol.toml" in err and field in err and "limit" in err
    assert f"{MAX_STEPS:.3g}" in err or f"{MAX_ROWS:.3g}" in err
    assert not out.exists()


def test_open_loop_step_option_is_bounded(tmp_path, capsys):
    model, ol, _ = _files(tmp_path)
    out = tmp_path / "reports" / "o.csv"
    assert (
        main(["simulate", str(model), "--scenario", str(ol), "--out", str(out), "--step", "1e-300"])
        == 2
    )
    assert "--step" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        ("\n[integrator]\nmax_step_s = 1e-300\n", "max_step_s"),
        (("sample_period_s = 0.1", "sample_period_s = 1e-200"), "sample period"),
    ],
)
def test_closed_loop_step_count_is_bounded_up_front(tmp_path, capsys, edit, field):
    model, _, cl = _files(tmp_path, edit_cl=edit)
    out = tmp_path / "reports" / "v"
    assert main(["verify", str(model), "--scenario", str(cl), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "cl.toml" in err and field in err and "integrator steps" in err or "rows" in err
    assert not out.exists() or not any(out.iterdir())


@pytest.mark.parametrize(
    "edit",
    [
        ("bus_torque_Nm = [0.01, 0.0, -0.02]", "bus_torque_Nm = [1e30, 0.0, 0.0]"),
        ("hinge_angles_deg = { wing = 0.0 }", "hinge_angles_deg = { wing = 1e30 }"),
    ],
)
def test_non_finite_state_stops_the_run_with_exit_1(tmp_path, capsys, edit):
    """The issue's reproduction: NaN columns and "energy change +nan" with exit 0."""
    model, ol, _ = _files(tmp_path, edit_ol=edit)
    out = tmp_path / "reports" / "o.csv"
    assert main(["simulate", str(model), "--scenario", str(ol), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "simulation failed" in err and "t = " in err and "non-finite" in err
    assert "omega_x = " in err and "nan" not in err.split("last finite state")[-1]
    assert not out.exists()
