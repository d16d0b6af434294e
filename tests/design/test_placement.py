"""Automatic notch placement at the coupled flexible modes of the truncated seed satellite."""

from __future__ import annotations

import math

import numpy as np
import pytest

from acs.design.filters import FilterChain, butterworth_rolloff
from acs.design.pid import PdGains, rigid_margins
from acs.design.placement import ModalLoop, ModeAction, NotchPolicy, place_notches
from acs.design.synthesis_model import OMEGA, THETA, TORQUE

DT, TAU = 0.1, 0.02


def _place(plant, bw: float, policy: NotchPolicy, roll: float = 0.45):  # noqa: ANN001, ANN202
    g = PdGains.uniform(bandwidth_hz=bw, zeta=0.8)
    chain = FilterChain(sections=butterworth_rolloff(roll))
    fc = rigid_margins(g, 0, filters=chain, dt=DT, delay=TAU).crossover_hz
    pl = place_notches(
        plant,
        g,
        base=(chain,) * 3,
        J_dec=plant.J,
        dt=DT,
        delay=TAU,
        crossover_hz=fc,
        policy=policy,
    )
    return g, pl, fc


def test_every_notched_mode_is_gain_stabilised_over_the_band(seed_plant) -> None:  # noqa: ANN001
    policy = NotchPolicy(margin_db=6.5, depth_db=30.0, min_participation=1e-3)
    g, pl, fc = _place(seed_plant, 0.025, policy)
    notched = {(t.mode + 1, "xyz"[t.axis]) for t in pl.treatments if t.action is ModeAction.NOTCHED}
    # The antenna bending about y (mode 5, 0.835 Hz), the panel bending (mode 7, 1.49 Hz)
    # about x and mode 6 (1.08 Hz) about z need notches at this bandwidth.
    assert {(5, "y"), (7, "x"), (6, "z")} <= notched
    for t in pl.treatments:
        if t.action in (ModeAction.NOTCHED, ModeAction.GAIN_STABLE):
            assert t.peak_db <= -policy.margin_db + 1e-9
    for mode, ax in notched:
        (n,) = [s for s in pl.chains["xyz".index(ax)].notches if s.label == f"mode {mode}"]
        f = seed_plant.modes.freq_hz[mode - 1]
        lo, hi = n.band_hz(1.0)  # the notch attenuates >= 1 dB over the whole +-20 % band
        assert lo <= f * 0.8 * (1 + 1e-12) and hi >= f * 1.2 * (1 - 1e-12)
        assert abs(n.phase_deg(fc)) < 15.0  # its phase cost at crossover stays moderate


def test_modal_loop_against_the_state_space_loop(seed_plant) -> None:  # noqa: ANN001
    """Loop-at-a-time (others closed) from the modal form vs the truncated state-space plant,
    near the 0.835 Hz mode on y: within 0.5 dB (the modal form takes the coupled damping as
    modal)."""
    p = seed_plant
    g = PdGains.uniform(bandwidth_hz=0.03, zeta=0.8)
    chains = (FilterChain(sections=butterworth_rolloff(0.45)),) * 3
    loop = ModalLoop(p, g, J_dec=p.J, dt=DT, delay=TAU)
    k = 4  # mode 5
    w = 2 * math.pi * p.modes.freq_hz[k] * np.linspace(0.97, 1.03, 301)
    l_modal = np.abs(loop.loop_at_a_time(loop.matrix(w, chains), 1))
    A, B = p.A, p.input_matrix(TORQUE)
    C, _ = p.output_matrix(THETA + OMEGA)
    wn, z = np.array(g.omega_n), np.array(g.zeta)
    M = np.zeros((w.size, 3, 3), dtype=complex)
    for i, wi in enumerate(w):
        s = 1j * wi
        G = C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, B)
        a = np.diag(wn**2) @ G[:3] + np.diag(2 * z * wn) @ G[3:]
        F = np.array([ch.discrete_response(np.array([wi / (2 * math.pi)]), DT)[0] for ch in chains])
        M[i] = np.diag(F) @ p.J @ a * np.exp(-s * (TAU + DT / 2))
    l_exact = np.abs(ModalLoop.loop_at_a_time(M, 1))
    assert 20 * np.log10(l_modal.max()) == pytest.approx(20 * np.log10(l_exact.max()), abs=0.5)


def test_modes_near_crossover_are_left_to_phase_stabilisation(seed_plant) -> None:  # noqa: ANN001
    policy = NotchPolicy(min_freq_ratio=5.0, min_participation=1e-3)
    _, pl, fc = _place(seed_plant, 0.1, policy)  # crossover ~0.17 Hz: 5 fc > 0.835 (1 - 0.2)
    t = [t for t in pl.treatments if t.mode == 4 and t.axis == 1][0]
    assert t.action is ModeAction.PHASE
    assert 5 * fc > 0.8 * t.freq_hz


def test_no_notches_needed_at_low_bandwidth(seed_plant) -> None:  # noqa: ANN001
    _, pl, _ = _place(seed_plant, 0.005, NotchPolicy(min_participation=1e-3), roll=0.3)
    assert all(len(c.notches) == 0 for c in pl.chains)
    assert all(t.action is ModeAction.GAIN_STABLE for t in pl.treatments)
