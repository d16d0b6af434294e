"""Nonlinear equations of motion (docs/dynamics.md §4) as casadi expressions.

Formulation. With shape coordinates ``s = (phi_1..phi_h, q_1..q_a)`` (hinge angles, then the
modal coordinates of every appendage in model order) and speeds ``u = (omega, s_dot)``
(``omega`` the absolute bus rate in bus axes), the kinetic energy of the system relative to
its centre of mass is ``T = 1/2 u^T M(s) u``. ``M`` is the Schur complement
``M_rr - B^T B / m`` of the mass matrix in ``(v, u)`` (docs/dynamics.md §4, translation eliminated);
with the small-appendage-mass option it is ``M_rr`` (everything about the bus centre of
mass). The equations are the Euler–Poincaré/Lagrange equations of that reduced system::

    M(s) u_dot = [-omega x p_w ; dT/ds] - (dM/dt) u + Q - [0 ; dV/ds],   p = M u

with ``V`` the elastic, hinge-spring and gravity-gradient potential and ``Q`` the
generalised forces (bus and external torques, hinge motor torque, damping). The gravity
field is expanded to first order about the system centre of mass (dynamics.md §4), which gives the
gravity-gradient torque ``3 mu/R^3 R x J_c R`` and the potential
``mu/(2R^3) (3 R^T J_c(s) R - tr J_c(s))`` whose ``s``-gradient is the hinge and modal
gravity-gradient load. ``M`` is assembled from the modal invariants only, so one evaluation
costs the same whatever the node count. ``dT/ds``, ``(dM/dt) u`` and the shape loads of the
gravity gradient and the external force are written in closed form per appendage
(:mod:`acs.model.speed_terms`, about a third of the operations); ``ad_reference=True``
builds them instead by casadi's automatic differentiation of ``M(s)`` (the reference the
closed form is tested against).

State vector ``x = (quat, s, u, R, V)``: ``quat`` the unit quaternion ``q_IB`` scalar first
(``v_I = C(quat) v_B``), ``R, V`` the inertial position and velocity of the system centre of
mass (zero and frozen when the model has no orbit). Inputs ``w = (T_bus, M_e, T_ext, F_ext)``:
bus control torque (bus axes), hinge motor torques, external torque on the bus, external force
on the bus at the bus centre of mass (bus axes; a force at point ``r`` is this force plus the
torque ``r x F``).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from acs.errors import ModelError
from acs.model.invariants import ModalInvariants, checked_invariants
from acs.model.options import Formulation
from acs.model.spec import Appendage, Spacecraft
from acs.model.speed_terms import (
    AppendageConstants,
    AppendageState,
    external_force_shape_load,
    gravity_gradient_shape_load,
    hinge_dcm,
    speed_terms,
)


@dataclass(frozen=True)
class WheelSet:
    """Reaction wheels: unit spin axes (3 x n, bus axes) and spin-axis inertias (n,), kg m^2.

    The bus inertia of the model includes the wheels; the plant removes their spin-axis
    inertia from it and carries each wheel's absolute spin momentum ``h_i`` (N m s) as a
    state, ``h_i' = tau_i`` (motor torque on the wheel), reaction ``-A tau - omega x A h``
    on the bus.
    """

    axes: np.ndarray
    J_spin: np.ndarray

    def __post_init__(self) -> None:
        A = np.asarray(self.axes, dtype=float)
        J = np.asarray(self.J_spin, dtype=float).reshape(-1)
        if A.ndim != 2 or A.shape[0] != 3 or A.shape[1] != J.size or J.size == 0:
            raise ModelError(f"wheel axes must be 3 x n with n inertias, got {A.shape}, {J.shape}")
        if np.any(~np.isfinite(J)) or np.any(J <= 0):
            raise ModelError(f"wheel spin inertias must be > 0, got {J.tolist()}")
        norms = np.linalg.norm(A, axis=0)
        if np.any(norms < 1e-12):
            raise ModelError("wheel axes must be non-zero vectors")
        object.__setattr__(self, "axes", A / norms)
        object.__setattr__(self, "J_spin", J)

    @property
    def n(self) -> int:
        return int(self.J_spin.size)

    def spin_inertia_matrix(self) -> np.ndarray:
        """``sum J_i a_i a_i^T`` (bus axes)."""
        return (self.axes * self.J_spin) @ self.axes.T


@dataclass(frozen=True)
class Layout:
    """Index bookkeeping of the nonlinear state and input vectors."""

    hinge_names: tuple[str, ...]
    appendage_names: tuple[str, ...]
    n_modes: tuple[int, ...]
    n_wheels: int = 0

    @property
    def nh(self) -> int:
        return len(self.hinge_names)

    @property
    def ns(self) -> int:
        return self.nh + sum(self.n_modes)

    @property
    def nu(self) -> int:
        return 3 + self.ns

    @property
    def nx(self) -> int:
        return 4 + self.ns + self.nu + 6 + self.n_wheels

    @property
    def nw(self) -> int:
        return 3 + self.nh + 6 + self.n_wheels

    def modal_slice(self, k: int) -> slice:
        """Slice of appendage ``k``'s modal coordinates inside ``s``."""
        start = self.nh + sum(self.n_modes[:k])
        return slice(start, start + self.n_modes[k])

    # Slices into x.
    @property
    def quat(self) -> slice:
        return slice(0, 4)

    @property
    def s(self) -> slice:
        return slice(4, 4 + self.ns)

    @property
    def u(self) -> slice:
        return slice(4 + self.ns, 4 + self.ns + self.nu)

    @property
    def orbit(self) -> slice:
        start = 4 + self.ns + self.nu
        return slice(start, start + 6)

    @property
    def wheels(self) -> slice:
        """Wheel absolute spin momenta inside x (and wheel motor torques: ``w[-n_wheels:]``)."""
        return slice(self.nx - self.n_wheels, self.nx)

    def state_names(self) -> list[str]:
        s_names = [f"{h}_phi" for h in self.hinge_names] + self._modal("")
        u_names = ["omega_x", "omega_y", "omega_z"]
        u_names += [f"{h}_phi_dot" for h in self.hinge_names] + self._modal("_dot")
        return (
            ["quat_w", "quat_x", "quat_y", "quat_z"]
            + s_names
            + u_names
            + ["R_x", "R_y", "R_z", "V_x", "V_y", "V_z"]
            + [f"wheel{i + 1}_h" for i in range(self.n_wheels)]
        )

    def input_names(self) -> list[str]:
        return (
            ["T_x", "T_y", "T_z"]
            + [f"{h}_M_e" for h in self.hinge_names]
            + ["Td_x", "Td_y", "Td_z", "Fd_x", "Fd_y", "Fd_z"]
            + [f"wheel{i + 1}_tau" for i in range(self.n_wheels)]
        )

    def _modal(self, suffix: str) -> list[str]:
        return [
            f"{a}_q{j + 1}{suffix}"
            for a, n in zip(self.appendage_names, self.n_modes, strict=True)
            for j in range(n)
        ]


def skew_ca(v: ca.SX) -> ca.SX:
    """Cross-product matrix of a casadi 3-vector."""
    return ca.vertcat(
        ca.horzcat(0, -v[2], v[1]), ca.horzcat(v[2], 0, -v[0]), ca.horzcat(-v[1], v[0], 0)
    )


def quat_to_dcm(qt: ca.SX) -> ca.SX:
    """``C(q)`` of a scalar-first quaternion (valid for non-unit ``q`` too: uses |q|^2)."""
    w, x, y, z = qt[0], qt[1], qt[2], qt[3]
    n2 = w * w + x * x + y * y + z * z
    return (
        ca.vertcat(
            ca.horzcat(w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)),
            ca.horzcat(2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)),
            ca.horzcat(2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z),
        )
        / n2
    )


def quat_rate(qt: ca.SX, omega: ca.SX) -> ca.SX:
    """``q_dot = 1/2 q (x) (0, omega)`` (scalar first, body rate)."""
    w, v = qt[0], qt[1:4]
    return 0.5 * ca.vertcat(-ca.dot(v, omega), w * omega + ca.cross(v, omega))


@dataclass(frozen=True)
class PlantPart:
    """One appendage as the plant sees it: spec + invariants (possibly truncated)."""

    spec: Appendage
    inv: ModalInvariants
    keep: np.ndarray  # indices of kept modes in the appendage's full mode list


def plant_parts(sc: Spacecraft, keep: dict[str, np.ndarray] | None = None) -> tuple[PlantPart, ...]:
    """Invariants of every appendage (computed once), with optional mode selection."""
    parts = []
    for app in sc.appendages:
        full = checked_invariants(app.modes, app.name)
        k = np.arange(full.n_modes) if keep is None or app.name not in keep else keep[app.name]
        parts.append(PlantPart(spec=app, inv=full.select(k), keep=np.asarray(k)))
    return tuple(parts)


class NonlinearPlant:
    """Casadi model of the full nonlinear equations (docs/dynamics.md §4).

    Parameters
    ----------
    sc
        The spacecraft.
    formulation
        :class:`Formulation` (exact free-floating form by default).
    keep
        Optional mode selection per appendage name (indices); default all modes — the
        truth model keeps every mode.
    gravity_gradient
        Include gravity-gradient loads (requires ``sc.orbit``; default: when it has one).
    wheels
        Optional :class:`WheelSet`.
    ad_reference
        Build the speed-dependent terms by automatic differentiation of ``M(s)`` (the
        reference construction, several times more operations) instead of the closed form
        of :mod:`acs.model.speed_terms`; same equations to round-off.

    Attributes
    ----------
    layout : Layout
    f_xdot : casadi.Function ``(x, w) -> x_dot``
    f_mass_rhs : casadi.Function ``(x, w) -> (M, rhs)`` with ``M u_dot = rhs``
    f_energy : casadi.Function ``x -> (T, V_elastic)`` (kinetic, elastic + hinge spring)
    f_momentum : casadi.Function ``x -> H_I`` angular momentum about the system CoM,
        inertial axes (about the bus CoM for the small-mass form)
    warnings : tuple of str — e.g. dropped q-dependence of inertia.
    """

    def __init__(
        self,
        sc: Spacecraft,
        *,
        formulation: Formulation = Formulation.EXACT,
        keep: dict[str, np.ndarray] | None = None,
        gravity_gradient: bool | None = None,
        wheels: WheelSet | None = None,
        ad_reference: bool = False,
    ) -> None:
        self.sc = sc
        self.ad_reference = bool(ad_reference)
        self.formulation = formulation
        self.parts = plant_parts(sc, keep)
        self.gravity_gradient = (
            (sc.orbit is not None) if gravity_gradient is None else bool(gravity_gradient)
        )
        if self.gravity_gradient and sc.orbit is None:
            raise ModelError("gravity gradient needs an [orbit] in the model")
        self.layout = Layout(
            hinge_names=tuple(p.spec.name for p in self.parts if p.spec.hinged),
            appendage_names=tuple(p.spec.name for p in self.parts),
            n_modes=tuple(p.inv.n_modes for p in self.parts),
            n_wheels=0 if wheels is None else wheels.n,
        )
        self.wheels = wheels
        self.warnings = tuple(
            f"appendage {p.spec.name!r}: interface (effective-mass) data has no second-order "
            "invariants; the nonlinear model drops the dependence of its inertia on the "
            "modal coordinates"
            for p in self.parts
            if not p.inv.complete and p.inv.n_modes  # a rigid appendage loses nothing
        )

    #: casadi functions made by :meth:`_build` on first use (the symbolic assembly grows
    #: faster than the model: seconds at 200 modes, which an analytic linearisation about
    #: inertial hold never needs)
    _LAZY = frozenset({"f_mass_rhs", "f_energy", "f_momentum", "f_com", "f_kin", "f_xdot"})

    def __getattr__(self, name: str) -> object:
        if name in NonlinearPlant._LAZY and "layout" in self.__dict__:
            self._build()
            return self.__dict__[name]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    # ------------------------------------------------------------------ assembly
    def kinetic_blocks(
        self, s: ca.SX, states: list[AppendageState] | None = None
    ) -> tuple[ca.SX, ca.SX, ca.SX]:
        """Full mass matrix blocks in speeds ``(v, u)``: returns ``(m, B, M_rr)`` with
        ``T_full = 1/2 m|v|^2 + v^T B u + 1/2 u^T M_rr u``, ``B`` (3 x nu) = ``[-[f x], df/ds]``
        where ``f`` is the first moment of the system about the bus CoM (bus axes).

        ``states``: the appendages' ``C, S, I(q), H(q)`` from :mod:`acs.model.speed_terms`
        (shared with the closed-form speed terms); by default written out here."""
        L = self.layout
        bus = self.sc.bus
        m_tot = bus.mass + sum(p.inv.mass for p in self.parts)
        M_rr = ca.SX.zeros(L.nu, L.nu)
        J_bus = bus.J if self.wheels is None else bus.J - self.wheels.spin_inertia_matrix()
        M_rr[0:3, 0:3] = ca.DM(J_bus)
        f = ca.SX.zeros(3, 1)
        Bs = ca.SX.zeros(3, L.ns)
        hinge_idx = 0
        for k, part in enumerate(self.parts):
            app, inv = part.spec, part.inv
            p = ca.DM(app.point - bus.com_offset)  # interface point from the bus CoM
            sl = L.modal_slice(k)
            eta = s[sl]
            n = inv.n_modes
            if app.hinged:
                ih = hinge_idx
                hinge_idx += 1
                e_hat = ca.DM(app.C_b0.T @ app.axis)  # hinge axis, appendage frame
            if states is not None:
                C, S, I_loc, H = states[k].C, states[k].S, states[k].I, states[k].H
            elif app.hinged:
                C = hinge_dcm(app.axis, app.C_b0, s[ih])
            else:
                C = ca.DM(app.C_b0)
            if states is None:
                S = ca.DM(inv.S0) + (ca.DM(inv.P_t) @ eta if n else 0)
                I_loc = ca.SX(ca.DM(inv.I0))
                H = ca.SX(ca.DM(inv.P_r))
            if states is None and inv.complete and n:
                for a in range(3):
                    for b in range(3):
                        I_loc[a, b] += ca.dot(ca.DM(inv.I1[:, a, b]), eta) + ca.bilin(
                            ca.DM(inv.I2[:, :, a, b]), eta, eta
                        )
                    H[a, :] += eta.T @ ca.DM(inv.H1[:, a, :])
            CS = C @ S
            f += inv.mass * p + CS
            # Local speeds of the appendage frame: v_P = C^T (v + omega x p),
            # omega_a = C^T omega + e_hat phi_dot; T_k = 1/2 w^T M_loc w (see the module docstring).
            # Contributions to M_rr in (omega, phi_dot, eta_dot):
            px = skew_ca(p)
            # omega-omega: inertia about the bus CoM: C I C^T + m K(p,p) + cross terms.
            CIC = C @ I_loc @ C.T
            pp = ca.dot(p, p)
            pCS = ca.dot(p, CS)
            M_rr[0:3, 0:3] += (
                CIC
                + inv.mass * (pp * ca.DM.eye(3) - p @ p.T)
                + 2 * pCS * ca.DM.eye(3)
                - p @ CS.T
                - CS @ p.T
            )
            if n:
                # omega-eta_dot: p x C P_t + C H
                W_eta = px @ C @ ca.DM(inv.P_t) + C @ H
                M_rr[0:3, 3 + sl.start : 3 + sl.stop] += W_eta
                M_rr[3 + sl.start : 3 + sl.stop, 0:3] += W_eta.T
                M_rr[3 + sl.start : 3 + sl.stop, 3 + sl.start : 3 + sl.stop] += ca.DM(inv.M_q)
                Bs[:, sl] += C @ ca.DM(inv.P_t)
            if app.hinged:
                e = ca.DM(app.axis)
                # omega-phi_dot: sum m rho x (e x (rho - p)) = p x (e x C S) + C I e_hat
                w_phi = ca.cross(p, ca.cross(e, CS)) + C @ I_loc @ e_hat
                M_rr[0:3, 3 + ih] += w_phi
                M_rr[3 + ih, 0:3] += w_phi.T
                M_rr[3 + ih, 3 + ih] += e_hat.T @ I_loc @ e_hat
                if n:
                    h_row = e_hat.T @ H
                    M_rr[3 + ih, 3 + sl.start : 3 + sl.stop] += h_row
                    M_rr[3 + sl.start : 3 + sl.stop, 3 + ih] += h_row.T
                Bs[:, ih] += ca.cross(e, CS)
        B = ca.horzcat(-skew_ca(f), Bs)
        return m_tot, B, M_rr

    def mass_matrix_expr(
        self, s: ca.SX, states: list[AppendageState] | None = None
    ) -> tuple[ca.SX, ca.SX]:
        """Reduced mass matrix ``M(s)`` and the system-CoM offset from the bus CoM ``c(s)``.

        With ``states`` (closed-form construction) ``B^T B`` is formed on one triangle and
        mirrored, so ``M`` is symmetric node for node."""
        m_tot, B, M_rr = self.kinetic_blocks(s, states)
        small = self.formulation is Formulation.SMALL_MASS
        f = -ca.vertcat(B[2, 1], B[0, 2], B[1, 0])  # B[:, :3] = -[f x]
        c = ca.SX.zeros(3, 1) if small else f / m_tot
        if states is None:
            return (M_rr if small else M_rr - (B.T @ B) / m_tot), c
        nu = B.shape[1]
        M = ca.SX.zeros(nu, nu)
        cols = [B[:, j] for j in range(nu)]
        for j in range(nu):
            for i in range(j, nu):
                v = M_rr[i, j] if small else M_rr[i, j] - ca.dot(cols[i], cols[j]) / m_tot
                M[i, j] = v
                M[j, i] = v
        return M, c

    def _appendage_states(self, s: ca.SX) -> list[tuple[AppendageState, int | None, slice]]:
        """Per appendage: its closed-form state at ``s``, hinge index (or None), modal slice."""
        L = self.layout
        out = []
        ih = 0
        for k, part in enumerate(self.parts):
            kc = AppendageConstants.of(part.spec, part.inv, self.sc.bus.com_offset)
            sl = L.modal_slice(k)
            if part.spec.hinged:
                out.append((AppendageState(kc, s[sl], s[ih]), ih, sl))
                ih += 1
            else:
                out.append((AppendageState(kc, s[sl], None), None, sl))
        return out

    def mass_rhs_expr(
        self, x: ca.SX, w: ca.SX, *, ad_reference: bool = False
    ) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX, ca.SX, ca.SX]:
        """``(M, rhs, p, V_el, c, C_IB)`` at symbolic ``(x, w)``, ``M u_dot = rhs``.

        The speed-dependent terms ``[-omega x p_w ; dT/ds] - (dM/dt) u``, the external-force
        and the gravity-gradient shape loads are in closed form (:mod:`acs.model.speed_terms`)
        unless ``ad_reference``: then casadi differentiates ``T = 1/2 u^T M(s) u``, ``M u``,
        ``c(s)`` and the potential (``gradient``, ``jtimes``, ``jacobian``) — the reference
        construction the closed form is tested against (the two agree to ~1e-14 relative).
        """
        L = self.layout
        quat, s, u = x[L.quat], x[L.s], x[L.u]
        R = x[L.orbit][0:3]
        omega, s_dot = u[0:3], u[3:]
        exact = self.formulation is Formulation.EXACT
        m_tot = self.sc.bus.mass + sum(pp.inv.mass for pp in self.parts)
        states = None if ad_reference else self._appendage_states(s)
        M, c = self.mass_matrix_expr(s, None if states is None else [st for st, _, _ in states])
        p = M @ u
        # Elastic and hinge-spring potential; damping and motor torques.
        V_el = ca.SX(0)
        dVel = ca.SX.zeros(L.ns, 1)
        Q = ca.SX.zeros(L.nu, 1)
        T_bus, M_e = w[0:3], w[3 : 3 + L.nh]
        T_ext, F_ext = w[3 + L.nh : 6 + L.nh], w[6 + L.nh : 9 + L.nh]
        Q[0:3] += T_bus + T_ext
        ih = 0
        for k, part in enumerate(self.parts):
            sl = L.modal_slice(k)
            if part.inv.n_modes:
                eta, eta_dot = s[sl], s_dot[sl]
                K_q = part.inv.K_q
                V_el += 0.5 * ca.bilin(ca.DM(K_q), eta, eta)
                dVel[sl] += ca.DM(0.5 * (K_q + K_q.T)) @ eta
                Q[3 + sl.start : 3 + sl.stop] -= ca.DM(part.inv.C_q) @ eta_dot
            if part.spec.hinged:
                app = part.spec
                V_el += 0.5 * app.k_spring * (s[ih] - app.phi_ref) ** 2
                dVel[ih] += app.k_spring * (s[ih] - app.phi_ref)
                Q[3 + ih] += M_e[ih] - app.c_damper * s_dot[ih]
                ih += 1
        # External force at the bus CoM: torque about the system CoM and shape loads.
        Q[0:3] += ca.cross(-c, F_ext)
        if L.ns and states is None:
            Q[3:] -= ca.jacobian(c, s).T @ F_ext
        elif L.ns and exact:  # c = 0 in the small-mass form
            Q[3:] -= external_force_shape_load(states, F_ext, L.ns, m_tot)
        C_IB = quat_to_dcm(quat)
        J_c = M[0:3, 0:3]
        dVgg = ca.SX.zeros(L.ns, 1)
        if self.gravity_gradient:
            mu = self.sc.orbit.mu
            r = ca.norm_2(R)
            Rb = C_IB.T @ R / r
            V_gg = mu / (2 * r**3) * (3 * ca.bilin(J_c, Rb, Rb) - ca.trace(J_c))
            Q[0:3] += 3 * mu / r**3 * ca.cross(Rb, J_c @ Rb)
            if states is not None and L.ns:
                G = mu / (2 * r**3) * (3 * (Rb @ Rb.T) - ca.DM.eye(3))
                dVgg = gravity_gradient_shape_load(states, G, c, L.ns)
        else:
            V_gg = ca.SX(0)
        rhs = Q
        if self.wheels is not None:
            # Wheels with absolute spin momenta h (spec: bus inertia given with the wheels,
            # their spin-axis inertia moved into h): d/dt h = tau, reaction on the bus.
            A_w = ca.DM(self.wheels.axes)
            h_w, tau_w = x[L.wheels], w[9 + L.nh :]
            rhs[0:3] += -A_w @ tau_w - ca.cross(omega, A_w @ h_w)
        if states is None:
            T = 0.5 * ca.dot(u, p)
            rhs[0:3] += -ca.cross(omega, p[0:3])
            if L.ns:
                rhs[3:] += ca.gradient(T, s) - ca.gradient(V_el + V_gg, s)
                rhs -= ca.jtimes(p, s, s_dot)
        else:
            J_bus = self.sc.bus.J
            if self.wheels is not None:
                J_bus = J_bus - self.wheels.spin_inertia_matrix()
            _, h = speed_terms(states, u, J_bus, m_tot, exact)
            rhs += h
            if L.ns:
                rhs[3:] -= dVel + dVgg
        return M, rhs, p, V_el, c, C_IB

    def _build(self) -> None:
        L = self.layout
        x = ca.SX.sym("x", L.nx)
        w = ca.SX.sym("w", L.nw)
        quat, u = x[L.quat], x[L.u]
        R, V = x[L.orbit][0:3], x[L.orbit][3:6]
        omega, s_dot = u[0:3], u[3:]
        M, rhs, p, V_el, c, C_IB = self.mass_rhs_expr(x, w, ad_reference=self.ad_reference)
        T = 0.5 * ca.dot(u, p)
        F_ext = w[6 + L.nh : 9 + L.nh]
        if self.gravity_gradient:
            m_tot = self.sc.bus.mass + sum(pp.inv.mass for pp in self.parts)
            acc = -self.sc.orbit.mu * R / ca.norm_2(R) ** 3 + C_IB @ F_ext / m_tot
            orbit_dot = ca.vertcat(V, acc)
        else:
            orbit_dot = ca.SX.zeros(6, 1)
        if self.wheels is not None:
            h_w = x[L.wheels]
            T = T + 0.5 * ca.sumsqr(h_w / ca.DM(np.sqrt(self.wheels.J_spin)))
            H_b = p[0:3] + ca.DM(self.wheels.axes) @ h_w
            orbit_dot = ca.vertcat(orbit_dot, w[9 + L.nh :])  # wheel momenta follow the orbit
        else:
            H_b = p[0:3]
        self.f_mass_rhs = ca.Function(
            "mass_rhs", [x, w], [M, rhs], ["x", "w"], ["M", "rhs"], {"cse": not self.ad_reference}
        )
        self.f_energy = ca.Function("energy", [x], [T, V_el], ["x"], ["T", "V"])
        self.f_momentum = ca.Function("momentum", [x], [C_IB @ H_b], ["x"], ["H_I"])
        self.f_com = ca.Function("com", [x], [c], ["x"], ["c"])
        # Explicit form: the linear solve stays numeric inside the casadi graph.
        xm = ca.MX.sym("x", L.nx)
        wm = ca.MX.sym("w", L.nw)
        Mm, rm = self.f_mass_rhs(xm, wm)
        u_dot = ca.solve(Mm, rm, "ldl") if L.nu > 12 else ca.solve(Mm, rm)
        kin = ca.vertcat(quat_rate(quat, omega), s_dot, orbit_dot)
        #: kinematic rows (quat_dot, s_dot, orbit_dot) and their Jacobian w.r.t. x
        self.f_kin = ca.Function("kin", [x, w], [kin, ca.jacobian(kin, x)])
        kin_m = self.f_kin(xm, wm)[0]
        qd, sd, od = kin_m[0:4], kin_m[4 : 4 + L.ns], kin_m[4 + L.ns :]
        xdot = ca.vertcat(qd, sd, u_dot, od)
        self.f_xdot = ca.Function("xdot", [xm, wm], [xdot], ["x", "w"], ["xdot"])

    # ------------------------------------------------------------------ helpers
    def without_gravity_gradient(self) -> NonlinearPlant:
        """The same plant with gravity-gradient loads switched off (self if already off)."""
        if not self.gravity_gradient:
            return self
        keep = {p.spec.name: p.keep for p in self.parts}
        return NonlinearPlant(
            self.sc,
            formulation=self.formulation,
            keep=keep,
            gravity_gradient=False,
            wheels=self.wheels,
            ad_reference=self.ad_reference,
        )

    def initial_state(
        self,
        *,
        quat: np.ndarray | None = None,
        omega: np.ndarray | None = None,
        phi: dict[str, float] | None = None,
        phi_dot: dict[str, float] | None = None,
        q: dict[str, np.ndarray] | None = None,
        q_dot: dict[str, np.ndarray] | None = None,
    ) -> np.ndarray:
        """Assemble a state vector (SI; unspecified parts zero, orbit from the model)."""
        L = self.layout
        x = np.zeros(L.nx)
        x[0:4] = [1.0, 0.0, 0.0, 0.0] if quat is None else np.asarray(quat, float)
        if omega is not None:
            x[L.u.start : L.u.start + 3] = omega
        for names, values, base in (
            (L.hinge_names, phi, L.s.start),
            (L.hinge_names, phi_dot, L.u.start + 3),
        ):
            for name, val in (values or {}).items():
                x[base + names.index(name)] = val
        for values, base in ((q, L.s.start), (q_dot, L.u.start + 3)):
            for name, val in (values or {}).items():
                sl = L.modal_slice(L.appendage_names.index(name))
                x[base + sl.start : base + sl.stop] = val
        if self.sc.orbit is not None:
            R, V = self.sc.orbit.state()
            x[L.orbit] = np.concatenate([R, V])
        return x
