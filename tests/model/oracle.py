"""Brute-force oracles for the plant tests (test-only code, independent formulations).

``kane_accelerations`` evaluates the equations of motion by Kane's method with the partial
velocities of dynamics.md §3, summing over every node with no modal invariant, in the full speeds
``(v, omega, phi_dot, q_dot)`` (translation *not* eliminated). The oracle of dynamics.md §7.4.
"""

from __future__ import annotations

import numpy as np

from acs.model.spec import NodalModes, Spacecraft, rotation_matrix, skew


def random_nodal(
    rng: np.random.Generator,
    n_nodes: int,
    n_modes: int,
    *,
    length: float = 3.0,
    rotations: bool = False,
) -> NodalModes:
    """Random lumped-mass appendage with mass-orthonormal (random) mode shapes."""
    r = np.column_stack([rng.uniform(0.1, length, n_nodes), rng.normal(0, 0.3, (n_nodes, 2))])
    m = rng.uniform(0.5, 3.0, n_nodes)
    A = rng.normal(size=(3 * n_nodes, n_modes))
    # Mass-orthonormalise: (sqrt(m) A) = Q R  ->  A Rinv  has A^T M A = I.
    w = np.repeat(np.sqrt(m), 3)
    Q, _ = np.linalg.qr(w[:, None] * A)
    A = Q / w[:, None]
    phi_t = A.reshape(n_nodes, 3, n_modes)
    phi_r = rng.normal(size=(n_nodes, 3, n_modes)) * 0.1 if rotations else None
    return NodalModes(
        node_ids=np.arange(1, n_nodes + 1),
        r=r,
        m=m,
        phi_t=phi_t,
        phi_r=phi_r,
        Omega=np.sort(rng.uniform(1.0, 20.0, n_modes)),
        zeta=rng.uniform(0.0, 0.02, n_modes),
    )


def kane_accelerations(
    sc: Spacecraft, x: np.ndarray, w: np.ndarray, *, exact: bool, gravity: bool, n_modes: list[int]
) -> np.ndarray:
    """Speed derivatives ``u_dot = (omega_dot, phi_ddot, q_ddot)`` by Kane's method.

    ``x`` uses the layout of :class:`acs.model.nonlinear.Layout`. With ``exact`` the bus CoM
    velocity ``v`` is a speed and the system CoM is unaccelerated (the gravity field is
    expanded about it, so its resultant is zero); otherwise the bus CoM is held fixed
    (``v = 0``), which is the small-mass model.
    """
    bus = sc.bus
    hinged = [a for a in sc.appendages if a.hinged]
    nh = len(hinged)
    ns = nh + sum(n_modes)
    nu_r = 3 + ns
    quat = x[0:4]
    s = x[4 : 4 + ns]
    u = x[4 + ns : 4 + ns + nu_r]
    R = x[-6:-3]
    omega = u[0:3]
    T_bus, M_e = w[0:3], w[3 : 3 + nh]
    # Nodes of all appendages: positions, partial velocities (3 x (3+nu_r)), velocity-
    # dependent acceleration terms.
    nodes = []  # (m_i, rho_i, V_i, acc_extra_i)
    k_h = 0
    off = nh
    gen_force = np.zeros(nu_r)
    gen_force[0:3] += T_bus + w[3 + nh : 6 + nh]
    for k, app in enumerate(sc.appendages):
        nm = n_modes[k]
        modes = app.modes
        assert isinstance(modes, NodalModes)
        A = modes.phi_t[:, :, :nm]
        eta = s[off : off + nm]
        eta_dot = u[3 + off : 3 + off + nm]
        p = app.point - bus.com_offset
        if app.hinged:
            phi, phi_dot = s[k_h], u[3 + k_h]
            e = app.axis
            C = rotation_matrix(e, phi) @ app.C_b0
        else:
            phi_dot, e, C = 0.0, np.zeros(3), app.C_b0
        for i in range(modes.m.size):
            d = modes.r[i] + A[i] @ eta
            rho = p + C @ d
            CA = C @ A[i]
            Vi = np.zeros((3, 3 + nu_r))
            Vi[:, 0:3] = np.eye(3)
            Vi[:, 3:6] = -skew(rho)
            if app.hinged:
                Vi[:, 6 + k_h] = np.cross(e, rho - p)
            Vi[:, 6 + off : 6 + off + nm] = CA
            rho_rel = phi_dot * np.cross(e, rho - p) + CA @ eta_dot
            extra = (
                np.cross(omega, rho_rel)
                + phi_dot * np.cross(e, rho_rel)
                + phi_dot * np.cross(e, CA @ eta_dot)
            )
            nodes.append((modes.m[i], rho, Vi, extra, rho_rel))
        gen_force[3 + off : 3 + off + nm] -= (modes.Omega[:nm] ** 2) * eta + (
            2 * modes.zeta[:nm] * modes.Omega[:nm]
        ) * eta_dot
        if app.hinged:
            gen_force[3 + k_h] += (
                M_e[k_h] - app.k_spring * (phi - app.phi_ref) - app.c_damper * phi_dot
            )
            k_h += 1
        off += nm
    m_tot = bus.mass + sum(n[0] for n in nodes)
    c = sum(n[0] * n[1] for n in nodes) / m_tot if exact else np.zeros(3)
    nu_f = 3 + nu_r
    M = np.zeros((nu_f, nu_f))
    rhs = np.zeros(nu_f)
    rhs[3:] = gen_force
    M[0:3, 0:3] += bus.mass * np.eye(3)
    M[3:6, 3:6] += bus.J
    if exact:
        # v chosen so that the total linear momentum is zero (CoM frame).
        Pu = sum(n[0] * (n[2][:, 3:] @ u) for n in nodes)
        v = -Pu / m_tot
    else:
        v = np.zeros(3)
    rhs[0:3] -= bus.mass * np.cross(omega, v)
    rhs[3:6] -= np.cross(omega, bus.J @ omega)
    if gravity:
        mu = sc.orbit.mu
        C_IB = _dcm(quat)
        r = np.linalg.norm(R)
        Rb = C_IB.T @ R / r
        G = mu / r**3 * (3 * np.outer(Rb, Rb) - np.eye(3))
        rhs[3:6] += 3 * mu / r**3 * np.cross(Rb, bus.J @ Rb)  # bus about its own CoM
        rhs[0:3] += bus.mass * G @ (-c)
    for m_i, rho, Vi, extra, _ in nodes:
        vi = Vi @ np.concatenate([v, u])
        M += m_i * Vi.T @ Vi
        a_rest = extra + np.cross(omega, vi)
        rhs -= m_i * Vi.T @ a_rest
        if gravity:
            rhs += Vi.T @ (m_i * G @ (rho - c))
    if not exact:
        M, rhs = M[3:, 3:], rhs[3:]
        return np.linalg.solve(M, rhs)
    return np.linalg.solve(M, rhs)[3:]


def _dcm(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z],
        ]
    )
