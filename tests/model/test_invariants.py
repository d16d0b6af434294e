"""Modal invariants: vectorised sums against per-node loops; interface data path."""

from __future__ import annotations

import numpy as np

from acs.model.invariants import invariants_from_interface, invariants_from_nodal
from acs.model.linearise import OperatingPoint, analytic_second_order, trim
from acs.model.nonlinear import NonlinearPlant
from acs.model.spec import Appendage, AppendageKind, Bus, InterfaceModes, Spacecraft, skew
from tests.model.oracle import random_nodal


def _loop_invariants(modes):
    n = modes.n_modes
    I0 = np.zeros((3, 3))
    I1 = np.zeros((n, 3, 3))
    I2 = np.zeros((n, n, 3, 3))
    H1 = np.zeros((n, 3, n))
    P_r = np.zeros((3, n))
    for m, r, A in zip(modes.m, modes.r, modes.phi_t, strict=True):
        I0 += -m * skew(r) @ skew(r)
        P_r += m * skew(r) @ A
        for k in range(n):
            a = A[:, k]
            I1[k] += -m * (skew(r) @ skew(a) + skew(a) @ skew(r))
            H1[k] += m * skew(a) @ A
            for l in range(n):
                b = A[:, l]
                I2[k, l] += -0.5 * m * (skew(a) @ skew(b) + skew(b) @ skew(a))
    return I0, I1, I2, H1, P_r


def test_vectorised_invariants_equal_node_loop():
    """Definitions of docs/dynamics.md §2 evaluated node by node; round-off tolerance 1e-12."""
    modes = random_nodal(np.random.default_rng(7), 15, 4)
    inv = invariants_from_nodal(modes)
    I0, I1, I2, H1, P_r = _loop_invariants(modes)
    for got, want in ((inv.I0, I0), (inv.I1, I1), (inv.I2, I2), (inv.H1, H1), (inv.P_r, P_r)):
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    # I(q) = I0 + I1 q + q I2 q equals the inertia of the deformed node set (exact).
    q = np.array([0.3, -0.2, 0.1, 0.05])
    d = modes.r + modes.phi_t @ q
    I_def = sum(-m * skew(x) @ skew(x) for m, x in zip(modes.m, d, strict=True))
    I_inv = inv.I0 + np.einsum("k,kab->ab", q, inv.I1) + np.einsum("k,l,klab->ab", q, q, inv.I2)
    np.testing.assert_allclose(I_inv, I_def, rtol=1e-12)


def test_interface_description_gives_the_same_linear_model():
    """The effective-mass description derived from the nodal data reproduces the nodal
    model's linearisation exactly (it carries all first-order invariants); the nonlinear
    model built from it warns that the q-dependence of inertia is dropped."""
    modes = random_nodal(np.random.default_rng(8), 12, 3)
    inv = invariants_from_nodal(modes)
    iface = InterfaceModes(
        mass=inv.mass,
        S0=inv.S0,
        I0=inv.I0,
        M_q=inv.M_q,
        P_t=inv.P_t,
        P_r=inv.P_r,
        Omega=inv.Omega,
        zeta=inv.zeta,
    )
    assert not invariants_from_interface(iface).complete
    bus = Bus(mass=300.0, J=np.diag([200.0, 250.0, 180.0]))
    out = []
    for data in (modes, iface):
        sc = Spacecraft(
            name="x",
            bus=bus,
            appendages=(
                Appendage(
                    name="a",
                    kind=AppendageKind.CLAMPED,
                    point=[0.5, 0.2, 0.1],
                    C_b0=np.eye(3),
                    modes=data,
                ),
            ),
        )
        plant = NonlinearPlant(sc)
        out.append((analytic_second_order(plant, trim(plant, OperatingPoint())), plant))
    for name in "MDKB":
        np.testing.assert_allclose(
            getattr(out[0][0], name), getattr(out[1][0], name), rtol=1e-12, atol=1e-12
        )
    assert out[1][1].warnings and "drops" in out[1][1].warnings[0]
