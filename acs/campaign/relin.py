"""Relinearisation of a perturbed spacecraft without rebuilding the casadi model.

:func:`acs.model.truncated_model.linear_model` builds the symbolic nonlinear model of every
spacecraft it is given (its casadi Jacobians are most of a relinearisation's cost), trims it
and differentiates it. A campaign sample changes only numbers (masses, inertia, modal
frequencies and damping, hinge angles), never the structure, and about **inertial hold**
(no orbit rate, no gravity gradient) the trim is known in closed form: at rest with no
load the modal coordinates stay undeflected (``q0 = 0``; every term of the modal rows is
proportional to a rate, a deflection or a load), the hinges sit at their angles and the
holding inputs are the hinge springs' torques. The linear equations then come from the
analytic form (:func:`acs.model.linear_analytic.second_order_model`, docs/dynamics.md §5;
exact derivatives, the same equations as the casadi Jacobian to round-off) assembled by the
same :func:`acs.model.linearise.to_state_space`. The result is a
:class:`acs.model.linearise.LinearModel` like :func:`linear_model`'s; the tests compare both
on perturbed samples (``A, B, C`` to 1e-9 relative).

Any other operating point (LVLH, a static correction of the dropped modes) falls back to
:func:`linear_model`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from acs.model.linear_analytic import second_order_model
from acs.model.linearise import (
    LinearModel,
    Method,
    Reference,
    Trim,
    check_mass_matrix,
    to_state_space,
)
from acs.model.nonlinear import Formulation, Layout, PlantPart, plant_parts
from acs.model.spec import Spacecraft
from acs.model.truncated_model import Truncation, linear_model, truncate


@dataclass(frozen=True, kw_only=True)
class _Structure:
    """What :func:`to_state_space` and :func:`pointing_outputs` read from a plant."""

    sc: Spacecraft
    parts: tuple[PlantPart, ...]
    layout: Layout
    formulation: Formulation = Formulation.EXACT
    gravity_gradient: bool = False


def fast_applies(reference: Reference, static_correction: bool) -> bool:
    """Whether :func:`fast_linear_model` uses the closed-form trim: about inertial hold
    without the static correction of dropped modes."""
    return reference is Reference.INERTIAL and not static_correction


def fast_linear_model(
    sc: Spacecraft,
    *,
    reference: Reference = Reference.INERTIAL,
    hinge_angles: dict[str, float] | None = None,
    truncation: Truncation | None = None,
    static_correction: bool = False,
    name: str | None = None,
) -> LinearModel:
    """:func:`acs.model.truncated_model.linear_model` of ``sc`` (exact formulation): about
    inertial hold from the closed-form trim and the analytic second-order form, without
    building the casadi model; through ``linear_model`` otherwise."""
    if not fast_applies(reference, static_correction):
        return linear_model(
            sc,
            reference=reference,
            hinge_angles=hinge_angles,
            truncation=truncation,
            static_correction=static_correction,
            name=name,
        )[0]
    keep, _ = truncate(sc, truncation)
    parts = plant_parts(sc, keep)
    layout = Layout(
        hinge_names=tuple(p.spec.name for p in parts if p.spec.hinged),
        appendage_names=tuple(p.spec.name for p in parts),
        n_modes=tuple(p.inv.n_modes for p in parts),
    )
    angles = dict(hinge_angles or {})
    s0 = np.zeros(layout.ns)
    w0 = np.zeros(3 + layout.nh + 3)
    hinged = [p.spec for p in parts if p.spec.hinged]
    for i, app in enumerate(hinged):
        s0[i] = angles.get(app.name, app.phi_ref)
        # holding torque of the hinge drive: it cancels the spring's, -k (phi - phi_ref)
        w0[3 + i] = -app.k_spring * (s0[i] - app.phi_ref)
    plant = _Structure(sc=sc, parts=parts, layout=layout)
    so = second_order_model(sc, parts, s0, exact=True)
    check_mass_matrix(sc, so.M)
    ss = to_state_space(plant, so, name=name or sc.name, s0=s0)  # type: ignore[arg-type]
    tr = Trim(s0=s0, w0=w0, rate=np.zeros(3), R_hat=None, n2=0.0)
    return LinearModel(
        ss=ss,
        second_order=so,
        trim=tr,
        reference=reference,
        formulation=Formulation.EXACT,
        method=Method.ANALYTIC,
        layout=layout,
    )


__all__ = ["fast_applies", "fast_linear_model"]
