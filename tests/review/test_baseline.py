"""Baseline comparison semantics: tolerance, sense, caps on infinite margins, missing and new
quantities, unstable loops."""

from __future__ import annotations

import math

from acs.review.baseline import Tolerance, compare


def test_worsening_beyond_tolerance_regresses_within_does_not() -> None:
    old = {"input.T_x.phase_margin_deg": 50.0, "input.T_y.gain_margin_db": 12.0}
    c = compare("d", old, {"input.T_x.phase_margin_deg": 49.2, "input.T_y.gain_margin_db": 12.0})
    assert c.passed and c.compared == 2  # 0.8 deg < 1 deg default
    c = compare("d", old, {"input.T_x.phase_margin_deg": 48.5, "input.T_y.gain_margin_db": 12.0})
    assert not c.passed
    (r,) = c.regressions
    assert r.key == "input.T_x.phase_margin_deg" and r.old == 50.0 and r.new == 48.5
    assert "input.T_x.phase_margin_deg regressed: 50 -> 48.5" in r.message


def test_improvement_is_listed_not_failed() -> None:
    c = compare("d", {"input.T_x.modulus_margin": 0.6}, {"input.T_x.modulus_margin": 0.7})
    assert c.passed and [x.kind for x in c.changes] == ["improved"]


def test_sense_max_for_requirement_values() -> None:
    old, new = {"req.settle": 40.0}, {"req.settle": 45.0}
    senses, quantities = {"req.settle": "max"}, {"req.settle": "settling_time_s"}
    c = compare("d", old, new, senses=senses, quantities=quantities)
    assert not c.passed  # 5 s longer > max(1 s, 5 % of 40 s)
    c = compare("d", old, {"req.settle": 41.5}, senses=senses, quantities=quantities)
    assert c.passed  # within 2 s
    c = compare("d", old, {"req.settle": 30.0}, senses=senses, quantities=quantities)
    assert c.passed and c.changes[0].kind == "improved"


def test_infinite_and_very_large_gain_margins_are_equal() -> None:
    k = "input.T_x.gain_margin_db"
    assert compare("d", {k: math.inf}, {k: 75.0}).passed  # both capped at 60 dB
    assert compare("d", {k: math.inf}, {k: math.inf}).passed
    c = compare("d", {k: math.inf}, {k: 20.0})
    assert not c.passed and "inf -> 20" in c.regressions[0].message


def test_override_tolerance() -> None:
    k = "input.T_x.phase_margin_deg"
    assert not compare("d", {k: 50.0}, {k: 47.0}).passed
    assert compare(
        "d", {k: 50.0}, {k: 47.0}, tolerances={"phase_margin_deg": Tolerance(abs=5.0)}
    ).passed


def test_missing_and_new_quantities_are_listed() -> None:
    c = compare("d", {"flexible.a_q1.attenuation_db": 10.0}, {"flexible.a_q2.attenuation_db": 9.0})
    assert c.passed and {x.kind for x in c.changes} == {"missing", "new"}
    c = compare("d", {"flexible.a_q1.attenuation_db": 10.0}, {}, unstable=True)
    assert not c.passed and "unstable" in c.regressions[0].message


def test_nan_regresses() -> None:
    k = "input.T_x.modulus_margin"
    assert not compare("d", {k: 0.5}, {k: math.nan}).passed
