"""The bundled designs fly their scenarios on the full nonlinear model (acs.verify).

The quick tests fly the PD + notch slew (flexible modes excited and then damped) and a short
two-wing hold; the full matrix (every bundled design x its scenarios, each scenario
requirement of the design checked against the run's metrics) is marked ``slow``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from acs.design.controller_design import design
from acs.design.spec import DesignSpec, Quantity, Requirement
from acs.io.design_file import load_design
from acs.io.model_file import load_model
from acs.io.scenario_file import load_scenario, parse_scenario
from acs.review import review
from acs.review.requirements import scenario_value
from acs.verify.result import SimulationResult

from .conftest import DESIGNS

DEG = math.pi / 180


def fly(spec: DesignSpec, scenario_path: Path | None = None, scenario=None) -> SimulationResult:  # noqa: ANN001
    sc = load_model(spec.model_path)
    scn = scenario if scenario is not None else load_scenario(scenario_path, orbit=sc.orbit)
    return review.fly(design(spec, sc), sc, scn)


def test_pd_notch_slew_excites_then_damps_the_flexible_modes() -> None:
    spec = load_design(DESIGNS / "seed_pd_notch.toml")
    res = fly(spec, DESIGNS / "scenarios" / "slew_30deg.toml")
    assert res.passed, [c.message for c in res.checks if not c.passed]
    t = res.t
    q = np.hstack([res.columns(f"{a}_q") for a in ("antenna", "panel")])
    q = q[
        :,
        [
            i
            for i, n in enumerate(n for n in res.names if n.startswith(("antenna_q", "panel_q")))
            if not n.endswith("_dot")
        ],
    ]
    norm = np.linalg.norm(q, axis=1)
    during = norm[(t > 5) & (t < 100)].max()  # the 90 s bang-bang slew starts at 5 s
    end = np.sqrt(np.mean(norm[t > 180] ** 2))
    # Excited by the acceleration steps, then damped by the loop and the structure: the
    # residual modal motion in the last 20 s is < 5 % of the slew peak.
    assert during > 0 and end < 0.05 * during
    assert res.metrics.peak_modal_deflection["antenna"][0] > 1e-5  # > 10 um at the tip
    for r in spec.requirements:
        if r.scenario == "slew_30deg":
            v = scenario_value(r, res)
            assert (v >= r.limit) if r.sense == "min" else (v <= r.limit), (r.id, v)

    # A requirement's own settling band is applied to the flight data; at the scenario's
    # band (0.05 deg) it reproduces the engine's metric, a tighter band takes longer.
    def settle(band: float) -> float:
        r = Requirement(
            id="s",
            quantity=Quantity.SETTLING_TIME_S,
            limit=60.0,
            scenario="slew_30deg",
            params={"band_deg": band},
        )
        return scenario_value(r, res)

    assert res.metrics.settle_band == pytest.approx(0.05 * DEG)
    assert settle(0.05) == res.metrics.settling_time
    assert settle(0.0005) > settle(0.05)


def test_two_wing_design_holds_under_disturbance() -> None:
    spec = load_design(DESIGNS / "two_wing_pd_notch.toml")
    sc = load_model(spec.model_path)
    doc = {
        "schema_version": 1,
        "name": "two_wing_hold",
        "duration_s": 120.0,
        "reference": {
            "kind": "slew",
            "axis": [0.0, 1.0, 0.2],
            "angle_deg": 2.0,
            "start_s": 5.0,
            "duration_s": 40.0,
            "profile": "bang_bang",
        },
        "disturbance": [{"kind": "constant", "torque_Nm": [2e-5, -1e-5, 1e-5]}],
        "metrics": {"settle_band_deg": 0.02},
    }
    scn = parse_scenario(doc, where="two_wing_hold (test)", orbit=sc.orbit)
    res = fly(spec, scenario=scn)
    m = res.metrics
    # settles within 30 s of the slew's end (the tracking settling time; the settling time
    # from the slew start includes the 40 s slew)
    assert m.tracking_settling_time is not None and m.tracking_settling_time < 30.0
    assert m.settling_time is not None and m.settling_time < 40.0 + 30.0
    assert m.bus.peak < 0.05 * DEG  # tracking error of a 2 deg slew stays tiny
    assert m.drive_torque_peak and max(m.drive_torque_peak.values()) < 5.0


CASES = [(p, s) for p in sorted(DESIGNS.glob("*.toml")) for s in load_design(p).scenario_paths]


@pytest.mark.slow
@pytest.mark.parametrize(
    ("design", "scenario"), CASES, ids=[f"{d.stem}-{s.stem}" for d, s in CASES]
)
def test_design_meets_its_scenario_requirements(design: Path, scenario: Path) -> None:
    spec = load_design(design)
    res = fly(spec, scenario)
    assert res.passed, [c.message for c in res.checks if not c.passed]
    for r in spec.requirements:
        if r.scenario == scenario.stem:
            v = scenario_value(r, res)
            assert (v >= r.limit) if r.sense == "min" else (v <= r.limit), (r.id, v, r.limit)
