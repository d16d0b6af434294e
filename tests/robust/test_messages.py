# ruff: noqa: E501  (the message cases read best one per line)
"""Defect 11 of issue 12: messages name the file once and the field.

Each case is a reproducing input of a weak message found by driving ``acs simulate``,
``acs verify``, ``acs design``, ``acs check`` and ``acs import-nastran`` with corrupted
files (the open-loop messages printed the scenario path twice,
``f.toml: f.toml: duration_s ...``; a gravity-gradient scenario on a model without an orbit
named no file; a slew of 1e-300 s crashed with a traceback in the reference generator).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from acs.cli.main import main
from tests.robust import synth

ROOT = Path(__file__).resolve().parents[2]


def _err(capsys, argv: list[str], code: int = 2) -> str:
    got = main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert got == code, err
    assert "Traceback" not in err
    return err


def _once(err: str, path: Path) -> None:
    # the path as given, exactly once (not "f.toml: f.toml: ...")
    assert len(re.findall(re.escape(str(path)), err)) == 1, err


OPENLOOP_CASES = [
    ("duration_s = 2.0", "duration_s = -1", "duration_s must be > 0"),
    ("duration_s = 2.0", "duration_s = nan", "duration_s must be finite"),
    ("duration_s = 2.0", 'duration_s = "x"', "duration_s must be a number"),
    ("output_step_s = 0.1", "output_step_s = 0", "output_step_s must be > 0"),
    ("integrator_step_s = 0.01", "integrator_step_s = 1e300", "integrator_step_s is implausibly"),
    # the time grid (checked when the run is built): file and fields named
    ("duration_s = 2.0", "duration_s = 2.05", "duration_s = 2.05 s is not a multiple of output_step_s"),
    ("t_end_s = 1.0", "t_end_s = 1.05", "input 1: t_end_s = 1.05 s is not on the output grid"),
    ("integrator_step_s = 0.01", "integrator_step_s = 1e-300", "integrator_step_s"),
]  # fmt: skip


@pytest.mark.parametrize(("old", "new", "field"), OPENLOOP_CASES)
def test_open_loop_messages_name_the_file_once(tmp_path, monkeypatch, capsys, old, new, field):
    monkeypatch.chdir(tmp_path)
    model = synth.write_model(tmp_path, "npz")
    sc = tmp_path / "ol.toml"
    assert old in synth.OPENLOOP_TOML
    sc.write_text(synth.OPENLOOP_TOML.replace(old, new))
    err = _err(capsys, ["simulate", model, "--scenario", sc, "--out", tmp_path / "o.csv"])
    _once(err, sc)
    assert field in err, err
    assert not (tmp_path / "o.csv").exists()


CLOSEDLOOP_CASES = [
    ("duration_s = 2.0", "duration_s = 0", "duration_s must be > 0"),
    ("seed = 1", "seed = -1", "seed"),
    # named no file: the model's missing orbit came from the plant builder
    ("seed = 1", "seed = 1\ngravity_gradient = true", "gravity_gradient = true needs a model with an [orbit]"),
    # a traceback (NaN reference) before: the slew's duration is named
    ('kind = "hold"', 'kind = "slew"\naxis = [0, 0, 1]\nangle_deg = 1.0\nduration_s = 1e-300',
     "reference: duration_s = 1e-300 s is too short"),
    ("bandwidth_hz = 0.05", "bandwidth_hz = -1", "bandwidth_hz"),
    # ran for ever (1e300 RPE windows): bounded, the number of windows named
    ("seed = 1", "seed = 1\n[metrics]\nrpe_window_s = 1e-300", "metrics: rpe_window_s = 1e-300 s would make 2e+300 RPE windows"),
]  # fmt: skip


@pytest.mark.parametrize(("old", "new", "field"), CLOSEDLOOP_CASES)
def test_closed_loop_messages_name_the_file_once(tmp_path, monkeypatch, capsys, old, new, field):
    monkeypatch.chdir(tmp_path)
    model = synth.write_model(tmp_path, "npz")
    sc = tmp_path / "cl.toml"
    assert old in synth.CLOSEDLOOP_TOML
    sc.write_text(synth.CLOSEDLOOP_TOML.replace(old, new, 1))
    err = _err(capsys, ["verify", model, "--scenario", sc, "--out", tmp_path / "v"])
    _once(err, sc)
    assert field in err, err
    assert not (tmp_path / "v").exists()


def test_design_hinge_error_names_the_design_field(tmp_path, capsys):
    text = (ROOT / "designs" / "seed_pd_notch.toml").read_text()
    assert "hinge_angles_deg = { panel = 0.0 }" in text
    text = text.replace("hinge_angles_deg = { panel = 0.0 }", "hinge_angles_deg = { pannel = 0.0 }")
    text = text.replace('model = "../models/', f'model = "{ROOT / "models"}/')
    design = tmp_path / "d.toml"
    design.write_text(text)
    err = _err(capsys, ["design", design, "--out", tmp_path / "out"])
    _once(err, design)
    assert "plant.hinge_angles_deg.pannel" in err and "'panel'" in err, err
    assert "--hinge-angle" not in err  # acs design has no such option


def test_baseline_error_names_the_key_and_the_file_once(tmp_path, capsys):
    design = ROOT / "designs" / "seed_pd_notch.toml"
    doc = json.loads((ROOT / "designs" / "seed_pd_notch.baseline.json").read_text())
    key = next(iter(doc["values"]))
    doc["values"][key] = "nan"
    path = tmp_path / "b.json"
    path.write_text(json.dumps(doc))
    err = _err(capsys, ["check", design, "--baseline", path, "--no-fly"])
    _once(err, path)
    assert f"values.{key}" in err, err


def test_units_message_names_the_files(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    f06, _, bdf = synth.write_nastran(tmp_path)
    err = _err(capsys, ["import-nastran", f06, bdf, "--out", tmp_path / "a.npz"])
    _once(err, f06)
    _once(err, bdf)
    assert "--units" in err and "PARAM UNITSYS" in err
