"""Requirement evaluation against closed forms: a three-axis rigid body under PD (phase
margin atan(kd w_c / kp) per axis, infinite gain margins both ways), the worst loop named;
the flexible rule on a phase-stabilised lightly damped mode; unstable loops fail."""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest

from acs.analysis import AnalysisSettings, FeedbackLoop, ModeUncertainty, analyse_loop
from acs.design.spec import Quantity, Requirement
from acs.errors import AcsInputError
from acs.review.requirements import evaluate_loop_requirement
from tests.analysis.loops import J, lightly_damped, rigid_pd_crossover

AXES = ("x", "y", "z")
KP = (4.0, 2.0, 6.0)
KD = (40.0, 30.0, 50.0)


def three_axis(kp=KP, kd=KD) -> FeedbackLoop:  # noqa: ANN001
    A = np.zeros((6, 6))
    B = np.zeros((6, 3))
    for i in range(3):
        A[2 * i, 2 * i + 1] = 1.0
        B[2 * i + 1, i] = 1.0 / J
    outs = [n for a in AXES for n in (f"theta_{a}", f"omega_{a}")]
    P = ct.ss(A, B, np.eye(6), 0, inputs=[f"T_{a}" for a in AXES], outputs=outs, name="rigid3")
    D = np.zeros((3, 6))
    for i in range(3):
        D[i, 2 * i], D[i, 2 * i + 1] = kp[i], kd[i]
    K = ct.ss([], [], [], D, inputs=outs, outputs=[f"T_{a}" for a in AXES], name="pd3")
    return FeedbackLoop(P, K, name="rigid3")


def req(q: Quantity, limit: float, loops=("T_x", "T_y", "T_z"), **params) -> Requirement:  # noqa: ANN001, ANN003
    return Requirement(id="r", quantity=q, limit=limit, loops=tuple(loops), params=params)


@pytest.fixture(scope="module")
def rigid():  # noqa: ANN201
    return analyse_loop(three_axis(), settings=AnalysisSettings(flexible=None))


def test_phase_margin_is_the_worst_axis_closed_form(rigid) -> None:  # noqa: ANN001
    pms = [math.degrees(rigid_pd_crossover(KP[i], KD[i])[1]) for i in range(3)]
    worst = int(np.argmin(pms))
    res = evaluate_loop_requirement(req(Quantity.PHASE_MARGIN_DEG, 30.0), rigid)
    assert res.passed and res.worst == f"T_{AXES[worst]}"
    assert res.value == pytest.approx(pms[worst], abs=1e-6)  # refined crossing: 1e-6 deg
    for item, pm in zip(res.items, pms, strict=True):
        assert item.value == pytest.approx(pm, abs=1e-6)
    high = evaluate_loop_requirement(req(Quantity.PHASE_MARGIN_DEG, pms[worst] + 0.1), rigid)
    assert not high.passed and f"T_{AXES[worst]}" in high.message and ">= " in high.message


def test_gain_margin_both_directions_infinite_for_pd_on_a_double_integrator(rigid) -> None:  # noqa: ANN001
    res = evaluate_loop_requirement(req(Quantity.GAIN_MARGIN_DB, 6.0), rigid)
    assert res.passed and math.isinf(res.value) and res.value > 0


def test_delay_margin_is_pm_over_crossover(rigid) -> None:  # noqa: ANN001
    dm = []
    for i in range(3):
        wc, pm = rigid_pd_crossover(KP[i], KD[i])
        dm.append(pm / wc)
    res = evaluate_loop_requirement(req(Quantity.DELAY_MARGIN_S, 0.1), rigid)
    assert res.value == pytest.approx(min(dm), rel=1e-7)


def test_mimo_uses_the_multiloop_disk_margin(rigid) -> None:  # noqa: ANN001
    """Decoupled axes: the multiloop disk margin is the worst loop-at-a-time one."""
    res = evaluate_loop_requirement(req(Quantity.DISK_MARGIN_DB, 1.0, loops=("mimo",)), rigid)
    lat = evaluate_loop_requirement(req(Quantity.DISK_MARGIN_DB, 1.0), rigid)
    assert res.value == pytest.approx(lat.value, rel=1e-6)
    with pytest.raises(AcsInputError, match="no multiloop form"):
        evaluate_loop_requirement(req(Quantity.DELAY_MARGIN_S, 0.1, loops=("mimo",)), rigid)


def test_unstable_loop_fails_every_loop_requirement() -> None:
    a = analyse_loop(three_axis(kp=(-4.0, 2.0, 6.0)), settings=AnalysisSettings(flexible=None))
    assert not a.stability.stable
    res = evaluate_loop_requirement(req(Quantity.GAIN_MARGIN_DB, 6.0), a)
    assert not res.passed and res.value is None and "unstable" in res.message


def test_flexible_rule_gain_versus_gain_or_phase() -> None:
    """The mode of tests/analysis/loops.lightly_damped peaks above 0 dB inside a local
    crossover pair (PM 172.7 and 113.4 deg nominally): phase-, not gain-stabilised."""
    loop, _, _, _ = lightly_damped()
    unc = ModeUncertainty(freq_uncertainty=0.0)
    a = analyse_loop(loop, settings=AnalysisSettings(flexible=unc))
    flex = {0.0: a.flexible}
    gain = evaluate_loop_requirement(
        req(Quantity.FLEXIBLE_ATTENUATION_DB, 6.0, frequency_dispersion=0.0), a, flex
    )
    assert not gain.passed and "not gain-stabilised" in gain.message
    pm = a.flexible[0].worst_phase_margin_deg
    # the nominal case is docs/analysis.md's 113.398 deg crossing; halving the damping
    # raises the peak and moves the crossings: the worst case is lower
    assert a.flexible[0].nominal.phase_margin_deg == pytest.approx(113.398, abs=1e-3)
    assert pm < 113.398
    ok = req(
        Quantity.FLEXIBLE_ATTENUATION_DB,
        6.0,
        frequency_dispersion=0.0,
        stabilisation="gain_or_phase",
        phase_margin_deg=pm - 1.0,
    )
    assert evaluate_loop_requirement(ok, a, flex).passed
    bad = req(
        Quantity.FLEXIBLE_ATTENUATION_DB,
        6.0,
        frequency_dispersion=0.0,
        stabilisation="gain_or_phase",
        phase_margin_deg=pm + 1.0,
    )
    res = evaluate_loop_requirement(bad, a, flex)
    assert not res.passed and "phase-stabilised" in res.message


def test_over_hinge_angles_takes_the_worst_point(rigid) -> None:  # noqa: ANN001
    """Sweep points count as items: the worst loop at the worst point decides, named."""
    stiff = analyse_loop(three_axis(kp=(4.0, 8.0, 6.0)), settings=AnalysisSettings(flexible=None))
    bad = analyse_loop(three_axis(kp=(-4.0, 2.0, 6.0)), settings=AnalysisSettings(flexible=None))
    r = req(Quantity.PHASE_MARGIN_DEG, 30.0, over="hinge_angles")
    at_design = evaluate_loop_requirement(r, rigid)
    res = evaluate_loop_requirement(r, rigid, over=[("0 deg", rigid), ("90 deg", stiff)])
    pm_stiff = math.degrees(rigid_pd_crossover(8.0, KD[1])[1])
    assert pm_stiff < at_design.value  # a higher kp on T_y lowers its phase margin
    assert res.value == pytest.approx(pm_stiff, abs=1e-6) and res.worst == "T_y at 90 deg"
    assert len(res.items) == 3 + 3 + 3 and res.context == "loop over the hinge angle"
    res = evaluate_loop_requirement(r, rigid, over=[("90 deg", bad)])
    assert not res.passed and res.worst == "90 deg" and "unstable" in res.message
