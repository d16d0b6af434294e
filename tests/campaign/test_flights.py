"""Flight evaluation of campaign samples (acs/campaign/flights.py, ``flights = true``)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from acs.errors import AcsInputError
from acs.io.campaign_file import check_against_design, load_campaign
from acs.io.design_file import load_design
from acs.io.model_file import load_model

ROOT = Path(__file__).resolve().parents[2]
DESIGN = ROOT / "designs" / "seed_pd_notch.toml"


def _campaign(tmp_path: Path, extra: str) -> Path:
    p = tmp_path / "f.toml"
    p.write_text(
        f'schema_version = 1\ndesign = "{DESIGN}"\nseed = 5\nsamples = 2\n{extra}\n'
        '[[parameter]]\nname = "appendages.freq_scale"\ndistribution = "uniform"\n'
        "low = 0.8\nhigh = 1.2\n"
    )
    return p


def test_scenario_requirements_need_flights(tmp_path):
    spec = load_design(DESIGN)
    sc = load_model(spec.model_path)
    c = load_campaign(_campaign(tmp_path, 'requirements = ["slew-torque"]'))
    with pytest.raises(AcsInputError, match="not a loop requirement"):
        check_against_design(c, spec, sc)
    c = load_campaign(_campaign(tmp_path, 'flights = true\nrequirements = ["slew-torque"]'))
    assert c.flights
    check_against_design(c, spec, sc)
    with pytest.raises(AcsInputError, match="flights must be true or false"):
        load_campaign(_campaign(tmp_path, 'flights = "yes"'))


@pytest.mark.slow
def test_flights_are_reproducible_per_sample_and_match_the_design_flight(tmp_path):
    """The nominal sample flies the design's slew as acs check/report fly it (the seed
    design's baseline, designs/seed_pd_notch.baseline.json), its noise apart: the settling
    time to one controller period (0.1 s; it is read on the sample grid), the torque peak to
    1 % (the slew's feedforward J alpha dominates it; 3-20 arcsec of star-tracker noise moves
    the feedback by far less). A sample's flight is the same whenever it is flown, and the
    sample index alone changes its noise."""
    from acs.cli.campaign import load_evaluator

    _, ev = load_evaluator(
        str(_campaign(tmp_path, 'flights = true\nrequirements = ["slew-settling", "slew-torque"]'))
    )
    base = json.loads((ROOT / "designs" / "seed_pd_notch.baseline.json").read_text())["values"]
    a = ev.evaluate({}, sample=3)
    assert "stable" not in a  # no loop requirement: no loop analysis
    assert abs(a["slew-settling"] - base["req.slew-settling"]) <= 0.1 + 1e-9
    assert a["slew-torque"] == pytest.approx(base["req.slew-torque"], rel=1e-2)
    assert ev.evaluate({}, sample=3) == a  # bit-identical, the same noise stream
    b = ev.evaluate({}, sample=4)
    assert b["slew-torque"] != a["slew-torque"]  # another sample: another noise stream
