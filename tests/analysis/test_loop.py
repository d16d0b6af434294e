"""FeedbackLoop: signal matching, sign convention, sampling, delay, closed-loop poles."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from acs.analysis import Feedback, FeedbackLoop, LoopPoint
from acs.errors import AcsInputError
from tests.analysis.loops import KD, KP, J, rigid_pd, siso


def three_axis():
    """Three coupled rigid axes with PD, the controller's channels in another order."""
    Jm = np.array([[300.0, 10.0, -5.0], [10.0, 350.0, 8.0], [-5.0, 8.0, 250.0]])
    Ji = np.linalg.inv(Jm)
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [np.zeros((3, 6))]])
    B = np.vstack([np.zeros((3, 3)), Ji])
    names = [f"theta_{a}" for a in "xyz"] + [f"omega_{a}" for a in "xyz"]
    P = ct.ss(A, B, np.eye(6), 0, inputs=["T_x", "T_y", "T_z"], outputs=names, name="rigid3")
    order = [2, 0, 1]
    kp, kd = np.diag([3.0, 4.0, 5.0]), np.diag([30.0, 35.0, 40.0])
    K = ct.ss(
        [],
        [],
        [],
        np.hstack([kp, kd])[order],
        inputs=names,
        outputs=[f"T_{'xyz'[i]}" for i in order],
        name="pd3",
    )
    return P, K


def test_loop_at_a_time_equals_closing_the_other_loops_in_python_control():
    P, K = three_axis()
    loop = FeedbackLoop(P, K)
    assert loop.actuators == ("T_z", "T_x", "T_y")
    Lss = ct.ss(K) * ct.ss(P.A, P.B[:, [2, 0, 1]], P.C, P.D[:, [2, 0, 1]])  # K P, inputs reordered
    w = np.logspace(-2, 1, 40)
    for ch in range(3):
        F = np.diag([0.0 if i == ch else 1.0 for i in range(3)])
        cl = ct.feedback(Lss, ct.ss([], [], [], F), sign=-1)  # other channels closed
        ref = np.asarray(ct.frequency_response(cl[ch, ch], w).complex).ravel()
        # cl: y = L e with e = v - F y (the other channels closed); entry (ch, ch) is l_ch.
        np.testing.assert_allclose(loop.channel_response(w, LoopPoint.INPUT, ch), ref, rtol=1e-10)


def test_positive_feedback_convention_gives_the_same_loop():
    P, K = three_axis()
    neg = FeedbackLoop(P, K)
    pos = FeedbackLoop(
        P,
        ct.ss(K.A, K.B, K.C, -np.asarray(K.D), inputs=K.input_labels, outputs=K.output_labels),
        feedback=Feedback.POSITIVE,
    )
    w = np.logspace(-2, 1, 20)
    for at in LoopPoint:
        np.testing.assert_allclose(neg.loop_response(w, at), pos.loop_response(w, at), rtol=1e-14)
    np.testing.assert_allclose(
        np.sort_complex(neg.closed_loop_poles()),
        np.sort_complex(pos.closed_loop_poles()),
        rtol=1e-10,
    )


def test_closed_loop_poles_match_python_control_feedback():
    loop = rigid_pd()
    want = ct.feedback(ct.ss(loop.plant), ct.ss(loop.controller)).poles()
    np.testing.assert_allclose(
        np.sort_complex(loop.closed_loop_poles()), np.sort_complex(want), rtol=1e-12
    )
    # s^2 J + kd s + kp
    np.testing.assert_allclose(
        np.sort_complex(loop.closed_loop_poles()),
        np.sort_complex(np.roots([J, KD, KP])),
        rtol=1e-12,
    )


def test_continuous_delay_poles_use_pade_and_responses_are_exact():
    loop = rigid_pd(delay=0.5)
    st = loop.stability()
    assert st.delay_model == "pade8" and len(st.poles) == 2 + 8
    w = np.array([0.1, 1.0, 10.0])
    ratio = loop.loop_response(w, LoopPoint.INPUT) / rigid_pd().loop_response(w, LoopPoint.INPUT)
    np.testing.assert_allclose(ratio[:, 0, 0], np.exp(-0.5j * w), rtol=1e-14)


def test_sampled_delay_is_exact_in_samples():
    loop = siso(ct.tf([0.5], [1.0, -1.0], 0.1), delay=0.2)
    st = loop.stability()
    assert st.discrete and st.delay_model == "exact" and len(st.poles) == 3
    # z^3 - z^2 + 0.5 = 0
    np.testing.assert_allclose(
        np.sort_complex(np.array(st.poles)), np.sort_complex(np.roots([1, -1, 0, 0.5])), rtol=1e-12
    )


def test_unstable_and_marginal_loops_are_flagged():
    assert not rigid_pd(kp=-1.0).stability().stable
    st = rigid_pd(kp=0.0).stability()  # a pole at s = 0: marginal counts as not stable
    assert not st.stable and any(abs(p) < 1e-12 for p in st.unstable_poles)


@pytest.mark.parametrize(
    "kwargs, msg",
    [
        ({"actuators": ("T_q",)}, "no input 'T_q'"),
        ({"sensors": ("theta_x", "phi")}, "no output 'phi'"),
        ({"sensors": ("theta_x",)}, "has 2 inputs"),
        ({"delay": -1.0}, "delay must be >= 0"),
        ({"pade_order": 0}, "pade_order"),
    ],
)
def test_bad_loop_definitions(kwargs, msg):
    loop = rigid_pd()
    with pytest.raises(AcsInputError, match=msg):
        FeedbackLoop(loop.plant, loop.controller, **kwargs)


def test_timebase_errors():
    loop = rigid_pd()
    Pd = ct.sample_system(loop.plant, 0.1)
    with pytest.raises(AcsInputError, match="discretise the controller"):
        FeedbackLoop(Pd, loop.controller)
    Kd = ct.ss([], [], [], [[KP, KD]], 0.2, inputs=["theta_x", "omega_x"], outputs=["T_x"])
    with pytest.raises(AcsInputError, match="differs"):
        FeedbackLoop(Pd, Kd)
    Kd1 = ct.ss([], [], [], [[KP, KD]], 0.1, inputs=["theta_x", "omega_x"], outputs=["T_x"])
    with pytest.raises(AcsInputError, match="multiple of the period"):
        FeedbackLoop(Pd, Kd1, delay=0.05)  # a discrete plant cannot take a fractional delay
    FeedbackLoop(loop.plant, Kd, delay=0.05)  # the continuous plant is sampled with it exactly
    with pytest.raises(AcsInputError, match="StateSpace"):
        FeedbackLoop(ct.tf(1, [1, 0]), loop.controller)  # type: ignore[arg-type]
    with pytest.raises(AcsInputError, match="channel must be"):
        loop.channel_response(np.array([1.0]), LoopPoint.INPUT, 3)
