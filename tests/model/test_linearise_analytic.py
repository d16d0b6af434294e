"""``Method.ANALYTIC`` builds no casadi Jacobian, and trims to the same point as ``Method.AD``.

Oracle: the AD trim (Newton on the casadi Jacobian) on the same plant; both iterate on the
same residual with the exact stiffness, so the roots agree to the iteration's tolerance.
"""

from __future__ import annotations

import casadi
import numpy as np
import pytest

from acs.model.linearise import Method, OperatingPoint, Reference, linearise, trim
from acs.model.nonlinear import NonlinearPlant
from tests.model.conftest_models import seed_sat

CASES = [
    (Reference.INERTIAL, {"panel": 0.7}),
    (Reference.LVLH, {"panel": 0.4}),  # centrifugal + gravity-gradient modal loads: Newton runs
]


@pytest.mark.parametrize(("reference", "angles"), CASES)
def test_analytic_trim_equals_ad_trim(reference: Reference, angles: dict[str, float]) -> None:
    sc = seed_sat()
    op = OperatingPoint(reference=reference, hinge_angles=angles)
    gg = reference is Reference.LVLH
    ad = trim(NonlinearPlant(sc, gravity_gradient=gg), op, method=Method.AD)
    an = trim(NonlinearPlant(sc, gravity_gradient=gg), op, method=Method.ANALYTIC)
    nh = 1
    if reference is Reference.LVLH:
        assert np.max(np.abs(ad.s0[nh:])) > 0  # the modes deflect: the iteration is exercised
    # Newton stops at a modal residual of 1e-13 of the largest: 1e-12 of the largest
    # deflection / torque leaves room for the last step's rounding.
    np.testing.assert_allclose(an.s0, ad.s0, rtol=0, atol=1e-12 * max(1e-30, np.abs(ad.s0).max()))
    np.testing.assert_allclose(an.w0, ad.w0, rtol=0, atol=1e-12 * max(1e-30, np.abs(ad.w0).max()))


@pytest.mark.parametrize(("reference", "angles"), CASES)
def test_analytic_linearise_builds_no_jacobian(
    reference: Reference, angles: dict[str, float], monkeypatch: pytest.MonkeyPatch
) -> None:
    plant = NonlinearPlant(seed_sat(), gravity_gradient=reference is Reference.LVLH)
    op = OperatingPoint(reference=reference, hinge_angles=angles)
    # the plant's own casadi functions are built on first use; their kinematics Jacobian
    # belongs to the simulator, not to the linearisation: build them before the probe
    assert plant.f_xdot is not None

    def no_ad(*a: object, **k: object) -> None:
        raise AssertionError("casadi.jacobian called by the analytic linearisation")

    monkeypatch.setattr(casadi, "jacobian", no_ad)
    lin = linearise(plant, op, method=Method.ANALYTIC)
    assert lin.sys.nstates > 0
    monkeypatch.undo()
    # the probe can fail: the AD method does call casadi.jacobian
    monkeypatch.setattr(casadi, "jacobian", no_ad)
    with pytest.raises(AssertionError, match="casadi.jacobian called"):
        linearise(NonlinearPlant(seed_sat(), gravity_gradient=reference is Reference.LVLH), op)


def test_analytic_linearisation_about_inertial_hold_needs_no_casadi_model() -> None:
    """About inertial hold the trim residual is the potential's gradient (no casadi model):
    the plant's casadi functions are never built, and the result equals the AD route's
    (second oracle: the casadi Jacobians of the full model; 1e-12 of each matrix's largest
    entry -- both are exact derivatives, measured 1.2e-16 -- and 1e-12 N m on the trim)."""
    plant = NonlinearPlant(seed_sat())
    op = OperatingPoint(reference=Reference.INERTIAL, hinge_angles={"panel": 0.7})
    lin = linearise(plant, op, method=Method.ANALYTIC)
    assert "f_mass_rhs" not in plant.__dict__ and "f_xdot" not in plant.__dict__
    ref = linearise(NonlinearPlant(seed_sat()), op, method=Method.AD)
    for name in ("M", "D", "K", "B"):
        a, b = getattr(lin.second_order, name), getattr(ref.second_order, name)
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * np.abs(b).max(), err_msg=name)
    np.testing.assert_allclose(lin.trim.w0, ref.trim.w0, rtol=0, atol=1e-12)
    assert np.abs(lin.trim.w0[3]) > 0  # the spring is held off its rest angle
    assert plant.f_xdot is not None and "f_mass_rhs" in plant.__dict__  # built on demand
