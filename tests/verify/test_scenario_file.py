"""Scenario files: the bundled examples load; bad input gives clear errors (exit 2 in the CLI)."""

from __future__ import annotations

import numpy as np
import pytest

from acs.errors import AcsInputError
from acs.hardware.actuators import ReactionWheels
from acs.io.scenario_file import ScenarioError, load_scenario, parse_scenario
from acs.verify.reference import LvlhReference, SlewReference
from acs.verify.scenario import Scenario
from acs.verify.simulator import simulate_closed_loop
from tests.verify.conftest import SCENARIOS, pd

BASE = {"schema_version": 1, "name": "t", "duration_s": 10.0}


def parse(extra: dict, orbit=None) -> Scenario:  # noqa: ANN001
    return parse_scenario({**BASE, **extra}, where="s.toml", orbit=orbit)


@pytest.mark.parametrize("name", ["hold_disturbance", "slew_30deg", "nadir_array_tracking"])
def test_bundled_scenarios_load(seed_sat, name: str) -> None:
    scn = load_scenario(SCENARIOS / f"{name}.toml", orbit=seed_sat.orbit)
    assert scn.name == name and scn.controller is not None
    assert isinstance(scn.actuators.torque, ReactionWheels)
    assert scn.warnings == ()


def test_units_converted(seed_sat) -> None:
    scn = load_scenario(SCENARIOS / "slew_30deg.toml", orbit=seed_sat.orbit)
    assert isinstance(scn.reference, SlewReference)
    assert np.linalg.norm(scn.reference.rotation) == pytest.approx(np.deg2rad(30.0))
    nadir = load_scenario(SCENARIOS / "nadir_array_tracking.toml", orbit=seed_sat.orbit)
    assert isinstance(nadir.reference, LvlhReference)
    (prof,) = nadir.hinge_profiles
    assert prof.rate == pytest.approx(seed_sat.orbit.mean_motion)
    assert prof.angle0 == pytest.approx(np.deg2rad(-20.0))
    hold = load_scenario(SCENARIOS / "hold_disturbance.toml", orbit=seed_sat.orbit)
    st = hold.sensors.star_tracker
    assert st.noise[2] == pytest.approx(20.0 * np.pi / 180 / 3600)
    assert hold.sensors.gyro.arw == pytest.approx(0.005 * np.pi / 180 / 60)


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        ({"duraton_s": 1.0}, r"unknown key 'duraton_s' \(did you mean 'duration_s'\?\)"),
        ({"reference": {"kind": "hold", "quaternon": [1, 0, 0, 0]}}, "did you mean 'quaternion'"),
        # The old open-loop names of the initial state (one vocabulary, docs/scenarios.md).
        ({"initial": {"attitude_quat": [1, 0, 0, 0]}}, r"initial.*did you mean 'quaternion'"),
        ({"initial": {"rate_deg_s": [0, 0, 0]}}, "did you mean 'omega_deg_s'"),
        ({"initial": {"hinge_angle_deg": {"panel": 1.0}}}, "did you mean 'hinge_angles_deg'"),
        (
            {
                "reference": {
                    "kind": "slew",
                    "axis": [0, 0, 1],
                    "angle_deg": 30,
                    "duration_s": 5,
                    "profil": "cycloidal",
                }
            },
            "did you mean 'profile'",
        ),
        (
            {
                "actuators": {
                    "wheels": {
                        "layout": "pyramid",
                        "spin_inertia_kgm2": 0.05,
                        "torque_limit_Nm": 0.2,
                        "momentum_limit_Nms": 5,
                        "viscous_Nm_s": 1e-5,
                    }
                }
            },
            r"actuators: unknown key 'wheels.viscous_Nm_s' \(did you mean 'viscous_Nms_per_rad'",
        ),
        ({"sensors": {"gyro": {"arw": 1.0}}}, "sensors: unknown key 'gyro.arw'"),
    ],
)
def test_unknown_keys(extra: dict, match: str) -> None:
    with pytest.raises(ScenarioError, match=match):
        parse(extra)


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        ({"duration_s": -5.0}, r"s.toml: duration_s must be > 0, got -5.0"),
        ({"duration_s": 0}, "duration_s must be > 0"),
        (
            {
                "controller": {
                    "kind": "pd",
                    "bandwidth_hz": 0.03,
                    "damping": 0.7,
                    "sample_period_s": -0.1,
                }
            },
            r"controller: sample_period_s must be > 0, got -0.1",
        ),
        (
            {
                "controller": {
                    "kind": "pd",
                    "bandwidth_hz": 8.0,
                    "damping": 0.7,
                    "sample_period_s": 0.1,
                }
            },
            "below the Nyquist frequency 5 Hz",
        ),
        ({"delay_samples": 1.5}, r"delay_samples must be in \[0, 1\], got 1.5"),
        ({"duration_s": "10"}, "duration_s must be a number, got string '10'"),
        (
            {"reference": {"kind": "slew", "angle_deg": 30, "duration_s": 5}},
            "angle_deg needs an axis",
        ),
        (
            {"reference": {"kind": "slew", "axis": [0, 0, 0], "angle_deg": 30, "duration_s": 5}},
            "axis must be a non-zero vector",
        ),
        ({"reference": {"kind": "lvlh"}}, "needs a model with an \\[orbit\\]"),
        ({"actuators": {"torque": "wheels"}}, "needs an \\[actuators.wheels\\] table"),
        (
            {"actuators": {"drive": {"panel": {"kp_Nm_per_rad": 1.0}}}},
            "actuators: missing required key 'drive.panel.torque_limit_Nm'",
        ),
        (
            {"disturbance": [{"kind": "step", "torque_Nm": [0, 0, 1]}]},
            "a step disturbance needs start_s",
        ),
        (
            {
                "disturbance": [
                    {"kind": "constant", "torque_Nm": [0, 0, 1], "start_s": 5, "end_s": 2}
                ]
            },
            "end_s must be > start_s",
        ),
        ({"integrator": {"max_step_s": -1.0}}, "max_step_s must be > 0"),
        ({"schema_version": 2}, "unsupported schema_version 2"),
    ],
)
def test_bad_values(extra: dict, match: str) -> None:
    with pytest.raises(ScenarioError, match=match):
        parse(extra)


def test_quaternion_normalisation() -> None:
    # Within 1e-9: silently normalised.
    scn = parse({"reference": {"kind": "hold", "quaternion": [1.0, 0, 0, 1e-10]}})
    assert scn.warnings == ()
    # Within 1e-3 (e.g. a 4-digit hand-typed value): normalised with a warning.
    scn = parse({"reference": {"kind": "hold", "quaternion": [0.7071, 0.7071, 0, 0]}})
    assert np.linalg.norm(scn.reference.q) == pytest.approx(1.0, abs=1e-15)
    (w,) = scn.warnings
    assert "reference: quaternion had norm 0.99999" in w and "normalised" in w
    # Beyond: an error echoing the value and the norm.
    with pytest.raises(ScenarioError, match=r"quaternion must be a unit quaternion.*norm 1.41"):
        parse({"initial": {"quaternion": [1, 1, 0, 0]}})


def test_missing_file_and_bad_toml(tmp_path) -> None:
    with pytest.raises(ScenarioError, match="scenario file not found"):
        load_scenario(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("name = \n")
    with pytest.raises(ScenarioError, match="not valid TOML"):
        load_scenario(bad)


def test_references_to_missing_hinges_and_drives(seed_sat, seed_inertia) -> None:
    ctrl = pd(seed_inertia)
    # hinge profile for a hinge that does not exist (did-you-mean)
    scn = parse(
        {
            "hinge_profile": [{"hinge": "panle", "rate_deg_s": 0.1}],
            "actuators": {"drive": {"panel": {"torque_limit_Nm": 5}}},
        }
    )
    with pytest.raises(
        AcsInputError,
        match=r"s.toml: .*no hinged appendage 'panle'.*did you "
        r"mean 'panel'",
    ):
        simulate_closed_loop(seed_sat, scn, ctrl)
    # hinge profile without a drive
    scn = parse({"hinge_profile": [{"hinge": "panel", "rate_deg_s": 0.1}]})
    with pytest.raises(AcsInputError, match=r"needs a drive: add \[actuators.drive.panel\]"):
        simulate_closed_loop(seed_sat, scn, ctrl)
    # a drive for a clamped appendage
    scn = parse({"actuators": {"drive": {"antenna": {"torque_limit_Nm": 5}}}})
    with pytest.raises(AcsInputError, match="no hinged appendage 'antenna'"):
        simulate_closed_loop(seed_sat, scn, ctrl)
    # wheel momentum without wheels
    scn = parse({"initial": {"wheel_momentum_Nms": [1, 2, 3]}})
    with pytest.raises(AcsInputError, match="there are no reaction wheels"):
        simulate_closed_loop(seed_sat, scn, ctrl)
    # modal nodes that do not exist
    scn = parse({"metrics": {"modal_nodes": {"antenna": [999]}}})
    with pytest.raises(AcsInputError, match=r"nodes \[999\] are not in the modal data"):
        simulate_closed_loop(seed_sat, scn, ctrl)
