"""Scenario requirements on the step quantities: settling time (from the manoeuvre start, on
the error to the final target), tracking settling time (from the reference end, on the
tracking error), rise time, peak time, overshoot.

Oracle: a brute-force recomputation from the flight's own time series in another formulation
— the angle of ``q_f^-1 q`` from the quaternion dot product, ``2 acos |q_f . q|``, instead of
the rotation vector, and a plain backwards scan over the samples.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from acs.design.controller_design import design
from acs.design.pid import pd_controller
from acs.design.spec import Quantity, Requirement
from acs.errors import AcsInputError
from acs.io.design_file import load_design
from acs.io.model_file import load_model
from acs.io.scenario_file import load_scenario, parse_scenario
from acs.model.spec import Bus, Spacecraft
from acs.review import review
from acs.review.requirements import UNITS, evaluate_scenario_requirement, scenario_value
from acs.verify.result import SimulationResult
from acs.verify.simulator import simulate_closed_loop

ROOT = Path(__file__).resolve().parents[2]
DESIGNS = ROOT / "designs"
DEG = math.pi / 180.0


def angle_to(q_f: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Angle (rad) of ``q_f^-1 q`` per row: ``2 acos |q_f . q|`` (``q_f`` (4,) or (n, 4)).

    Round-off: the dot product carries ~eps, so the angle is off by ~2 eps / sin(angle/2)
    (5e-13 rad at 0.05 deg, 3e-10 rad at 1e-4 deg: far below any band here), and by at most
    2 sqrt(2 eps) = 4.2e-8 rad as the angle goes to 0."""
    dot = np.abs(np.sum(np.atleast_2d(q_f) * q, axis=1))
    return 2.0 * np.arccos(np.minimum(dot, 1.0))


def brute_settling(t: np.ndarray, angle: np.ndarray, band: float, start: float) -> float:
    """First sample after the last one at ``t >= start`` outside ``band``, minus ``start``."""
    for k in range(t.size - 1, -1, -1):
        if t[k] >= start - 1e-9 and angle[k] > band:
            return math.inf if k == t.size - 1 else float(t[k + 1] - start)
    return 0.0


def quats(res: SimulationResult) -> tuple[np.ndarray, np.ndarray]:
    q = np.column_stack([res.column(f"quat_{c}") for c in "wxyz"])
    q_ref = np.column_stack([res.column(f"quat_ref_{c}") for c in "wxyz"])
    return q, q_ref


def requirement(q: Quantity, **params: float) -> Requirement:
    return Requirement(id="r", quantity=q, limit=1e9, scenario="s", params=params)


def test_every_quantity_has_a_unit() -> None:
    assert set(UNITS) == set(Quantity)
    for q in (Quantity.TRACKING_SETTLING_TIME_S, Quantity.RISE_TIME_S, Quantity.PEAK_TIME_S):
        assert q.context == "scenario" and q.sense == "max" and UNITS[q] == "s"


@pytest.fixture(scope="module")
def rigid_slew() -> tuple[SimulationResult, np.ndarray]:
    """A 10 deg bang-bang slew in 20 s from t = 5 s of a rigid body under PD with inertia
    feedforward at 10 Hz (ideal torque, perfect sensors); returns the flight and the
    target quaternion."""
    J = np.diag([300.0, 400.0, 500.0])
    sc = Spacecraft(name="rigid", bus=Bus(mass=100.0, J=J), appendages=())
    doc = {
        "schema_version": 1,
        "name": "s",
        "duration_s": 80.0,
        "reference": {
            "kind": "slew",
            "axis": [0.3, -0.2, 1.0],
            "angle_deg": 10.0,
            "start_s": 5.0,
            "duration_s": 20.0,
            "profile": "bang_bang",
        },
        "actuators": {"torque": "ideal"},
        "metrics": {"settle_band_deg": 0.01},
    }
    scn = parse_scenario(doc, where="s (test)")
    ctrl = pd_controller(J, bandwidth_hz=0.05, zeta=0.7, dt=0.1, feedforward=True)
    res = simulate_closed_loop(sc, scn, ctrl)
    return res, scn.reference.q_target


@pytest.mark.parametrize("band_deg", [None, 0.01, 0.001, 1e-4])
def test_settling_requirements_equal_the_brute_force(rigid_slew, band_deg) -> None:  # noqa: ANN001
    res, q_f = rigid_slew
    m = res.metrics
    q, q_ref = quats(res)
    band = (m.settle_band if band_deg is None else band_deg * DEG) or 0.0
    params = {} if band_deg is None else {"band_deg": band_deg}
    st = scenario_value(requirement(Quantity.SETTLING_TIME_S, **params), res)
    tr = scenario_value(requirement(Quantity.TRACKING_SETTLING_TIME_S, **params), res)
    assert st == brute_settling(res.t, angle_to(q_f, q), band, 5.0)
    assert tr == brute_settling(res.t, angle_to(q_ref, q), band, 25.0)
    # the error to the target is the slew angle until the slew starts, and the tracking
    # error once it has ended: at the same band the settling from the start cannot be
    # shorter than the profile's time left above the band
    assert math.isinf(st) or st > 15.0
    if band_deg is None:
        assert (st, tr) == (m.settling_time, m.tracking_settling_time)


def test_target_error_columns_are_the_error_to_the_final_target(rigid_slew) -> None:  # noqa: ANN001
    res, q_f = rigid_slew
    q, _ = quats(res)
    norm = np.linalg.norm(res.columns("target_error_")[:, :3], axis=1)
    # rotation vector vs acos of the dot product: 5e-8 rad (acos round-off near 0, above)
    assert np.max(np.abs(norm - angle_to(q_f, q))) < 5e-8
    assert np.array_equal(norm, res.column("target_error"))
    before = res.t < 5.0
    assert np.allclose(norm[before], 10.0 * DEG, rtol=0, atol=1e-12)
    after = res.t > 25.0 + 1e-9  # after the slew the reference is the target
    theta = np.linalg.norm(res.columns("theta_")[:, :3], axis=1)
    assert np.max(np.abs(norm[after] - theta[after])) < 1e-12


def test_rise_peak_overshoot_requirements(rigid_slew) -> None:  # noqa: ANN001
    """stepinfo on the response along the slew axis, ``y = A + e_f . a``, recomputed from the
    quaternions: ``e_f . a`` is the signed angle about the axis to first order; here the
    error stays within 0.1 deg of the axis, so the recomputation uses the rotation vector of
    ``q_f^-1 q`` from its own formula (vector part times angle / sin(angle/2))."""
    res, q_f = rigid_slew
    m = res.metrics
    q, _ = quats(res)
    qf_inv = q_f * np.array([1.0, -1.0, -1.0, -1.0])
    w = qf_inv[0] * q[:, 0] - qf_inv[1:] @ q[:, 1:].T
    v = (
        qf_inv[0] * q[:, 1:]
        + np.outer(q[:, 0], qf_inv[1:])
        + np.cross(np.broadcast_to(qf_inv[1:], q[:, 1:].shape), q[:, 1:])
    )
    v = v * np.sign(w)[:, None]
    s = np.linalg.norm(v, axis=1)
    ang = 2 * np.arctan2(s, np.abs(w))
    e_f = v * (ang / s)[:, None]
    axis = np.array(m.manoeuvre_axis)
    A = m.manoeuvre_angle
    sel = res.t >= 5.0 - 1e-9
    ts, y = res.t[sel], A + e_f[sel] @ axis
    assert y[0] == pytest.approx(0.0, abs=1e-12)
    over = scenario_value(requirement(Quantity.OVERSHOOT_PERCENT), res)
    rise = scenario_value(requirement(Quantity.RISE_TIME_S), res)
    peak = scenario_value(requirement(Quantity.PEAK_TIME_S), res)
    assert over == pytest.approx(100 * max(0.0, (y.max() - A) / A), abs=1e-9)
    i10 = next(i for i in range(y.size) if y[i] >= 0.1 * A)
    i90 = next(i for i in range(y.size) if y[i] >= 0.9 * A)
    assert rise == pytest.approx(ts[i90] - ts[i10], abs=1e-9)
    assert peak == pytest.approx(ts[int(np.argmax(np.abs(y)))] - 5.0, abs=1e-9)
    # the 10-90 % rise of a bang-bang profile: s = 2 tau^2 up to the half, so
    # 2 * (1 - 2 sqrt(0.1 / 2)) of the 20 s duration, the loop tracking it closely
    assert rise == pytest.approx(20.0 * (1 - 2 * math.sqrt(0.05)), abs=0.3)
    r = Requirement(id="rise", quantity=Quantity.RISE_TIME_S, limit=5.0, scenario="s")
    out = evaluate_scenario_requirement(r, res)
    assert not out.passed and out.unit == "s" and "rise_time_s" in out.message


def test_design_file_accepts_the_step_quantities(tmp_path: Path) -> None:
    """The design-file validator takes the new quantities with the settling parameters."""
    text = (DESIGNS / "seed_pd_notch.toml").read_text()
    text = text.replace('model = "../models/', f'model = "{(ROOT / "models").as_posix()}/')
    text = text.replace('"scenarios/', f'"{(DESIGNS / "scenarios").as_posix()}/')
    text += """
[[requirement]]
id = "slew-tracking"
quantity = "tracking_settling_time_s"
max = 30.0
scenario = "slew_30deg"
band_deg = 0.01

[[requirement]]
id = "slew-rise"
quantity = "rise_time_s"
max = 80.0
scenario = "slew_30deg"

[[requirement]]
id = "slew-peak"
quantity = "peak_time_s"
max = 200.0
scenario = "slew_30deg"
"""
    p = tmp_path / "d.toml"
    p.write_text(text)
    spec = load_design(p)
    got = {r.id: r for r in spec.requirements}
    assert got["slew-tracking"].quantity is Quantity.TRACKING_SETTLING_TIME_S
    assert got["slew-tracking"].params["band_deg"] == pytest.approx(0.01)
    assert got["slew-rise"].quantity is Quantity.RISE_TIME_S
    assert got["slew-peak"].quantity is Quantity.PEAK_TIME_S


def test_seed_pd_notch_slew_settling_is_nonzero_and_the_brute_force() -> None:
    """The bundled ``slew-settling`` requirement (band 0.05 deg) on the seed PD + notch design
    flying ``slew_30deg`` (90 s bang-bang slew from t = 5 s): a non-zero settling time, equal
    to the brute-force recomputation from the flight's quaternions; the old tracking metric
    under its own name, recomputed likewise."""
    spec = load_design(DESIGNS / "seed_pd_notch.toml")
    sc = load_model(spec.model_path)
    scn = load_scenario(DESIGNS / "scenarios" / "slew_30deg.toml", orbit=sc.orbit)
    res = review.fly(design(spec, sc), sc, scn)
    r = next(r for r in spec.requirements if r.id == "slew-settling")
    band = float(r.params["band_deg"]) * DEG
    q, q_ref = quats(res)
    v = scenario_value(r, res)
    assert v > 0.0
    assert v == brute_settling(res.t, angle_to(scn.reference.q_target, q), band, 5.0)
    # the bang-bang profile is within the band of its target only in its last
    # sqrt(2 band / a) s, a = 4 A / T^2: the settling time cannot be shorter than the rest
    a = 4 * 30.0 * DEG / 90.0**2
    assert v >= 90.0 - math.sqrt(2 * band / a) - 0.1
    rt = Requirement(
        id="t", quantity=Quantity.TRACKING_SETTLING_TIME_S, limit=60.0, scenario=r.scenario,
        params=dict(r.params),
    )  # fmt: skip
    assert scenario_value(rt, res) == brute_settling(res.t, angle_to(q_ref, q), band, 95.0)


def test_step_quantities_need_a_manoeuvre() -> None:
    """A hold without an initial error has no manoeuvre: rise and peak time requirements are
    refused with the requirement named; settling is not evaluated without a band."""
    J = 300.0 * np.eye(3)
    sc = Spacecraft(name="rigid", bus=Bus(mass=100.0, J=J), appendages=())
    doc = {"schema_version": 1, "name": "s", "duration_s": 5.0, "reference": {"kind": "hold"},
           "actuators": {"torque": "ideal"}}  # fmt: skip
    res = simulate_closed_loop(
        sc,
        parse_scenario(doc, where="s (test)"),
        pd_controller(J, bandwidth_hz=0.05, zeta=0.7, dt=0.1),
    )
    m = res.metrics
    assert m.manoeuvre_axis is None and m.settle_band is None
    assert (m.settling_time, m.overshoot, m.rise_time, m.peak_time) == (None,) * 4
    for q in (Quantity.RISE_TIME_S, Quantity.PEAK_TIME_S):
        with pytest.raises(AcsInputError, match=f"requirement 'r': {q.key} needs a manoeuvre"):
            scenario_value(requirement(q), res)
    assert math.isinf(scenario_value(requirement(Quantity.SETTLING_TIME_S), res))
    assert scenario_value(requirement(Quantity.SETTLING_TIME_S, band_deg=0.01), res) == 0.0
