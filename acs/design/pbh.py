"""Uncontrollable and unobservable modes by the Popov-Belevitch-Hautus test, named.

A mode ``lambda`` of ``A`` is uncontrollable from ``B`` iff ``[A - lambda I, B]`` loses rank
(a left eigenvector ``w`` with ``w^H B = 0``), unobservable from ``C`` iff ``[A - lambda I;
C]`` does (a right eigenvector ``v`` with ``C v = 0``). Numerically: eigenvalues closer
than ``cluster_tol`` are grouped, and within a group the number of singular values of the
PBH matrix below ``tol`` times its scale is the number of lost modes. The matrices are
balanced first (states scaled by the column norms of ``A``'s eigenvectors would not help
with defective rigid-body blocks), so ``B`` and ``C`` are normalised to the norm of ``A``.

Each lost mode is named by its frequency and damping, its stability, and its dominant
states: the entries of the null vector (``w`` for controllability, ``v`` for observability)
above 30 % of the largest, e.g. ``uncontrollable mode at 3.389 Hz (zeta 0.005, stable):
wing_plus_y_q4, wing_minus_y_q4``.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from acs.design.riccati import damping_of

__all__ = ["Loss", "ModeLoss", "pbh_losses", "sampled_losses"]


class Loss(enum.Enum):
    UNCONTROLLABLE = "uncontrollable"
    UNOBSERVABLE = "unobservable"


@dataclass(frozen=True, kw_only=True)
class ModeLoss:
    """One mode the PBH test finds uncontrollable or unobservable (``kind``).

    ``eigenvalue`` of the tested matrix (a discrete one when :func:`pbh_losses` is given
    ``dt``; continuous for the losses :func:`sampled_losses` adds), its frequency
    ``freq_hz`` and damping ``zeta``, whether it is asymptotically ``stable``, the PBH
    ``measure`` and the dominant ``states`` of the null vector (at most 6 entries above
    30 % of the largest; see the module docstring).
    """

    kind: Loss
    eigenvalue: complex
    freq_hz: float
    zeta: float
    stable: bool
    measure: float  #: smallest relative singular value of the PBH matrix
    states: tuple[str, ...]
    by_sampling: bool = False  #: lost only in the sampled model (see :func:`sampled_losses`)

    def describe(self) -> str:
        st = "stable" if self.stable else "NOT asymptotically stable"
        how = " (lost by sampling)" if self.by_sampling else ""
        return (
            f"{self.kind.value}{how} mode at {self.freq_hz:.4g} Hz (zeta {self.zeta:.3g}, "
            f"{st}): " + ", ".join(self.states)
        )

    def to_dict(self) -> dict[str, object]:
        return {
            "kind": self.kind.value,
            "freq_hz": self.freq_hz,
            "zeta": self.zeta,
            "stable": self.stable,
            "measure": self.measure,
            "states": list(self.states),
            "by_sampling": self.by_sampling,
            "text": self.describe(),
        }


def _clusters(ev: NDArray[Any], tol: float) -> list[list[int]]:
    order = np.argsort(ev.real + 1e-3 * ev.imag)
    groups: list[list[int]] = []
    for i in order:
        for g in groups:
            if abs(ev[i] - ev[g[0]]) <= tol * (1.0 + abs(ev[g[0]])):
                g.append(int(i))
                break
        else:
            groups.append([int(i)])
    return groups


def pbh_losses(
    A: ArrayLike,
    B: ArrayLike,
    C: ArrayLike,
    *,
    state_names: tuple[str, ...],
    dt: float | None = None,
    tol: float = 1e-9,
    cluster_tol: float = 1e-6,
) -> tuple[ModeLoss, ...]:
    """Uncontrollable (from ``B``) and unobservable (from ``C``) modes of ``A``.

    Parameters
    ----------
    A, B, C
        ``(n, n)``, ``(n, m)``, ``(p, n)``.
    state_names
        ``n`` names used to name the modes.
    dt
        Sample period for a discrete ``A`` (frequencies from ``log(z)/dt``), ``None`` for
        continuous.
    tol
        Relative singular-value threshold of a rank loss.
    cluster_tol
        Relative distance under which eigenvalues are one group.
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    C = np.asarray(C, dtype=float)
    n = A.shape[0]
    if len(state_names) != n:
        raise ValueError(f"need {n} state names, got {len(state_names)}")
    a = max(float(np.linalg.norm(A, 2)), 1e-300)
    Bn = B * (a / max(float(np.linalg.norm(B, 2)), 1e-300))
    Cn = C * (a / max(float(np.linalg.norm(C, 2)), 1e-300))
    ev = np.linalg.eigvals(A)
    out: list[ModeLoss] = []
    for group in _clusters(ev, cluster_tol):
        lam = complex(np.mean(ev[group]))
        if lam.imag < -1e-12 * (1 + abs(lam)):
            continue  # report each complex pair once (from the upper half plane)
        lam_eval = lam if abs(lam.imag) > 1e-12 * (1 + abs(lam)) else complex(lam.real, 0.0)
        M = A - lam_eval * np.eye(n)
        f_hz, zeta = damping_of(lam_eval, dt=dt)
        stable = abs(lam_eval) < 1.0 if dt is not None else lam_eval.real < 0.0
        for kind, P, side in (
            (Loss.UNCONTROLLABLE, np.hstack([M, Bn]), "left"),
            (Loss.UNOBSERVABLE, np.vstack([M, Cn]), "right"),
        ):
            U, s, Vh = np.linalg.svd(P)
            s_rel = s / a
            # rank n expected; the last len(group) singular values are the candidates
            lost = [k for k in range(n - len(group), n) if s_rel[k] < tol]
            for k in lost:
                vec = U[:, k] if side == "left" else Vh[k, :n].conj()
                out.append(
                    ModeLoss(
                        kind=kind,
                        eigenvalue=lam_eval,
                        freq_hz=f_hz if math.isfinite(f_hz) else 0.0,
                        zeta=zeta,
                        stable=bool(stable),
                        measure=float(s_rel[k]),
                        states=_dominant(vec, state_names),
                    )
                )
    return tuple(out)


def _dominant(vec: NDArray[Any], names: tuple[str, ...]) -> tuple[str, ...]:
    mag = np.abs(vec)
    top = float(mag.max()) if mag.size else 0.0
    idx = [int(i) for i in np.argsort(-mag) if mag[i] >= 0.3 * top][:6]
    return tuple(names[i] for i in idx)


def sampled_losses(
    A: ArrayLike,
    B: ArrayLike,
    C: ArrayLike,
    Phi: ArrayLike,
    G: ArrayLike,
    *,
    state_names: tuple[str, ...],
    dt: float,
    tol: float = 1e-9,
) -> tuple[ModeLoss, ...]:
    """Losses of the continuous plant ``(A, B, C)``, then those that only its sampled form
    ``(Phi, G, C)`` adds (sampling destroys controllability of a mode whose frequency is a
    multiple of the sample rate, and aliases modes above Nyquist), named by the frequency
    and damping of the continuous mode ``lambda`` with ``exp(lambda dt)`` nearest.
    """
    cont = pbh_losses(A, B, C, state_names=state_names, tol=tol)
    disc = pbh_losses(Phi, G, C, state_names=state_names, dt=dt, tol=tol)
    ev = np.linalg.eigvals(np.asarray(A, dtype=float))
    out = list(cont)
    for loss in disc:
        j = int(np.argmin(np.abs(np.exp(ev * dt) - loss.eigenvalue)))
        lam = complex(ev[j])
        if lam.imag < 0:
            lam = lam.conjugate()
        f, z = damping_of(lam)
        if any(
            c.kind is loss.kind and abs(c.eigenvalue - lam) <= 1e-6 * (1 + abs(lam)) for c in cont
        ):
            continue
        out.append(
            ModeLoss(
                kind=loss.kind,
                eigenvalue=lam,
                freq_hz=f,
                zeta=z,
                stable=lam.real < 0,
                measure=loss.measure,
                states=loss.states,
                by_sampling=True,
            )
        )
    return tuple(out)
