"""analyse_loop end to end: unstable loops refused, the seed satellite, JSON export."""

from __future__ import annotations

import json

import control as ct
import numpy as np
import pytest

from acs.analysis import AnalysisSettings, FeedbackLoop, LoopPoint, analyse_loop
from acs.model.truncated_model import linear_model
from tests.analysis.loops import rigid_pd
from tests.model.conftest_models import seed_sat

SENSORS = tuple(f"theta_{a}" for a in "xyz") + tuple(f"omega_{a}" for a in "xyz")
TORQUES = ("T_x", "T_y", "T_z")


def test_unstable_closed_loop_says_so_and_gives_no_margins():
    a = analyse_loop(rigid_pd(kp=-1.0))
    assert not a.stability.stable and not a.margins_available
    assert "unstable" in a.message and "no margins" in a.message
    assert a.input is None and a.output is None and a.flexible is None
    assert a.summary() == {}
    doc = json.loads(a.to_json())
    assert doc["stability"]["stable"] is False and doc["input"] is None
    assert len(doc["stability"]["unstable_poles"]) == 1
    with pytest.raises(ValueError, match="unstable"):
        a.at(LoopPoint.OUTPUT)


def seed_pd_loop(delay: float = 0.1) -> FeedbackLoop:
    """Seed satellite (all 27 modes + hinge) with a per-axis PD at 0.3 rad/s, 0.1 s delay."""
    lin, _ = linear_model(seed_sat())
    Jd = np.diag(lin.second_order.M[:3, :3])
    wn = 0.3
    K = ct.ss(
        [],
        [],
        [],
        np.hstack([np.diag(Jd * wn**2), np.diag(2 * 0.7 * Jd * wn)]),
        inputs=list(SENSORS),
        outputs=list(TORQUES),
        name="pd",
    )
    return FeedbackLoop(lin.sys, K, delay=delay, name="seed_pd")


@pytest.fixture(scope="module")
def seed_analysis():
    loop = seed_pd_loop()
    return loop, analyse_loop(loop)


def independent_channel(loop: FeedbackLoop, ch: int, w: np.ndarray) -> np.ndarray:
    """Loop-at-a-time ``l_ch(j w)`` at the plant input without the modal evaluator or the
    loop-at-a-time formula: python-control's direct response of ``K P``, the exact delay
    factor, and ``[(I + L F)^-1 L]_ch,ch`` with ``F`` closing the other channels."""
    KP = ct.ss(loop.controller) * ct.ss(loop.plant)
    L = np.asarray(ct.frequency_response(KP, w).complex).transpose(2, 0, 1)
    L = L * np.exp(-1j * w * loop.delay)[:, None, None]
    F = np.diag([0.0 if i == ch else 1.0 for i in range(3)])
    cl = np.linalg.solve(np.eye(3)[None] + L @ F, L)
    return cl[:, ch, ch]


def test_seed_satellite_margins_agree_with_an_independent_loop(seed_analysis):
    loop, a = seed_analysis
    assert a.stability.stable and a.message == ""
    for j, ch in enumerate(a.input.channels):
        cm = ch.classical
        assert cm.gain_crossings, ch.channel
        v = independent_channel(loop, j, np.array([c.omega for c in cm.gain_crossings]))
        np.testing.assert_allclose(np.abs(v), 1.0, atol=1e-9)
        np.testing.assert_allclose(
            np.degrees(np.angle(v)), [c.phase_deg for c in cm.gain_crossings], atol=1e-6
        )
        v = independent_channel(loop, j, np.array([c.omega for c in cm.phase_crossings]))
        np.testing.assert_allclose(
            20 * np.log10(np.abs(v)), [c.gain_db for c in cm.phase_crossings], atol=1e-7
        )
        assert np.all(np.abs(v.imag) < 1e-7 * np.abs(v)) and np.all(v.real < 0)


def test_seed_satellite_no_crossing_missed_on_a_dense_check(seed_analysis):
    """python-control on 20 000 log points finds no 0 dB crossing the analysis did not list."""
    loop, a = seed_analysis
    w = np.logspace(-3, 2, 20000)
    for j, ch in enumerate(a.input.channels):
        g = np.abs(independent_channel(loop, j, w))
        flips = w[np.flatnonzero(np.diff(np.sign(g - 1.0)) != 0)]
        listed = np.array([c.omega for c in ch.classical.gain_crossings])
        for f in flips:
            assert np.min(np.abs(listed - f) / f) < 1e-3, (ch.channel, f)


def test_seed_satellite_flexible_modes_and_summary(seed_analysis):
    _, a = seed_analysis
    names = [m.mode.name for m in a.flexible]
    assert len(names) == len(set(names)) == len(a.plant_modes)
    low = {m.mode.name: m for m in a.flexible}
    assert low["panel_phi"].kind.value == "gain"  # the damped hinge mode
    assert all(m.kind.value == "gain" for m in a.flexible if m.mode.freq_hz > 5.0)
    for m in a.flexible:
        assert m.attenuation_db == -m.worst_peak_db
        assert m.worst_peak_db >= m.nominal.peak_db
        if m.kind.value == "gain":
            assert m.worst_peak_db < 0.0
    s = a.summary()
    for p in ("input", "output"):
        for q in (
            "gain_margin_db",
            "phase_margin_deg",
            "delay_margin_s",
            "modulus_margin",
            "disk_margin",
            "multiloop_disk_margin",
        ):
            assert np.isfinite(s[f"{p}.{q}"]) or q == "gain_margin_db"
    # Multiloop is never better than the weakest loop-at-a-time disk margin.
    assert s["input.multiloop_disk_margin"] <= s["input.disk_margin"] * (1 + 1e-9)


def test_json_export_is_strict_and_complete(seed_analysis):
    _, a = seed_analysis
    text = a.to_json()
    assert "Infinity" not in text and "NaN" not in text
    doc = json.loads(text)
    assert doc["schema"] == "acs.analysis/1" and doc["kind"] == "LoopAnalysis"
    assert doc["feedback"] == "negative" and doc["input"]["at"] == "input"
    assert "omega" not in doc["input"]  # bulky arrays stay out unless asked for
    ch = doc["input"]["channels"][0]
    assert {"classical", "disk", "bandwidth", "sensitivity_peak"} <= set(ch)
    assert isinstance(doc["stability"]["poles"][0], list)  # complex -> [re, im]
    full = json.loads(a.to_json(arrays=True, indent=None))
    assert len(full["input"]["omega"]) == a.input.omega.size


def test_settings_select_points_and_skip_flexible():
    a = analyse_loop(
        rigid_pd(), settings=AnalysisSettings(points=(LoopPoint.OUTPUT,), flexible=None)
    )
    assert a.input is None and a.output is not None and a.flexible is None
    assert set(a.summary()) == {k for k in a.summary() if k.startswith("output.")}
