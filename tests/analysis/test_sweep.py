"""Robustness sweeps: worst case over a parameter, unstable points, modal dispersion."""

from __future__ import annotations

import numpy as np
import pytest

from acs.analysis import FeedbackLoop, dispersed, margin_sweep
from acs.errors import AcsInputError
from acs.model.truncated_model import linear_model
from tests.analysis.loops import rigid_pd, rigid_pd_crossover
from tests.model.conftest_models import seed_sat


def test_gain_sweep_worst_case_and_unstable_point():
    kps = [1.0, 4.0, 16.0, -1.0]
    sw = margin_sweep(lambda kp: rigid_pd(kp=kp), kps, parameters=("kp",))
    assert sw.unstable == ((-1.0,),)
    assert [p.stable for p in sw.points] == [True, True, True, False]
    for p in sw.points[:3]:
        wc, pm = rigid_pd_crossover(kp=p.values[0])
        assert p.summary["input.phase_margin_deg"] == pytest.approx(np.degrees(pm), rel=1e-10)
        assert p.summary["input.delay_margin_s"] == pytest.approx(pm / wc, rel=1e-10)
    worst = sw.worst_case("input.phase_margin_deg")
    assert worst.value == -np.inf and worst.at == (-1.0,)  # the unstable corner is never hidden
    stable_only = margin_sweep(lambda kp: rigid_pd(kp=kp), kps[:3], parameters=("kp",))
    w = stable_only.worst_case("input.phase_margin_deg")
    assert w.at == (16.0,)  # more stiffness, less phase margin
    assert w.value == pytest.approx(np.degrees(rigid_pd_crossover(kp=16.0)[1]), rel=1e-10)
    vals, q = stable_only.series("input.delay_margin_s")
    assert vals.shape == (3, 1) and np.all(np.diff(q) < 0)
    assert '"worst"' in stable_only.to_json()


def test_sweep_argument_errors():
    with pytest.raises(AcsInputError, match="no parameter values"):
        margin_sweep(lambda kp: rigid_pd(kp=kp), [])
    with pytest.raises(AcsInputError, match="has 2 entries"):
        margin_sweep(lambda kp: rigid_pd(kp=kp), [(1.0, 2.0)], parameters=("kp",))


def test_dispersed_scales_frequencies_and_sets_damping():
    sc = seed_sat()
    d = dispersed(sc, freq_scale=1.2, zeta=0.002, appendages=("panel",))
    np.testing.assert_allclose(
        d.appendage("panel").modes.Omega, 1.2 * sc.appendage("panel").modes.Omega
    )
    assert np.all(d.appendage("panel").modes.zeta == 0.002)
    assert d.appendage("antenna") is sc.appendage("antenna")
    with pytest.raises(AcsInputError, match="no appendage 'boom'"):
        dispersed(sc, appendages=("boom",))
    with pytest.raises(AcsInputError, match="freq_scale"):
        dispersed(sc, freq_scale=0.0)
    h = dispersed(sc, zeta_scale=0.5)
    for name in ("panel", "antenna"):
        np.testing.assert_array_equal(
            h.appendage(name).modes.zeta, 0.5 * sc.appendage(name).modes.zeta
        )
    with pytest.raises(AcsInputError, match="zeta_scale"):
        dispersed(sc, zeta_scale=-1.0)


@pytest.mark.slow
def test_modal_dispersion_and_hinge_angle_sweeps_on_the_seed_satellite():
    from tests.analysis.test_analyse import seed_pd_loop

    K = seed_pd_loop().controller

    def build(scale, zeta):
        lin, _ = linear_model(dispersed(seed_sat(), freq_scale=scale, zeta=zeta))
        return FeedbackLoop(lin.sys, K, delay=0.1)

    sw = margin_sweep(
        build, [(0.8, 0.0025), (1.0, 0.005), (1.2, 0.0025)], parameters=("freq_scale", "zeta")
    )
    assert not sw.unstable and len(sw.points) == 3
    assert sw.worst_case("input.modulus_margin").value == min(
        p.summary["input.modulus_margin"] for p in sw.points
    )

    def at_angle(angle):
        lin, _ = linear_model(seed_sat(), hinge_angles={"panel": angle})
        return FeedbackLoop(lin.sys, K, delay=0.1)

    angles = np.radians([-90.0, 0.0, 90.0])
    hs = margin_sweep(at_angle, angles, parameters=("panel_angle_rad",))
    assert not hs.unstable
    pm = [p.summary["input.phase_margin_deg"] for p in hs.points]
    assert hs.worst_case("input.phase_margin_deg").value == min(pm)
    assert max(pm) - min(pm) > 0.01  # the array orientation matters to the margins
