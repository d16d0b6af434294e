"""Plausibility warnings: values that are legal but almost surely a unit mistake.

A model passes every hard check with a bus centre-of-mass offset of 1e30 m or eigenvectors
whose modal masses are 1e79; nothing is wrong with the arithmetic, but no spacecraft looks
like that. :func:`model_warnings` lists such values, naming the field; the model loader
issues each as an :class:`AcsPlausibilityWarning` (the CLI prints ``acs CMD: warning: ...``).
The bounds are generous, orders of magnitude beyond any satellite.
"""

from __future__ import annotations

import warnings

import numpy as np

from acs.model.spec import InterfaceModes, NodalModes, Spacecraft

#: Largest plausible distance (m) of any point of a satellite from the bus reference frame.
MAX_SIZE_M = 1.0e3
#: Largest plausible mass (kg) of a bus or an appendage.
MAX_MASS_KG = 1.0e6
#: Plausible range of the generalised (modal) masses of mass-normalisable modes.
GM_RANGE = (1.0e-12, 1.0e12)


class AcsPlausibilityWarning(UserWarning):
    """A legal value that is almost surely a unit mistake (the message names the field)."""


def model_warnings(sc: Spacecraft) -> list[str]:
    """Plausibility messages for ``sc`` (empty when everything looks like a satellite)."""
    out = []
    b = sc.bus
    if np.linalg.norm(b.com_offset) > MAX_SIZE_M:
        out.append(f"bus: com_offset_m = {b.com_offset.tolist()} m is more than "
                   f"{MAX_SIZE_M:g} m from the bus reference point (units?)")  # fmt: skip
    if b.mass > MAX_MASS_KG:
        out.append(f"bus: mass_kg = {b.mass:g} kg exceeds {MAX_MASS_KG:g} kg (units?)")
    for app in sc.appendages:
        where = f"appendage {app.name!r}"
        if np.linalg.norm(app.point) > MAX_SIZE_M:
            out.append(f"{where}: point_m = {app.point.tolist()} m is more than "
                       f"{MAX_SIZE_M:g} m from the bus (units?)")  # fmt: skip
        data = app.modes
        if isinstance(data, NodalModes):
            far = float(np.max(np.linalg.norm(data.r, axis=1)))
            if far > MAX_SIZE_M:
                out.append(f"{where}: node positions reach {far:.3g} m from the interface "
                           f"(more than {MAX_SIZE_M:g} m: units?)")  # fmt: skip
            mass = float(data.m.sum())
        else:
            assert isinstance(data, InterfaceModes)
            mass = data.mass
        if mass > MAX_MASS_KG:
            out.append(f"{where}: mass {mass:g} kg exceeds {MAX_MASS_KG:g} kg (units?)")
    return out


def generalised_mass_warnings(gm: np.ndarray, where: str) -> list[str]:
    """Generalised masses far outside :data:`GM_RANGE`: eigenvectors of absurd scale."""
    gm = np.asarray(gm, dtype=float)
    if gm.size and (gm.max() > GM_RANGE[1] or gm.min() < GM_RANGE[0]):
        return [f"{where}: generalised_masses range {gm.min():.3g} .. {gm.max():.3g}: modal "
                "masses this far from 1 mean eigenvectors of an absurd scale (units or "
                "normalisation?)"]  # fmt: skip
    return []


def warn(messages: list[str]) -> None:
    for m in messages:
        warnings.warn(m, AcsPlausibilityWarning, stacklevel=3)
