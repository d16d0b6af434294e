"""The closed-form speed terms (acs/model/speed_terms.py) equal the automatic-differentiation
construction of the right-hand side (``NonlinearPlant(..., ad_reference=True)``).

Random large states (unit quaternion, hinge angles ~1 rad, modal coordinates and rates of
order one, wheel momenta, arbitrary inputs including the external force). Tolerance: 1e-12
relative (max-norm of the difference over the max-norm of the reference), for ``M``, the
whole right-hand side and, separately, the gravity-gradient and external-force parts of it
(which are small next to the rest). Observed: M 4e-16, right-hand side 7e-15, the
gravity-gradient and force parts (differences of two right-hand sides) up to 1e-13.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from acs.model import speed_terms
from acs.model.invariants import invariants_from_nodal
from acs.model.nonlinear import Formulation, NonlinearPlant, WheelSet
from acs.model.spec import (
    Appendage,
    AppendageKind,
    Bus,
    InterfaceModes,
    Orbit,
    Spacecraft,
    rotation_matrix,
)
from tests.model.conftest_models import seed_sat, two_wing_sat
from tests.model.oracle import random_nodal
from tests.model.test_identities import _random_sc

RTOL = 1e-12
WHEELS = WheelSet(
    axes=np.array([[1.0, 0.0, 0.0, 0.6], [0.0, 1.0, 0.0, 0.6], [0.0, 0.0, 1.0, 0.5]]),
    J_spin=np.array([0.05, 0.06, 0.07, 0.04]),
)


def _mixed_sc() -> Spacecraft:
    """Two hinged appendages (one with nodal rotary inertia), one clamped appendage from
    interface (effective-mass) data — no second-order invariants — and one clamped."""
    rng = np.random.default_rng(7)
    rot = random_nodal(rng, 9, 3, rotations=True)
    j = rng.uniform(0.01, 0.05, (9, 1, 1)) * np.eye(3) + 0.002 * rng.normal(size=(9, 3, 3))
    rot = dataclasses.replace(rot, j=0.5 * (j + np.transpose(j, (0, 2, 1))))
    R = np.linalg.cholesky(invariants_from_nodal(rot, second_order=False).M_q).T
    rot = dataclasses.replace(  # mass-orthonormal again with the rotary inertia
        rot, phi_t=rot.phi_t @ np.linalg.inv(R), phi_r=rot.phi_r @ np.linalg.inv(R)
    )
    inv = invariants_from_nodal(random_nodal(rng, 8, 2))
    iface = InterfaceModes(
        mass=inv.mass, S0=inv.S0, I0=inv.I0, M_q=inv.M_q, P_t=inv.P_t, P_r=inv.P_r,
        Omega=inv.Omega, zeta=inv.zeta,
    )  # fmt: skip
    tilt = rotation_matrix(np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8]), 1.2)
    apps = (
        Appendage(
            name="wing1", kind=AppendageKind.HINGED, point=[0.2, 0.9, -0.1], C_b0=tilt,
            axis=[0.0, 1.0, 0.0], k_spring=3.0, c_damper=0.2, phi_ref=0.3, modes=rot,
        ),
        Appendage(
            name="wing2", kind=AppendageKind.HINGED, point=[-0.1, -0.9, 0.2], C_b0=tilt.T,
            axis=[0.2, -1.0, 0.3], k_spring=0.0, c_damper=0.0, modes=random_nodal(rng, 7, 4),
        ),
        Appendage(
            name="iface", kind=AppendageKind.CLAMPED, point=[0.7, 0.0, 0.5], C_b0=np.eye(3),
            modes=iface,
        ),
        Appendage(
            name="boom", kind=AppendageKind.CLAMPED, point=[0.0, 0.1, -0.9], C_b0=tilt,
            modes=random_nodal(rng, 10, 5, length=4.0),
        ),
    )  # fmt: skip
    bus = Bus(mass=420.0, J=[[300.0, 4.0, -2.0], [4.0, 280.0, 1.0], [-2.0, 1.0, 260.0]],
              com_offset=[0.03, -0.01, 0.05])  # fmt: skip
    orbit = Orbit(semi_major_axis=6.9e6, inclination=1.0)
    return Spacecraft(name="mixed", bus=bus, appendages=apps, orbit=orbit)


MODELS = {"random": lambda: _random_sc(1), "seed": seed_sat, "two_wing": two_wing_sat,
          "mixed": _mixed_sc}  # fmt: skip


def _rel(a: np.ndarray, ref: np.ndarray) -> float:
    scale = np.max(np.abs(ref))
    return float(np.max(np.abs(a - ref)) / scale) if scale > 0 else float(np.max(np.abs(a)))


def _states(plant: NonlinearPlant, rng: np.random.Generator, n: int, *, radius: float | None):
    """Random states; ``radius``: the orbit radius (m) instead of the model's — 30 m makes
    the gravity-gradient loads dominate, 3e4 m makes them as large as the rest."""
    L = plant.layout
    for _ in range(n):
        x = plant.initial_state()
        x[L.quat] = rng.normal(size=4)
        x[L.quat] /= np.linalg.norm(x[L.quat])
        x[L.s] = rng.normal(size=L.ns)
        x[L.u] = rng.normal(size=L.nu)
        if L.n_wheels:
            x[L.wheels] = rng.normal(size=L.n_wheels) * 5.0
        if radius is not None:
            R = rng.normal(size=3)
            x[L.orbit.start : L.orbit.start + 3] = R * radius / np.linalg.norm(R)
        w = rng.normal(size=L.nw) * 10.0
        yield x, w


def _pair(sc, **kw) -> tuple[NonlinearPlant, NonlinearPlant]:
    return NonlinearPlant(sc, **kw), NonlinearPlant(sc, ad_reference=True, **kw)


def _mass_rhs(plant, x, w):
    M, rhs = plant.f_mass_rhs(x, w)
    return np.array(M), np.array(rhs).ravel()


@pytest.mark.parametrize("model", list(MODELS))
@pytest.mark.parametrize("formulation", list(Formulation))
@pytest.mark.parametrize("wheels", [None, WHEELS], ids=["no_wheels", "wheels"])
def test_closed_form_rhs_equals_ad_reference(model, formulation, wheels):
    sc = MODELS[model]()
    new, ref = _pair(sc, formulation=formulation, gravity_gradient=True, wheels=wheels)
    assert new.f_mass_rhs.n_instructions() < ref.f_mass_rhs.n_instructions()
    rng = np.random.default_rng(11)
    worst = 0.0
    for radius in (None, 3e4, 30.0):
        for x, w in _states(new, rng, 3, radius=radius):
            M_n, r_n = _mass_rhs(new, x, w)
            M_r, r_r = _mass_rhs(ref, x, w)
            worst = max(worst, _rel(M_n, M_r), _rel(r_n, r_r))
            np.testing.assert_array_equal(M_n, M_n.T)  # symmetric node for node
    assert worst <= RTOL, worst


@pytest.mark.parametrize("model", list(MODELS))
@pytest.mark.parametrize("formulation", list(Formulation))
def test_gravity_gradient_and_external_force_parts(model, formulation):
    """The parts of the right-hand side that are small next to the speed terms, each on its
    own: gravity gradient (plant with minus plant without) and the external force (inputs
    with minus inputs without it, which also carries its shape loads in the exact form)."""
    sc = MODELS[model]()
    new, ref = _pair(sc, formulation=formulation, gravity_gradient=True)
    new0, ref0 = new.without_gravity_gradient(), ref.without_gravity_gradient()
    assert ref0.ad_reference and not new0.ad_reference
    L = new.layout
    F = slice(6 + L.nh, 9 + L.nh)
    rng = np.random.default_rng(5)
    for radius in (3e4, 30.0):  # the model's orbit: gravity gradient below round-off of rhs
        for x, w in _states(new, rng, 4, radius=radius):
            gg_n = _mass_rhs(new, x, w)[1] - _mass_rhs(new0, x, w)[1]
            gg_r = _mass_rhs(ref, x, w)[1] - _mass_rhs(ref0, x, w)[1]
            assert np.max(np.abs(gg_r[3:])) > 1e-3 * np.max(np.abs(gg_r))
            assert _rel(gg_n, gg_r) <= RTOL
    for x, _w in _states(new, rng, 4, radius=None):
        w0 = np.zeros(L.nw)
        wf = w0.copy()
        wf[F] = rng.normal(size=3) * 1e4
        fx_n = _mass_rhs(new0, x, wf)[1] - _mass_rhs(new0, x, w0)[1]
        fx_r = _mass_rhs(ref0, x, wf)[1] - _mass_rhs(ref0, x, w0)[1]
        assert _rel(fx_n, fx_r) <= RTOL
        if formulation is Formulation.EXACT:  # the shape loads of the force are there
            assert np.max(np.abs(fx_r[3:])) > 1e-6 * np.max(np.abs(fx_r))


def test_general_h1_path(monkeypatch):
    """The formulas for an ``H1`` that is not antisymmetric in its mode indices (data other
    than nodal) give the same result on nodal data, where ``H1`` is antisymmetric."""
    orig = speed_terms.AppendageConstants.of

    def general(*args, **kwargs):
        return dataclasses.replace(orig(*args, **kwargs), H1_antisym=False)

    sc = _random_sc(2)
    ref = NonlinearPlant(sc, ad_reference=True, wheels=WHEELS)
    base = NonlinearPlant(sc, wheels=WHEELS)
    assert all(
        speed_terms.AppendageConstants.of(p.spec, p.inv, sc.bus.com_offset).H1_antisym
        for p in base.parts
    )
    # the casadi functions are built on first use: build these two before the patch
    n_base = base.f_mass_rhs.n_instructions()
    assert ref.f_mass_rhs is not None
    monkeypatch.setattr(speed_terms.AppendageConstants, "of", staticmethod(general))
    new = NonlinearPlant(sc, wheels=WHEELS)
    assert new.f_mass_rhs.n_instructions() > n_base
    rng = np.random.default_rng(3)
    for x, w in _states(new, rng, 5, radius=3e4):
        M_n, r_n = _mass_rhs(new, x, w)
        M_r, r_r = _mass_rhs(ref, x, w)
        assert _rel(M_n, M_r) <= RTOL
        assert _rel(r_n, r_r) <= RTOL


def test_energy_and_momentum_functions_unchanged():
    sc = _mixed_sc()
    new, ref = _pair(sc, wheels=WHEELS)
    rng = np.random.default_rng(9)
    for x, _ in _states(new, rng, 3, radius=None):
        for name in ("f_energy", "f_momentum", "f_com"):
            a = [np.array(v) for v in getattr(new, name).call([x])]
            b = [np.array(v) for v in getattr(ref, name).call([x])]
            for va, vb in zip(a, b, strict=True):
                assert _rel(va, vb) <= RTOL
