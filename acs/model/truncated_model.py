"""The truncated linear model of a spacecraft: truncate, build and linearise it in one call.

:func:`linear_model` is what the CLI and the design code use: it applies the truncation
rules per appendage, builds the nonlinear model of the kept modes, trims and linearises it
at the operating point, and optionally adds the static (residual-flexibility) correction of
the dropped modes to the pointing outputs.

Static correction: a dropped mode ``d`` responds quasi-statically,
``z_d = K_dd^-1 (B_d w - M_dk z_k'' - D_dk z_k' - K_dk z_k)`` (its own inertia and damping
neglected), with ``z_k''`` from the truncated model. Its elastic rotation at each pointing
node is added to the pointing outputs, which makes them depend on the inputs (a ``D``
feedthrough), as it should for a non-collocated output.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from acs.errors import AcsInputError
from acs.model.linearise import (
    LinearModel,
    Method,
    OperatingPoint,
    Reference,
    analytic_second_order,
    jacobian_second_order,
    linearise,
    state_order,
    trim,
)
from acs.model.nonlinear import Formulation, NonlinearPlant
from acs.model.spec import Spacecraft
from acs.model.truncation import TruncationReport, TruncationRule, select_modes


@dataclass(frozen=True, kw_only=True)
class Truncation:
    """Rules by appendage name; ``default`` applies to appendages not named."""

    default: TruncationRule | None = None
    per_appendage: dict[str, TruncationRule] | None = None

    def rule_for(self, name: str) -> TruncationRule | None:
        if self.per_appendage and name in self.per_appendage:
            return self.per_appendage[name]
        return self.default


def truncate(
    sc: Spacecraft, truncation: Truncation | None
) -> tuple[dict[str, np.ndarray], tuple[TruncationReport, ...]]:
    """Indices of the kept modes per appendage and the truncation reports."""
    from acs.model.nonlinear import plant_parts

    names = {a.name for a in sc.appendages}
    for n in (truncation.per_appendage or {}) if truncation else {}:
        if n not in names:
            raise AcsInputError(f"--truncate: no appendage {n!r}; have {sorted(names)}")
    reports = []
    keep = {}
    for part in plant_parts(sc):
        rep = select_modes(
            part.spec.name, part.inv, truncation.rule_for(part.spec.name) if truncation else None
        )
        reports.append(rep)
        keep[part.spec.name] = np.array(rep.kept, dtype=np.int64)
    return keep, tuple(reports)


def linear_model(
    sc: Spacecraft,
    *,
    reference: Reference = Reference.INERTIAL,
    hinge_angles: dict[str, float] | None = None,
    truncation: Truncation | None = None,
    formulation: Formulation = Formulation.EXACT,
    method: Method = Method.AD,
    static_correction: bool = False,
    name: str | None = None,
) -> tuple[LinearModel, tuple[TruncationReport, ...]]:
    """Truncate, linearise (:func:`acs.model.linearise.linearise`) and name the plant (see
    module docstring)."""
    keep, reports = truncate(sc, truncation)
    op = OperatingPoint(reference=reference, hinge_angles=dict(hinge_angles or {}))
    # Gravity gradient only where the operating point uses it (LVLH): inertial hold excludes
    # it, and building the plant once saves a second symbolic build.
    gg = reference is Reference.LVLH and sc.orbit is not None
    plant = NonlinearPlant(sc, formulation=formulation, keep=keep, gravity_gradient=gg)
    lin = linearise(plant, op, method=method, name=name or sc.name)
    if static_correction and any(r.dropped for r in reports):
        lin = _with_static_correction(sc, lin, plant, op, keep, formulation)
    return lin, reports


def _with_static_correction(
    sc: Spacecraft,
    lin: LinearModel,
    plant: NonlinearPlant,
    op: OperatingPoint,
    keep: dict[str, np.ndarray],
    formulation: Formulation,
) -> LinearModel:
    full = NonlinearPlant(sc, formulation=formulation, gravity_gradient=plant.gravity_gradient)
    tr_f = trim(full, op, method=lin.method)
    so_f = (
        jacobian_second_order(full, op, tr_f)
        if lin.method is Method.AD
        else analytic_second_order(full, tr_f)
    )
    Lf = full.layout
    # Full coordinate index of each kept coordinate z_k = (theta, phi, kept modes).
    kept_idx = list(range(3 + Lf.nh))
    dropped_idx = []
    for k, part in enumerate(full.parts):
        sl = Lf.modal_slice(k)
        kset = set(keep[part.spec.name].tolist())
        for j in range(part.inv.n_modes):
            (kept_idx if j in kset else dropped_idx).append(3 + sl.start + j)
    if not dropped_idx:
        return lin
    ki, di = np.array(kept_idx), np.array(dropped_idx)
    M, D, K, B = so_f.M, so_f.D, so_f.K, so_f.B
    so = lin.second_order
    # z_k'' = -Mk^-1 (Kk z + Dk z') + Mk^-1 Bk w   on the natural state (z, z').
    acc_x = -np.linalg.solve(so.M, np.hstack([so.K, so.D]))
    acc_w = np.linalg.solve(so.M, so.B)
    Kdd_inv = np.linalg.inv(K[np.ix_(di, di)])
    G_x = -Kdd_inv @ (M[np.ix_(di, ki)] @ acc_x + np.hstack([K[np.ix_(di, ki)], D[np.ix_(di, ki)]]))
    G_w = Kdd_inv @ (B[di] - M[np.ix_(di, ki)] @ acc_w)
    perm, _ = state_order(plant)
    G_x = G_x[:, perm]
    # Elastic rotation of the dropped modes at each pointing node.
    rows, n_rows = [], 0
    ih = 0
    for k, part in enumerate(full.parts):
        app = part.spec
        C = app.dcm(float(tr_f.s0[ih]) if app.hinged else None)
        ih += app.hinged
        sl = Lf.modal_slice(k)
        for node in app.pointing_nodes.values():
            i = int(np.flatnonzero(app.modes.node_ids == node)[0])
            R = np.zeros((3, di.size))
            for c, d in enumerate(di):
                if sl.start <= d - 3 < sl.stop:
                    R[:, c] = C @ app.modes.phi_r[i][:, d - 3 - sl.start]
            rows.append(R)
            n_rows += 3
    sys = lin.ss
    Cn, Dn = np.array(sys.C), np.array(sys.D)
    Cp = np.vstack(rows)
    n_out = Cn.shape[0]
    Cn[n_out - n_rows :] += Cp @ G_x
    Dn[n_out - n_rows :] += Cp @ G_w
    return replace(lin, ss=sys.with_output(Cn, Dn))
