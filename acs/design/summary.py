"""Machine-readable summary of a designed controller (plain data).

The designed controller: :class:`~acs.design.controller_design.ControllerDesign`.

``design_summary(d)`` returns a JSON-able ``dict``: the design's inputs (model, operating
point, truncation, sampling), the coupled modes of the design plant, the family-specific
results (PD: gains, filters per axis with each notch's phase cost at crossover, rigid-body
crossover and phase margin, the per-mode notch table; LQG: regulator and estimator poles,
Riccati residuals; MPC: QP size, bounds, explicit gain vs LQR), the closed-loop poles on the
truncated sampled plant, the PBH losses, the requirements and the scenarios. ``text_lines``
renders it for the terminal.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from acs.design.controller_design import ControllerDesign, PdNotchDetails, pole_table
from acs.design.filters import FilterChain
from acs.design.lqg import Regulator
from acs.design.mpc import MpcDesign
from acs.design.mpc_qp import CondensedQp, build_qp

__all__ = ["design_summary", "text_lines"]

DEG = 180.0 / math.pi


def _num(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def design_summary(d: ControllerDesign) -> dict[str, Any]:
    """JSON-able summary of the designed controller ``d`` (plain data, no I/O).

    Keys: ``design``, ``description``, ``family``, ``source``, ``model``,
    ``operating_point``, ``sampling``, ``truncation``, ``plant`` (states and coupled
    flexible modes), ``compensator``, ``closed_loop`` (poles on the truncated sampled
    plant), ``losses`` (PBH), ``requirements``, ``scenarios``, ``warnings``, and one of
    ``pd``/``lqg``/``mpc`` (the family's results); :func:`text_lines` renders it.
    """
    spec = d.spec
    m = d.plant.modes
    flex = d.plant.flexible_modes()
    out: dict[str, Any] = {
        "design": spec.name,
        "description": spec.description,
        "family": spec.family.value,
        "source": None if spec.source is None else str(spec.source),
        "model": str(spec.model_path),
        "operating_point": {
            "reference": spec.plant.reference.value,
            "hinge_angles_deg": {k: v * DEG for k, v in spec.plant.hinge_angles.items()},
        },
        "sampling": {
            "rate_hz": 1.0 / d.dt,
            "delay_s": d.sampled.delay,
            "delay_samples": d.sampled.delay / d.dt,
        },
        "truncation": [r.to_dict() for r in d.truncation],
        "plant": {
            "n_states": d.plant.n,
            "inertia_kgm2": d.plant.J.tolist(),
            "hinge_drives": {
                h: {"stiffness_Nm_per_rad": v.stiffness, "damping_Nms_per_rad": v.damping}
                for h, v in d.plant.hinge_drives.items()
            },
            "flexible_modes": [
                {
                    "mode": k + 1,
                    "freq_hz": float(m.freq_hz[k]),
                    "zeta": float(m.zeta[k]),
                    "attitude_participation": m.attitude_participation[k].tolist(),
                }
                for k in flex
            ],
        },
        "compensator": {
            "inputs": list(d.compensator.input_labels),
            "outputs": list(d.compensator.output_labels),
            "n_states": int(d.compensator.nstates),
            "dt": d.dt,
        },
        "closed_loop": {
            "stable": d.stable,
            "max_abs_z": float(np.abs(d.closed_loop_poles).max()),
            "poles": pole_table(d.closed_loop_poles, d.dt, physical=np.linalg.eigvals(d.plant.A))[
                :12
            ],
        },
        "losses": [loss.to_dict() for loss in d.losses],
        "requirements": [r.to_dict() for r in spec.requirements],
        "scenarios": [{"path": str(p), "exists": p.is_file()} for p in spec.scenarios],
        "warnings": list(d.warnings),
    }
    det = d.details
    if isinstance(det, PdNotchDetails):
        out["pd"] = _pd(det, d.dt)
    elif isinstance(det, Regulator):
        out["lqg"] = _lqg(d, det)
    elif isinstance(det, MpcDesign):
        out["mpc"] = _mpc(d, det)
    return out


def _pd(det: PdNotchDetails, dt: float) -> dict[str, Any]:
    c = det.compensator
    g = c.gains
    Kp, Kd, Ki = g.torque_gains(c.J_dec)
    axes = []
    for ax in range(3):
        fc = det.margins[ax].crossover_hz
        chain: FilterChain = c.filters[ax]
        sections = []
        for s in chain.sections:
            row = s.to_dict()
            ph = float(np.angle(s.biquad().discretise(dt).response(np.array([fc]))[0], deg=True))
            row["phase_at_crossover_deg"] = ph
            sections.append({k: (_num(v) if isinstance(v, float) else v) for k, v in row.items()})
        axes.append(
            {
                "axis": "xyz"[ax],
                "omega_n_rad_s": g.omega_n[ax],
                "bandwidth_hz": g.omega_n[ax] / (2 * math.pi),
                "zeta": g.zeta[ax],
                "crossover_hz": fc,
                "rigid_phase_margin_deg": det.margins[ax].phase_margin_deg,
                "filters": sections,
                "filter_phase_at_crossover_deg": float(
                    np.angle(chain.discrete_response(np.array([fc]), dt)[0], deg=True)
                ),
            }
        )
    return {
        "Kp_Nm_per_rad": Kp.tolist(),
        "Kd_Nms_per_rad": Kd.tolist(),
        "Ki_Nm_per_rad_s": Ki.tolist(),
        "integral_ratio": g.integral_ratio,
        "feedforward": c.J_ff is not None,
        "axes": axes,
        "modes": [t.to_dict() for t in det.placement.treatments] if det.placement else [],
        "rounds": det.rounds,
    }


def _lqg(d: ControllerDesign, reg: Regulator) -> dict[str, Any]:
    est = d.estimator
    assert est is not None
    return {
        "regulator_states": list(reg.state_names),
        "K_norm": float(np.linalg.norm(reg.K, 2)),
        "K_attitude_Nm_per_rad": reg.Kx[:, 0:3].tolist(),
        "K_rate_Nms_per_rad": reg.Kx[:, 3:6].tolist(),
        "riccati_residual": reg.lqr.residual,
        "regulator_poles": pole_table(reg.lqr.poles, d.dt)[:10],
        "estimator": _estimator(d),
    }


def _estimator(d: ControllerDesign) -> dict[str, Any]:
    est = d.estimator
    assert est is not None
    return {
        "measurements": list(est.measurement_names),
        "states": len(est.state_names),
        "riccati_residual": est.residual,
        "poles": pole_table(est.poles(), d.dt)[:10],
        "measurement_noise_sigma": np.sqrt(np.diag(est.R)).tolist(),
    }


def _mpc(d: ControllerDesign, det: MpcDesign) -> dict[str, Any]:
    s = det.settings
    qp = build_qp(det.model, s.formulation)
    rel = float(np.abs(det.K - det.K_lqr).max() / max(np.abs(det.K_lqr).max(), 1e-300))
    b = s.bounds
    return {
        "horizon": s.horizon,
        "formulation": s.formulation.value,
        "qp_variables": int(qp.n_var),
        "qp_constraints": int(qp.A.shape[0]),
        "hessian_condition": float(np.linalg.cond(qp.H)) if isinstance(qp, CondensedQp) else None,
        "torque_max_Nm": list(s.torque_max),
        "rate_max_deg_s": None if b.rate_max is None else [v * DEG for v in b.rate_max],
        "momentum_max_Nms": None if b.momentum_max is None else list(b.momentum_max),
        "soft_constraints": b.soft,
        "osqp": {
            "eps_abs": s.eps_abs,
            "eps_rel": s.eps_rel,
            "max_iter": s.max_iter,
            "time_limit_s": s.time_limit,
            "polishing": s.polishing,
        },
        "explicit_gain_vs_lqr_relative": rel,
        "regulator_poles": pole_table(np.linalg.eigvals(det.model.Phi - det.model.G @ det.K), d.dt)[
            :10
        ],
        "estimator": _estimator(d),
    }


def text_lines(s: dict[str, Any]) -> list[str]:
    """Terminal rendering of :func:`design_summary`."""
    L = _plant_lines(s)
    if "pd" in s:
        L += _pd_lines(s["pd"])
    for fam in ("lqg", "mpc"):
        if fam in s:
            L += _state_feedback_lines(fam, s[fam])
    return L + _closing_lines(s)


def _plant_lines(s: dict[str, Any]) -> list[str]:
    """Design, sampling, truncation and the coupled flexible modes."""
    sm = s["sampling"]
    L = [
        f"{s['design']} ({s['family']}): {s['plant']['n_states']} plant states, "
        f"{sm['rate_hz']:g} Hz, delay {1e3 * sm['delay_s']:g} ms; model {s['model']}"
    ]
    for r in s["truncation"]:
        n = len(r["kept"]) + len(r["dropped"])
        L.append(f"  {r['appendage']}: kept {len(r['kept'])}/{n} modes ({r['rule']})")
    fm = s["plant"]["flexible_modes"][:8]
    L.append(
        "  coupled flexible modes [Hz]: "
        + ", ".join(f"{m['freq_hz']:.3f}" for m in fm)
        + (" ..." if len(s["plant"]["flexible_modes"]) > 8 else "")
    )
    return L


def _pd_lines(pd: dict[str, Any]) -> list[str]:
    """Per-axis gains, filters, the gain matrices and the modes the filters act on."""
    L = []
    for a in pd["axes"]:
        L.append(
            f"  axis {a['axis']}: w_n {a['bandwidth_hz']:.4f} Hz, zeta {a['zeta']:.2f}, "
            f"crossover {a['crossover_hz']:.4f} Hz, rigid PM {a['rigid_phase_margin_deg']:.1f}"
            f" deg, filters {a['filter_phase_at_crossover_deg']:+.1f} deg at crossover"
        )
        for f in a["filters"]:
            if f["type"] == "notch":
                L.append(
                    f"    notch {f['label']}: {f['freq_hz']:.4f} Hz, depth {f['depth_db']:.1f}"
                    f" dB, Q {f['q']:.2f}, zeta_p {f['zeta_p']:.3f}, "
                    f"{f['phase_at_crossover_deg']:+.2f} deg at crossover"
                )
            else:
                L.append(f"    {f['label']}: {f['freq_hz']:.4f} Hz, zeta {f['zeta']:.3f}")
    L.append(
        "  Kp [N m/rad] diag: "
        + ", ".join(f"{pd['Kp_Nm_per_rad'][i][i]:.4g}" for i in range(3))
        + "; Kd [N m s/rad] diag: "
        + ", ".join(f"{pd['Kd_Nms_per_rad'][i][i]:.4g}" for i in range(3))
    )
    for t in pd["modes"]:
        if (t["peak_db_unfiltered"] or -math.inf) > -20:
            L.append(
                f"    mode {t['mode']} ({t['freq_hz']:.3f} Hz) axis {t['axis']}: peak "
                f"{t['peak_db_unfiltered']:+.1f} -> {t['peak_db']:+.1f} dB, {t['action']}"
            )
    return L


def _state_feedback_lines(fam: str, f: dict[str, Any]) -> list[str]:
    """The LQR or MPC regulator and its estimator (``fam`` = ``"lqg"`` or ``"mpc"``)."""
    if fam == "mpc":
        L = [
            f"  MPC: horizon {f['horizon']}, {f['formulation']} QP "
            f"({f['qp_variables']} variables, {f['qp_constraints']} constraints), |T| <= "
            + ", ".join(f"{v:.3g}" for v in f["torque_max_Nm"])
            + f" N m; explicit gain = LQR to {f['explicit_gain_vs_lqr_relative']:.1e}"
        ]
    else:
        L = [f"  LQR: |K| = {f['K_norm']:.4g}, Riccati residual {f['riccati_residual']:.1e}"]
    L.append("    regulator poles (slowest): " + _poles(f["regulator_poles"][:4]))
    e = f["estimator"]
    L.append(
        f"    estimator from {', '.join(e['measurements'])}; residual "
        f"{e['riccati_residual']:.1e}; slowest poles " + _poles(e["poles"][:4])
    )
    return L


def _closing_lines(s: dict[str, Any]) -> list[str]:
    """Closed-loop stability, losses, requirement/scenario counts and warnings."""
    cl = s["closed_loop"]
    L = [
        f"  closed loop (truncated, sampled): {'stable' if cl['stable'] else 'UNSTABLE'},"
        f" max |z| = {cl['max_abs_z']:.6f}; slowest: " + _poles(cl["poles"][:4])
    ]
    for loss in s["losses"]:
        L.append(f"  note: {loss['text']}")
    L.append(
        f"  requirements: {len(s['requirements'])}; scenarios: "
        + (
            ", ".join(
                p["path"].rsplit("/", 1)[-1] + ("" if p["exists"] else " (missing)")
                for p in s["scenarios"]
            )
            or "none"
        )
    )
    for w in s["warnings"]:
        L.append(f"warning: {w}")
    return L


def _poles(rows: list[dict[str, float]]) -> str:
    return ", ".join(f"{r['freq_hz']:.4g} Hz/{r['zeta']:.2f}" for r in rows)
