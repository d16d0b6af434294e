"""The controller interface: discretisation, LinearController, the PD law."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from acs.design.pid import PdGains, pd_controller
from acs.errors import AcsInputError
from acs.hardware.controller import (
    Command,
    Controller,
    Discretisation,
    LinearController,
    Measurement,
    discretise,
    measurement_names,
)


def meas(y: np.ndarray, names: tuple[str, ...]) -> Measurement:
    return Measurement(
        t=0.0,
        names=names,
        y=y,
        q_meas=np.array([1.0, 0, 0, 0]),
        omega_meas=np.zeros(3),
        q_ref=np.array([1.0, 0, 0, 0]),
        hinge_angle=np.zeros(1),
    )


def test_pd_is_a_controller_with_its_statespace() -> None:
    J = np.diag([400.0, 500.0, 300.0])
    c = pd_controller(J, bandwidth_hz=0.05, zeta=0.7, dt=0.1, feedforward=True)
    assert isinstance(c, Controller)
    assert c.dt == 0.1 and c.ss.dt == 0.1 and c.ss.nstates == 0
    Kp, Kd, _ = PdGains.uniform(bandwidth_hz=0.05, zeta=0.7).torque_gains(J)
    wn = 2 * np.pi * 0.05
    np.testing.assert_allclose(Kp, wn**2 * J, rtol=1e-15)
    np.testing.assert_allclose(Kd, 2 * 0.7 * wn * J, rtol=1e-15)
    names = measurement_names(("panel",), 0)
    y = np.zeros(len(names))
    y[0:3] = [0.01, -0.02, 0.03]  # theta
    y[3:6] = [1e-3, 0.0, -2e-3]  # omega
    y[9:12] = [1e-4, 0.0, 0.0]  # alpha_ref
    c.reset()
    cmd = c.step(meas(y, names), 0.0)
    np.testing.assert_allclose(cmd.torque, -Kp @ y[0:3] - Kd @ y[3:6] + J @ y[9:12], rtol=1e-14)
    assert cmd.hinge_torque is None


def test_linear_controller_state_update_and_reset() -> None:
    # A first-order discrete filter on theta_x: x+ = 0.5 x + y, u = x + 2 y on T_x.
    sys = ct.ss([[0.5]], [[1.0]], [[1.0]], [[2.0]], dt=0.1, inputs=["theta_x"], outputs=["T_x"])
    c = LinearController(sys)
    names = measurement_names((), 0)
    y = np.zeros(len(names))
    y[0] = 1.0
    u = [c.step(meas(y, names), 0.1 * k).torque[0] for k in range(3)]
    assert u == [2.0, 3.0, 3.5]
    c.reset()
    assert c.step(meas(y, names), 0.0).torque[0] == 2.0


def test_linear_controller_hinge_output() -> None:
    sys = ct.ss(
        np.zeros((0, 0)),
        np.zeros((0, 1)),
        np.zeros((2, 0)),
        [[1.0], [-3.0]],
        dt=0.1,
        inputs=["panel_phi"],
        outputs=["T_z", "panel_M_e"],
    )
    c = LinearController(sys)
    names = measurement_names(("panel",), 0)
    y = np.zeros(len(names))
    y[names.index("panel_phi")] = 0.5
    cmd = c.step(meas(y, names), 0.0)
    np.testing.assert_array_equal(cmd.torque, [0.0, 0.0, 0.5])
    np.testing.assert_array_equal(cmd.hinge_torque, [-1.5])


def test_linear_controller_public_matrices_state_and_binding() -> None:
    """What the fused loop reads instead of the private attributes: the matrices (read-only,
    equal to the StateSpace's), the state after steps (hand recursion x+ = 0.5 x + y: 1,
    1.5), the binding of inputs and outputs to the measurement and command vectors."""
    sys = ct.ss(
        [[0.5]], [[1.0]], [[1.0], [0.0]], [[2.0], [-3.0]], dt=0.1,
        inputs=["theta_x"], outputs=["T_y", "panel_M_e"],
    )  # fmt: skip
    c = LinearController(sys)
    m = c.matrices
    for got, want in zip((m.A, m.B, m.C, m.D), (sys.A, sys.B, sys.C, sys.D), strict=True):
        np.testing.assert_array_equal(got, want)
        with pytest.raises(ValueError, match="read-only"):
            got[0, 0] = 9.0
    with pytest.raises(AcsInputError, match="check_signals"):
        c.binding  # noqa: B018
    names = measurement_names(("panel",), 0)
    y = np.zeros(len(names))
    y[0] = 1.0
    c.step(meas(y, names), 0.0)
    c.step(meas(y, names), 0.1)
    np.testing.assert_array_equal(c.state, [1.5])
    c.state[0] = 7.0  # a copy: the controller is not changed
    np.testing.assert_array_equal(c.state, [1.5])
    b = c.binding
    np.testing.assert_array_equal(b.inputs, [names.index("theta_x")])
    assert b.torque_rows == ((0, 1),) and b.hinge_rows == ((1, 0),)
    c.restore_state(np.array([4.0]))
    assert c.step(meas(y, names), 0.2).torque[1] == 4.0 + 2.0
    with pytest.raises(AcsInputError, match="size 2"):
        c.restore_state(np.zeros(2))


def test_bad_controllers() -> None:
    with pytest.raises(AcsInputError, match="needs a discrete StateSpace"):
        LinearController(ct.ss([[0.0]], [[1.0]], [[1.0]], [[0.0]]))
    with pytest.raises(AcsInputError, match="sample period must be > 0"):
        pd_controller(np.eye(3), bandwidth_hz=0.1, zeta=0.7, dt=-0.1)
    with pytest.raises(AcsInputError, match="bandwidth_hz must be > 0"):
        pd_controller(np.eye(3), bandwidth_hz=0.0, zeta=0.7, dt=0.1)
    sys = ct.ss(
        np.zeros((0, 0)),
        np.zeros((0, 1)),
        np.zeros((1, 0)),
        [[1.0]],
        dt=0.1,
        inputs=["star_angle"],
        outputs=["T_x"],
    )
    with pytest.raises(AcsInputError, match=r"input\(s\) \['star_angle'\] are not measured"):
        LinearController(sys).check_signals(measurement_names((), 0), ("T_x", "T_y", "T_z"))
    sys = ct.ss(
        np.zeros((0, 0)),
        np.zeros((0, 1)),
        np.zeros((1, 0)),
        [[1.0]],
        dt=0.1,
        inputs=["theta_x"],
        outputs=["wing_M_e"],
    )
    with pytest.raises(AcsInputError, match=r"output\(s\) \['wing_M_e'\] are not commands"):
        LinearController(sys).check_signals(measurement_names((), 0), ("T_x", "T_y", "T_z"))


def test_tustin_prewarp_exact_at_the_frequency() -> None:
    """Tustin with prewarping matches the continuous response exactly at that frequency;
    ZOH is also available; both keep the signal names."""
    w0 = 2 * np.pi * 0.8
    notch = ct.ss(ct.tf([1, 0.02 * w0, w0**2], [1, 1.2 * w0, w0**2]))
    notch = ct.ss(notch.A, notch.B, notch.C, notch.D, inputs=["theta_x"], outputs=["T_x"])
    dt = 0.1
    d = discretise(notch, dt, method=Discretisation.TUSTIN, prewarp_hz=1.3)
    w = 2 * np.pi * 1.3
    np.testing.assert_allclose(d(np.exp(1j * w * dt)), notch(1j * w), rtol=1e-10)
    assert list(d.input_labels) == ["theta_x"] and d.dt == dt
    z = discretise(notch, dt, method=Discretisation.ZOH)
    np.testing.assert_allclose(z(1.0), notch(0.0), rtol=1e-12)  # ZOH keeps the DC gain
    c = LinearController.from_continuous(notch, dt, prewarp_hz=1.3)
    assert c.discretisation is Discretisation.TUSTIN and c.ss.dt == dt
    with pytest.raises(AcsInputError, match="Nyquist"):
        discretise(notch, dt, prewarp_hz=6.0)
    with pytest.raises(AcsInputError, match="continuous-time"):
        discretise(d, dt)


def test_command_dataclass() -> None:
    c = Command(torque=np.zeros(3))
    with pytest.raises(AttributeError):
        c.torque = np.ones(3)  # type: ignore[misc]
