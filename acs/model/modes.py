"""Mode analysis: cantilever modes per appendage and coupled system modes.

Cantilever table: frequency, damping, effective masses about the interface (translational
kg, rotational kg m^2) and their fractions (see :mod:`acs.model.truncation`).

System modes: the undamped generalised eigenproblem ``K v = w^2 M v`` of the linearised
second-order model (inertial hold by default), mass-normalised ``v^T M v = 1``; damping
ratios from the eigenvalues of the damped first-order model matched by frequency. For each
mode the *attitude participation* per bus axis is ``v_theta,j^2 / (M^-1)_jj``: the share of
the torque-to-attitude compliance carried by the mode (they sum to 1 over all modes,
rigid ones included), and the kinetic-energy fractions of the attitude, each hinge and each
appendage's modal coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from acs.model.invariants import ModalInvariants
from acs.model.linear_analytic import SecondOrder
from acs.model.nonlinear import Layout
from acs.model.spec import FloatArray


@dataclass(frozen=True, kw_only=True)
class CantileverTable:
    appendage: str
    freq_hz: FloatArray
    zeta: FloatArray
    m_eff_t: FloatArray  # (3, n) kg
    m_eff_r: FloatArray  # (3, n) kg m^2
    frac_t: FloatArray  # (3, n)
    frac_r: FloatArray  # (3, n)
    mass: float
    complete: bool

    def to_dict(self) -> dict[str, object]:
        return {
            "appendage": self.appendage,
            "mass_kg": self.mass,
            "second_order_invariants": self.complete,
            "modes": [
                {
                    "mode": k + 1,
                    "freq_hz": float(self.freq_hz[k]),
                    "zeta": float(self.zeta[k]),
                    "m_eff_t_kg": self.m_eff_t[:, k].tolist(),
                    "m_eff_r_kgm2": self.m_eff_r[:, k].tolist(),
                    "frac_t": self.frac_t[:, k].tolist(),
                    "frac_r": self.frac_r[:, k].tolist(),
                }
                for k in range(self.freq_hz.size)
            ],
        }


def cantilever_table(name: str, inv: ModalInvariants) -> CantileverTable:
    m_t, m_r = inv.effective_mass()
    return CantileverTable(
        appendage=name,
        freq_hz=inv.Omega / (2 * np.pi),
        zeta=inv.zeta,
        m_eff_t=m_t,
        m_eff_r=m_r,
        frac_t=m_t / inv.mass,
        frac_r=m_r / np.diag(inv.I0)[:, None],
        mass=inv.mass,
        complete=inv.complete,
    )


@dataclass(frozen=True, kw_only=True)
class SystemModes:
    freq_hz: FloatArray  # (m,) ascending, rigid-body modes ~0
    zeta: FloatArray  # (m,)
    rigid: np.ndarray  # (m,) bool: frequency below the rigid threshold
    attitude_participation: FloatArray  # (m, 3)
    energy_fractions: dict[str, FloatArray]  # group name -> (m,)
    shapes: FloatArray  # (nz, m) mass-normalised

    def to_dict(self) -> dict[str, object]:
        return {
            "modes": [
                {
                    "mode": k + 1,
                    "freq_hz": float(self.freq_hz[k]),
                    "zeta": float(self.zeta[k]),
                    "rigid": bool(self.rigid[k]),
                    "attitude_participation": self.attitude_participation[k].tolist(),
                    "energy_fractions": {g: float(v[k]) for g, v in self.energy_fractions.items()},
                }
                for k in range(self.freq_hz.size)
            ]
        }


def system_modes(so: SecondOrder, layout: Layout, *, rigid_hz: float = 1e-4) -> SystemModes:
    """Coupled modes of the linearised model (see module docstring)."""
    M, K = so.M, 0.5 * (so.K + so.K.T)
    lam, V = sla.eigh(K, 0.5 * (M + M.T))
    order = np.argsort(lam)
    lam, V = lam[order], V[:, order]
    w = np.sqrt(np.clip(lam, 0.0, None))
    f = w / (2 * np.pi)
    # Damping: eigenvalues of the damped first-order system, matched to each undamped mode
    # by projecting the modal damping (exact for proportional damping, first order otherwise)
    # and refined by the nearest first-order eigenvalue.
    nz = M.shape[0]
    A = np.block(
        [[np.zeros((nz, nz)), np.eye(nz)], [-np.linalg.solve(M, so.K), -np.linalg.solve(M, so.D)]]
    )
    ev = np.linalg.eigvals(A)
    ev = ev[ev.imag >= 0]
    zeta = np.zeros_like(w)
    for k, wk in enumerate(w):
        if wk <= 2 * np.pi * rigid_hz or ev.size == 0:
            continue
        j = int(np.argmin(np.abs(np.abs(ev) - wk)))
        zeta[k] = -ev[j].real / abs(ev[j])
    Minv = np.linalg.inv(M)
    part = V[0:3].T ** 2 / np.diag(Minv)[0:3][None, :]
    groups: dict[str, list[int]] = {"attitude": [0, 1, 2]}
    for i, h in enumerate(layout.hinge_names):
        groups[f"{h}_phi"] = [3 + i]
    for k, a in enumerate(layout.appendage_names):
        sl = layout.modal_slice(k)
        groups[f"{a}_q"] = list(range(3 + sl.start, 3 + sl.stop))
    # Kinetic-energy split of each mode shape: v_g^T (M v)_g.
    MV = M @ V
    frac = {g: np.sum(V[idx] * MV[idx], axis=0) for g, idx in groups.items() if idx}
    return SystemModes(
        freq_hz=f,
        zeta=zeta,
        rigid=f < rigid_hz,
        attitude_participation=part,
        energy_fractions=frac,
        shapes=V,
    )
