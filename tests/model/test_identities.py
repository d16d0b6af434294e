"""The identities of docs/dynamics.md §7 (test oracles of the plant). Tolerances stated per test."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from acs.model.fe import BeamSpec, PanelSpec, assemble_beam, assemble_panel, cantilever_modes
from acs.model.linearise import (
    OperatingPoint,
    Reference,
    analytic_second_order,
    jacobian_second_order,
    trim,
)
from acs.model.nonlinear import Formulation, NonlinearPlant
from acs.model.spec import (
    Appendage,
    AppendageKind,
    Bus,
    NodalModes,
    Orbit,
    Spacecraft,
    rotation_matrix,
    skew,
)
from tests.model.oracle import kane_accelerations, random_nodal

BUS = Bus(
    mass=500.0,
    J=[[400.0, 10.0, -5.0], [10.0, 350.0, 3.0], [-5.0, 3.0, 300.0]],
    com_offset=[0.05, -0.02, 0.1],
)
TILT = rotation_matrix(np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0), 0.7)  # not aligned with bus


def _elastic_freqs(M: np.ndarray, K: np.ndarray, n_rigid: int) -> np.ndarray:
    lam = sla.eigh(K, M, eigvals_only=True)
    return np.sqrt(np.clip(np.sort(lam)[n_rigid:], 0.0, None))


def _random_sc(seed: int = 0) -> Spacecraft:
    rng = np.random.default_rng(seed)
    ant = Appendage(
        name="antenna",
        kind=AppendageKind.CLAMPED,
        point=[0.8, 0.2, 0.9],
        C_b0=TILT,
        modes=random_nodal(rng, 12, 4),
    )
    pan = Appendage(
        name="panel",
        kind=AppendageKind.HINGED,
        point=[0.0, 1.0, 0.1],
        C_b0=rotation_matrix(np.array([0, 0, 1.0]), np.pi / 2),
        axis=[0.1, 1.0, 0.2],
        k_spring=5.0,
        c_damper=0.3,
        modes=random_nodal(rng, 10, 3),
    )
    return Spacecraft(
        name="random",
        bus=BUS,
        appendages=(ant, pan),
        orbit=Orbit(semi_major_axis=7.0e6, inclination=0.5),
    )


# ---------------------------------------------------------------- §7.1 hybrid = free-free FE
def _free_free(fe_list, bus: Bus) -> tuple[np.ndarray, np.ndarray]:
    """Assemble bus (rigid, 6 DOF at its CoM) + FE appendages whose clamped nodes are tied
    rigidly to the bus; massless DOFs condensed statically (exact)."""
    n_free_total = sum(6 * int((~fe.fixed).sum()) for fe, _, _ in fe_list)
    n = 6 + n_free_total
    M = np.zeros((n, n))
    K = np.zeros((n, n))
    M[0:3, 0:3] = bus.mass * np.eye(3)
    M[3:6, 3:6] = bus.J
    col = 6
    for fe, p, C in fe_list:
        nn = fe.r.shape[0]
        T = np.zeros((6 * nn, n))
        Cb = sla.block_diag(C.T, C.T)  # bus components -> appendage components
        for i in range(nn):
            if fe.fixed[i]:
                rho = p + C @ fe.r[i]
                rig = np.block([[np.eye(3), -skew(rho)], [np.zeros((3, 3)), np.eye(3)]])
                T[6 * i : 6 * i + 6, 0:6] = Cb @ rig
            else:
                T[6 * i : 6 * i + 6, col : col + 6] = np.eye(6)
                col += 6
        K += T.T @ fe.K @ T
        M += T.T @ fe.M @ T
    massless = np.all(M == 0.0, axis=1)
    m, s = ~massless, massless
    K_c = K[np.ix_(m, m)] - K[np.ix_(m, s)] @ np.linalg.solve(K[np.ix_(s, s)], K[np.ix_(s, m)])
    return M[np.ix_(m, m)], K_c


def _fe_spacecraft():
    beam = assemble_beam(
        BeamSpec(
            length=4.0,
            n_elements=12,
            mass_per_length=1.5,
            EI_y=800.0,
            EI_z=1200.0,
            GJ=500.0,
            EA=1e6,
            polar_inertia_per_length=0.01,
            tip_mass=5.0,
            tip_inertia=np.diag([0.2, 0.1, 0.1]),
        )
    )
    panel = assemble_panel(
        PanelSpec(
            length=2.0,
            width=1.0,
            root_offset=0.3,
            areal_density=2.0,
            D=150.0,
            n_x=4,
            n_y=2,
            in_plane_EA_per_width=1e4,
            n_modes=None,
        )
    )
    p_beam, p_panel = np.array([0.9, 0.3, 0.6]), np.array([-0.2, 0.8, -0.1])
    C_panel = rotation_matrix(np.array([0.3, -1.0, 0.5]) / np.linalg.norm([0.3, -1, 0.5]), 1.1)
    return (beam, p_beam, TILT), (panel, p_panel, C_panel)


def _hybrid(fe_items, bus, n_keep=None):
    apps = []
    for k, (fe, p, C) in enumerate(fe_items):
        modes = cantilever_modes(fe, n_modes=None, zeta=0.0)
        if n_keep is not None:
            modes = modes.select(np.arange(min(n_keep, modes.n_modes)))
        apps.append(
            Appendage(
                name=f"a{k}",
                kind=AppendageKind.CLAMPED,
                point=p + bus.com_offset,
                C_b0=C,
                modes=modes,
            )
        )
    sc = Spacecraft(name="hybrid", bus=bus, appendages=tuple(apps))
    plant = NonlinearPlant(sc)
    so = analytic_second_order(plant, trim(plant, OperatingPoint()))
    return so


def test_hybrid_all_modes_equals_free_free_fe():
    """§7.1: bus + all cantilever modes reproduces the assembled free-free FE.

    Tolerance 1e-8 relative (issue), on the lowest 30 elastic frequencies: the dense
    free-free solve itself carries ~eps (w_max/w)^2 round-off (stiff axial modes)."""
    items = _fe_spacecraft()
    M_ff, K_ff = _free_free(items, BUS)
    f_fe = _elastic_freqs(M_ff, K_ff, 6)
    so = _hybrid(items, BUS)
    f_hy = _elastic_freqs(so.M, so.K, 3)
    assert f_hy.size == f_fe.size
    np.testing.assert_allclose(f_hy[:30], f_fe[:30], rtol=1e-8)


def test_truncated_frequencies_converge_from_above():
    """§7.1: with truncation every system frequency converges monotonically from above
    (Rayleigh–Ritz on nested subspaces). Slack 1e-9 relative for round-off."""
    items = _fe_spacecraft()
    so_all = _hybrid(items, BUS)
    exact = _elastic_freqs(so_all.M, so_all.K, 3)[:4]
    prev = None
    for n_keep in (2, 4, 8, 16, 32):
        so = _hybrid(items, BUS, n_keep)
        f = _elastic_freqs(so.M, so.K, 3)[:4]
        assert np.all(f >= exact * (1 - 1e-9))
        if prev is not None:
            assert np.all(f <= prev * (1 + 1e-9))
        prev = f
    np.testing.assert_allclose(prev, exact, rtol=1e-3)


# ---------------------------------------------------------------- §7.2 seed two-mass example
def test_seed_two_mass_example_both_ways():
    """§7.2 / §6: body M + chain m1-c1-m2-c2: L1 directly vs clamped modes of L2.

    Also the Rayleigh statement: each free elastic frequency >= the cantilever one, and the
    free frequencies tend to the clamped ones as M -> infinity. Tolerance 1e-10 (round-off
    of 3x3 eigenproblems)."""
    m1, m2, c1, c2 = 2.0, 1.5, 300.0, 200.0
    A = np.diag([m1, m2])
    Cm = np.array([[c1 + c2, -c2], [-c2, c2]])
    lam, U = sla.eigh(Cm, A)  # clamped (L2) modes, U^T A U = I
    for M_body in (10.0, 1e3, 1e7):
        # L1 directly: x, y1, y2 with y relative to the body.
        M1 = np.array([[M_body + m1 + m2, m1, m2], [m1, m1, 0], [m2, 0, m2]])
        K1 = sla.block_diag(0.0, Cm)
        f_direct = _elastic_freqs(M1, K1, 1)
        # acs: the chain as a nodal appendage along the bus x axis (axial modes).
        phi = np.zeros((2, 3, 2))
        phi[:, 0, :] = U
        modes = NodalModes(
            node_ids=np.array([1, 2]),
            r=[[1.0, 0, 0], [2.0, 0, 0]],
            m=[m1, m2],
            phi_t=phi,
            Omega=np.sqrt(lam),
            zeta=[0.0, 0.0],
        )
        bus = Bus(mass=M_body, J=np.diag([1.0, 1.0, 1.0]) * M_body)
        sc = Spacecraft(
            name="two_mass",
            bus=bus,
            appendages=(
                Appendage(
                    name="chain",
                    kind=AppendageKind.CLAMPED,
                    point=[0.0, 0, 0],
                    C_b0=np.eye(3),
                    modes=modes,
                ),
            ),
        )
        plant = NonlinearPlant(sc)
        so = jacobian_second_order(plant, OperatingPoint(), trim(plant, OperatingPoint()))
        f_acs = _elastic_freqs(so.M, so.K, 3)
        np.testing.assert_allclose(f_acs, f_direct, rtol=1e-10)
        assert np.all(f_direct >= np.sqrt(lam) * (1 - 1e-12))
    # M -> infinity: the free frequencies approach the clamped ones (to O(m/M) = 3.5e-7).
    np.testing.assert_allclose(f_direct, np.sqrt(lam), rtol=1e-6)


# ---------------------------------------------------------------- §7.3 analytic = AD Jacobian
@pytest.mark.parametrize("formulation", list(Formulation))
@pytest.mark.parametrize(
    "reference,phi",
    [
        (Reference.INERTIAL, 0.0),
        (Reference.INERTIAL, 0.7),
        (Reference.INERTIAL, -2.0),
        (Reference.LVLH, 0.4),
    ],
)
def test_analytic_linearisation_equals_ad_jacobian(formulation, reference, phi):
    """§7.3 at 3 hinge angles in inertial hold and at LVLH (trimmed), tolerance 1e-9
    relative to each matrix's largest entry (issue). Observed: ~1e-16."""
    sc = _random_sc()
    plant = NonlinearPlant(sc, formulation=formulation)
    op = OperatingPoint(reference=reference, hinge_angles={"panel": phi})
    tr = trim(plant, op)
    ad = jacobian_second_order(plant, op, tr)
    an = analytic_second_order(plant, tr)
    for name in ("M", "D", "K", "B"):
        a, b = getattr(ad, name), getattr(an, name)
        scale = np.max(np.abs(a))
        assert np.max(np.abs(a - b)) <= 1e-9 * scale, name
    if reference is Reference.LVLH:
        # The gyroscopic and gravity-gradient terms are really there.
        assert np.max(np.abs(ad.D[0:3, 0:3] - ad.D[0:3, 0:3].T)) > 0.0
        assert np.max(np.abs(ad.K[0:3, 0:3])) > 0.0


def test_lvlh_rigid_body_matches_textbook():
    """Rigid satellite in LVLH: the linearised attitude equations equal the textbook
    gravity-gradient + gyroscopic form (Hughes, Spacecraft Attitude Dynamics, §9.4, principal
    axes): pitch stiffness 3n^2(Jx - Jz), roll 4n^2(Jy - Jz), yaw n^2(Jy - Jx). 1e-12."""
    J = np.diag([300.0, 400.0, 200.0])
    sc = Spacecraft(
        name="rigid", bus=Bus(mass=100.0, J=J), appendages=(), orbit=Orbit(semi_major_axis=7.0e6)
    )
    plant = NonlinearPlant(sc)
    op = OperatingPoint(reference=Reference.LVLH)
    so = jacobian_second_order(plant, op, trim(plant, op))
    n2 = sc.orbit.mean_motion**2
    Jx, Jy, Jz = np.diag(J)
    np.testing.assert_allclose(
        np.diag(so.K), n2 * np.array([4 * (Jy - Jz), 3 * (Jx - Jz), Jy - Jx]), rtol=1e-12
    )
    n = sc.orbit.mean_motion
    # Roll-yaw gyroscopic coupling (Jx + Jz - Jy) n with reference rate (0, -n, 0).
    assert abs(abs(so.D[0, 2]) - n * (Jx + Jz - Jy)) < 1e-12 * n * Jy


# ---------------------------------------------------------------- §7.4 invariants = node sum
@pytest.mark.parametrize("formulation", list(Formulation))
def test_invariant_rhs_equals_brute_force_node_sum(formulation):
    """§7.4: for random states (large angles, rates, modal amplitudes) the invariant-based
    accelerations equal Kane's equations summed over every node. 1e-10 relative (issue);
    observed ~1e-15."""
    sc = _random_sc(1)
    plant = NonlinearPlant(sc, formulation=formulation)
    L = plant.layout
    rng = np.random.default_rng(42)
    for _ in range(5):
        x = plant.initial_state()
        x[L.quat] = rng.normal(size=4)
        x[L.quat] /= np.linalg.norm(x[L.quat])
        x[L.s] = rng.normal(size=L.ns) * 0.3
        x[L.u] = rng.normal(size=L.nu) * 0.5
        w = rng.normal(size=L.nw)
        w[6 + L.nh :] = 0.0  # external force: checked separately via the CoM identity
        u_dot = np.array(plant.f_xdot(x, w)).ravel()[L.u]
        ref = kane_accelerations(
            sc, x, w, exact=formulation is Formulation.EXACT, gravity=True, n_modes=list(L.n_modes)
        )
        assert np.max(np.abs(u_dot - ref)) <= 1e-10 * np.max(np.abs(ref))


# ---------------------------------------------------------------- §7.6 rigid hinged panel
def test_rigid_hinged_panel_as_one_mode_appendage():
    """§7.6: a rigid panel on a torsional spring, modelled as a clamped appendage with the
    single mode u_i = e x r_i (modal mass = hinge inertia, Omega^2 = k / J_hinge), matches
    the closed-form hub + hinged rigid panel frequency (free floating, translation
    eliminated): w^2 = k (M11 + 2 M12 + M22) / det M with M = [[J1 + mu a^2, mu a b],
    [mu a b, J2 + mu b^2]], mu = M m / (M + m). Also equals acs's own hinged model with a
    rigid (zero-mode) panel. Tolerance 1e-6 (issue); observed ~1e-14."""
    M_hub, J1, a = 200.0, 80.0, 0.7
    k = 40.0
    xs = np.linspace(0.2, 2.0, 10)  # panel point masses along x from the hinge
    ms = np.full(10, 1.5)
    m = ms.sum()
    b = (ms @ xs) / m
    J2 = ms @ (xs - b) ** 2
    J_h = ms @ xs**2
    mu = M_hub * m / (M_hub + m)
    Mm = np.array([[J1 + mu * a**2, mu * a * b], [mu * a * b, J2 + mu * b**2]])
    w2 = k * (Mm[0, 0] + 2 * Mm[0, 1] + Mm[1, 1]) / np.linalg.det(Mm)
    r = np.column_stack([xs, np.zeros(10), np.zeros(10)])
    e = np.array([0.0, 0.0, 1.0])
    phi = (np.cross(e, r) / np.sqrt(J_h))[:, :, None]
    bus = Bus(mass=M_hub, J=np.diag([60.0, 70.0, J1]))
    one_mode = NodalModes(
        node_ids=np.arange(10), r=r, m=ms, phi_t=phi, Omega=[np.sqrt(k / J_h)], zeta=[0.0]
    )
    sc = Spacecraft(
        name="hub",
        bus=bus,
        appendages=(
            Appendage(
                name="panel",
                kind=AppendageKind.CLAMPED,
                point=[a, 0, 0],
                C_b0=np.eye(3),
                modes=one_mode,
            ),
        ),
    )
    plant = NonlinearPlant(sc)
    so = jacobian_second_order(plant, OperatingPoint(), trim(plant, OperatingPoint()))
    f = _elastic_freqs(so.M, so.K, 3)
    assert f.size == 1
    np.testing.assert_allclose(f[0] ** 2, w2, rtol=1e-6)
    rigid = NodalModes(
        node_ids=np.arange(10),
        r=r,
        m=ms,
        phi_t=np.zeros((10, 3, 0)),
        Omega=np.zeros(0),
        zeta=np.zeros(0),
    )
    sc2 = Spacecraft(
        name="hub2",
        bus=bus,
        appendages=(
            Appendage(
                name="panel",
                kind=AppendageKind.HINGED,
                point=[a, 0, 0],
                C_b0=np.eye(3),
                axis=e,
                k_spring=k,
                modes=rigid,
            ),
        ),
    )
    plant2 = NonlinearPlant(sc2)
    so2 = jacobian_second_order(plant2, OperatingPoint(), trim(plant2, OperatingPoint()))
    f2 = _elastic_freqs(so2.M, so2.K, 3)
    np.testing.assert_allclose(f2[0] ** 2, w2, rtol=1e-6)


# ---------------------------------------------------------------- small-mass option
def test_small_mass_differs_by_mass_ratio_order():
    """The small-appendage-mass form differs from the exact one by O(m_app / m): scaling the
    appendage masses by 10x scales the relative difference of the coupled elastic
    frequencies by ~10x (within 10 %: the next-order term is O((m_app/m)^2))."""
    diffs, ratios = [], []
    for scale in (1e-3, 1e-2):
        rng = np.random.default_rng(3)
        modes = random_nodal(rng, 10, 3)
        modes = NodalModes(
            node_ids=modes.node_ids,
            r=modes.r,
            m=modes.m * scale,
            phi_t=modes.phi_t / np.sqrt(scale),
            Omega=modes.Omega,
            zeta=modes.zeta,
        )
        sc = Spacecraft(
            name="s",
            bus=BUS,
            appendages=(
                Appendage(
                    name="a",
                    kind=AppendageKind.CLAMPED,
                    point=[1.0, 0.5, 0.2],
                    C_b0=TILT,
                    modes=modes,
                ),
            ),
        )
        so = {}
        for form in Formulation:
            plant = NonlinearPlant(sc, formulation=form)
            s2 = analytic_second_order(plant, trim(plant, OperatingPoint()))
            so[form] = _elastic_freqs(s2.M, s2.K, 3)
        d = np.max(np.abs(so[Formulation.EXACT] / so[Formulation.SMALL_MASS] - 1.0))
        m_app = modes.m.sum()
        diffs.append(d)
        ratios.append(m_app / (m_app + BUS.mass))
    assert diffs[1] / diffs[0] == pytest.approx(ratios[1] / ratios[0], rel=0.1)
    assert diffs[0] == pytest.approx(ratios[0], rel=1.0)  # and of order m_app / m itself


def test_linearise_entry_point_returns_named_model():
    """The one-call entry point gives the same matrices as the two routes it wraps."""
    from acs.model.linearise import Method, linearise

    plant = NonlinearPlant(_random_sc())
    op = OperatingPoint(reference=Reference.LVLH, hinge_angles={"panel": 0.3})
    for method in Method:
        lin = linearise(plant, op, method=method)
        assert lin.layout is plant.layout
        assert lin.sys.nstates == 2 * (3 + plant.layout.ns)
        assert "antenna_q1" in lin.sys.state_labels
