"""The integrated closed-loop dynamics: nonlinear plant + wheel friction + hinge-drive loops.

The truth model is :class:`acs.model.nonlinear.NonlinearPlant` with every mode (and its
reaction wheels, if any). Actuator dynamics that act continuously between controller samples
are added around it (see :mod:`acs.hardware.actuators`):

* wheel bearing friction, a function of the wheel speed ``Omega = h / J - a . omega``;
* each hinge drive's inner loop, tracking a commanded angle ``phi_c`` that is carried as an
  extra state (``phi_c' = `` commanded rate, an input).

Augmented state ``x_aug = (x, phi_c)`` (``phi_c`` per driven hinge, in the plant's hinge
order) and input ``w_aug = (T_bus (3), M_extra (nh), T_ext (3), F_ext (3), tau_motor (nw),
phi_c_rate (nd))``. The right-hand side is one casadi ``Function`` around the compiled plant
RHS; its Jacobian is assembled from the plant's exact Jacobian and the input Jacobian by the
chain rule (evaluated only when the integrator relinearises).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from acs.hardware.actuators import ActuatorSet
from acs.memo import Memo
from acs.model.attitude import FloatArray
from acs.model.nonlinear import NonlinearPlant
from acs.sim.plant_dynamics import PlantDynamics


@dataclass(frozen=True, kw_only=True)
class AugmentedLayout:
    """Index bookkeeping of the augmented state ``x_aug = (x, phi_c)`` and input
    ``w_aug = (T_bus (3), M_extra (nh), T_ext (3), F_ext (3), tau_motor (n_wheels),
    phi_c_rate (nd))``: sizes ``nx``, ``nw`` and one slice property per block.

    ``nx_plant`` is the plant's state size, ``nh`` its hinge count, ``n_wheels`` its wheel
    count and ``drive_hinges`` the plant hinge index of each drive, in ``x_aug`` order.
    """

    nx_plant: int
    nh: int
    n_wheels: int
    drive_hinges: tuple[int, ...]  # plant hinge index of each drive, in x_aug order

    @property
    def nd(self) -> int:
        return len(self.drive_hinges)

    @property
    def nx(self) -> int:
        return self.nx_plant + self.nd

    @property
    def nw(self) -> int:
        return 9 + self.nh + self.n_wheels + self.nd

    @property
    def phi_c(self) -> slice:
        return slice(self.nx_plant, self.nx)

    # input slices
    @property
    def T_bus(self) -> slice:
        return slice(0, 3)

    @property
    def M_extra(self) -> slice:
        return slice(3, 3 + self.nh)

    @property
    def T_ext(self) -> slice:
        return slice(3 + self.nh, 6 + self.nh)

    @property
    def F_ext(self) -> slice:
        return slice(6 + self.nh, 9 + self.nh)

    @property
    def tau(self) -> slice:
        return slice(9 + self.nh, 9 + self.nh + self.n_wheels)

    @property
    def phi_c_rate(self) -> slice:
        return slice(9 + self.nh + self.n_wheels, self.nw)


#: the input Jacobian functions, per plant object (:mod:`acs.memo`)
_JW: Memo[ca.Function] = Memo("verify.input_jacobians", maxsize=8)


def _input_jacobian(plant: NonlinearPlant) -> ca.Function:
    """``(x, w) -> (M, d rhs/dw, d kin/dw)``: the plant's input Jacobian ingredients (``M``
    does not depend on ``w``), built once per plant object."""

    def make() -> ca.Function:
        PL = plant.layout
        xs = ca.SX.sym("x", PL.nx)
        ws = ca.SX.sym("w", PL.nw)
        M, rhs = plant.f_mass_rhs(xs, ws)
        kin = plant.f_kin(xs, ws)[0]
        return ca.Function(
            "acs_plant_jw", [xs, ws], [M, ca.jacobian(rhs, ws), ca.jacobian(kin, ws)]
        )

    return _JW.get("jw", make, owner=plant)


class ClosedLoopDynamics:
    """``f(x_aug, w_aug)`` (casadi) and ``jac(x_aug, w_aug)`` (numpy) of the integrated system.

    Parameters
    ----------
    plant
        The nonlinear plant (with the wheel set of ``actuators``, if any).
    dyn
        Its compiled dynamics (:func:`acs.sim.plant_dynamics.plant_dynamics`).
    actuators
        Wheels (friction) and hinge drives.
    """

    def __init__(self, plant: NonlinearPlant, dyn: PlantDynamics, actuators: ActuatorSet) -> None:
        PL = plant.layout
        self.plant = plant
        self.dyn = dyn
        hinge_names = PL.hinge_names
        drives = [(hinge_names.index(d.hinge), d) for d in actuators.drives]
        drives.sort(key=lambda p: p[0])
        self.drives = tuple(d for _, d in drives)
        self.layout = AL = AugmentedLayout(
            nx_plant=PL.nx,
            nh=PL.nh,
            n_wheels=PL.n_wheels,
            drive_hinges=tuple(i for i, _ in drives),
        )
        xa = ca.SX.sym("x_aug", AL.nx)
        wa = ca.SX.sym("w_aug", AL.nw)
        wp = self._plant_input(xa, wa, plant, actuators)
        self.f_input = ca.Function("acs_plant_input", [xa, wa], [wp])
        self.f_input_jac = ca.Function("acs_plant_input_jac", [xa, wa], [ca.jacobian(wp, xa)])
        self.trivial = AL.nd == 0 and (
            actuators.wheels is None
            or (actuators.wheels.viscous == 0.0 and actuators.wheels.coulomb == 0.0)
        )
        xm = ca.MX.sym("x_aug", AL.nx)
        wm = ca.MX.sym("w_aug", AL.nw)
        wp_m = self.f_input(xm, wm)
        #: fast form (calls the compiled plant RHS)
        self.f = ca.Function(
            "acs_closed_loop", [xm, wm], [ca.vertcat(dyn.f(xm[: PL.nx], wp_m), wm[AL.phi_c_rate])]
        )
        #: code-generable form (the plant RHS as a casadi graph)
        self.f_graph = ca.Function(
            "acs_closed_loop_graph",
            [xm, wm],
            [ca.vertcat(dyn.f_graph(xm[: PL.nx], wp_m), wm[AL.phi_c_rate])],
        )
        self._f_jw = _input_jacobian(plant)
        self._nq = 4 + PL.ns

    @staticmethod
    def _plant_input(xa: ca.SX, wa: ca.SX, plant: NonlinearPlant, actuators: ActuatorSet) -> ca.SX:
        PL = plant.layout
        hinges = [p.spec for p in plant.parts if p.spec.hinged]
        M_e = []
        drive_pos = {}
        k = 0
        for i, name in enumerate(PL.hinge_names):
            if actuators.drive(name) is not None:
                drive_pos[i] = k
                k += 1
        n_w = PL.n_wheels
        nh = PL.nh
        phi_c = xa[PL.nx :]
        rates = wa[9 + nh + n_w :]
        for i, name in enumerate(PL.hinge_names):
            m_extra = wa[3 + i]
            drive = actuators.drive(name)
            if drive is None:
                M_e.append(m_extra)
                continue
            app = hinges[i]
            j = drive_pos[i]
            phi = xa[PL.s.start + i]
            phi_dot = xa[PL.u.start + 3 + i]
            m = (
                drive.kp * (phi_c[j] - phi)
                + drive.kd * (rates[j] - phi_dot)
                + app.k_spring * (phi_c[j] - app.phi_ref)
                + app.c_damper * rates[j]
                + m_extra
            )
            M_e.append(ca.fmin(ca.fmax(m, -drive.torque_limit), drive.torque_limit))
        parts = [wa[0:3], *M_e, wa[3 + nh : 9 + nh]]
        wheels = actuators.wheels
        if wheels is not None:
            tau = wa[9 + nh : 9 + nh + n_w]
            h = xa[PL.wheels]
            omega = xa[PL.u.start : PL.u.start + 3]
            speed = h / ca.DM(wheels.J_spin) - ca.DM(wheels.axes).T @ omega
            fric = wheels.viscous * speed + wheels.coulomb * ca.tanh(speed / wheels.coulomb_speed)
            parts.append(tau - fric)
        return ca.vertcat(*parts)

    def plant_input(self, x_aug: FloatArray, w_aug: FloatArray) -> FloatArray:
        """The plant input ``w`` (motor torques after friction, drive torques)."""
        return np.array(self.f_input(x_aug, w_aug)).ravel()

    def jac(self, x_aug: FloatArray, w_aug: FloatArray) -> FloatArray:
        """``d f / d x_aug`` (dense numpy array)."""
        AL = self.layout
        nxp = AL.nx_plant
        x = np.asarray(x_aug[:nxp], dtype=float)
        wp = self.plant_input(x_aug, w_aug)
        J = np.zeros((AL.nx, AL.nx))
        J[:nxp, :nxp] = np.array(self.dyn.jac(x, wp))
        if not self.trivial:
            M, dr, dk = (np.array(a) for a in self._f_jw(x, wp))
            nq = self._nq
            Jw = np.vstack([dk[:nq], np.linalg.solve(M, dr), dk[nq:]])
            G = np.array(self.f_input_jac(x_aug, w_aug))
            J[:nxp, :] += Jw @ G
        return J
