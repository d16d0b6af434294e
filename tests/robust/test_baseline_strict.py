"""Defect 10 of issue 12: a NaN or an unknown key in a baseline is refused, naming the key."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from acs.cli.main import main
from acs.errors import AcsInputError
from acs.io.review_file import read_baseline

DESIGN = Path(__file__).resolve().parents[2] / "designs" / "seed_pd_notch.toml"


def _baseline(**edits) -> dict:
    doc = {
        "schema": "acs.baseline/1",
        "design": "seed_pd_notch",
        "values": {"input.T_x.phase_margin_deg": 59.7, "req.rigid-gm": 20.2},
        "senses": {"req.rigid-gm": "min"},
        "quantities": {"req.rigid-gm": "gain_margin_db"},
    }
    for key, value in edits.items():
        if isinstance(value, dict) and isinstance(doc.get(key), dict):
            doc[key] = {**doc[key], **value}
        else:
            doc[key] = value
    return doc


def _write(tmp_path, doc, raw: str | None = None) -> Path:
    path = tmp_path / "b.json"
    path.write_text(raw if raw is not None else json.dumps(doc))
    return path


def test_valid_baseline_and_the_bundled_ones_are_read(tmp_path):
    assert read_baseline(_write(tmp_path, _baseline()), design="seed_pd_notch").values
    for path in DESIGN.parent.glob("*.baseline.json"):
        read_baseline(path, design=json.loads(path.read_text())["design"])


@pytest.mark.parametrize("literal", ["NaN", '"nan"'])
def test_nan_value_is_refused(tmp_path, literal):
    """The issue's reproduction: compare() treated a NaN baseline as 'not worse'."""
    raw = json.dumps(_baseline()).replace("59.7", literal)
    with pytest.raises(AcsInputError, match=r"values\.input\.T_x\.phase_margin_deg"):
        read_baseline(_write(tmp_path, None, raw), design="seed_pd_notch")


@pytest.mark.parametrize(
    ("doc", "named"),
    [
        (_baseline(valuess={}), "valuess"),
        (_baseline(values={"input.T_x.phase_margin_dg": 1.0}), "input.T_x.phase_margin_dg"),
        (_baseline(values={"inputs.T_x.phase_margin_deg": 1.0}), "inputs.T_x.phase_margin_deg"),
        (_baseline(senses={"req.nope": "min"}), "req.nope"),
        (_baseline(quantities={"req.other": "gain_margin_db"}), "req.other"),
        (_baseline(senses={"req.rigid-gm": "up"}), "senses.req.rigid-gm"),
    ],
)
def test_unknown_keys_are_refused(tmp_path, doc, named):
    with pytest.raises(AcsInputError) as info:
        read_baseline(_write(tmp_path, doc), design="seed_pd_notch")
    assert named in str(info.value) and "b.json" in str(info.value)


def test_cli_refuses_before_computing(tmp_path, capsys):
    raw = json.dumps(_baseline()).replace("59.7", "NaN")
    path = _write(tmp_path, None, raw)
    assert main(["check", str(DESIGN), "--baseline", str(path), "--no-fly"]) == 2
    err = capsys.readouterr().err
    assert "b.json" in err and "phase_margin_deg" in err and "NaN" in err
