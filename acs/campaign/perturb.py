"""Physical perturbations of a spacecraft and of its loop, by parameter name.

Parameter names (``docs/campaigns.md``; ``<a>`` an appendage, ``<h>`` a hinged appendage,
``<k>`` a 1-based mode number, ``<ax>`` one of ``x, y, z``):

=====================================  ============================================================
``bus.mass_scale``                     bus mass factor
``bus.inertia_scale``                  bus inertia factor (the whole tensor)
``bus.second_moment_scale.<ax>``       factor on the bus's second moment of mass along ``<ax>``
``bus.inertia_rotation_deg.<ax>``      rotation of the bus inertia tensor about ``<ax>`` (deg)
``bus.com_offset_m.<ax>``              added to the bus centre-of-mass position (m)
``appendage.<a>.mass_scale``           appendage mass factor (stiffness kept: frequencies / sqrt)
``appendage.<a>.freq_scale``           every cantilever frequency of ``<a>``
``appendage.<a>.freq_scale.<k>``       cantilever frequency ``<k>`` of ``<a>``
``appendage.<a>.damping_scale``        every modal damping ratio of ``<a>``
``appendages.<field>``                 the same field for every appendage at once
``hinge.<h>.angle_deg``                hinge angle of ``<h>`` (deg)
``hinges.angle_deg``                   every hinge at the same angle (deg)
``delay_s``                            computational delay (s)
``star_tracker.latency_s``             star-tracker latency on ``theta_*`` (s)
``actuator.torque_scale[.<ax>]``       torque scale factor (all axes or one)
``actuator.misalignment_deg.<ax>``     small rotation of the applied torque about ``<ax>`` (deg)
``sensor.attitude_scale[.<ax>]``       scale factor of the measured attitude
``sensor.rate_scale[.<ax>]``           scale factor of the measured rate
``sensor.misalignment_deg.<ax>``       small rotation of the measured attitude and rate (deg)
=====================================  ============================================================

The inertia perturbation keeps the tensor physical by construction: it acts on the
**second-moment matrix** ``Sigma = tr(J)/2 I - J`` (``Sigma = sum m r r^T`` of the mass
distribution, positive semi-definite exactly when ``J`` is positive definite with principal
moments obeying the triangle inequality) by a congruence ``Sigma' = s T Sigma T^T`` with
``T = R diag(sqrt(c))`` (``R`` the rotation, ``c`` the second-moment factors, ``s`` the
inertia factor), which keeps ``Sigma'`` positive semi-definite for any positive factors; then
``J' = tr(Sigma') I - Sigma'``.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Mapping
from dataclasses import replace

import numpy as np

from acs.errors import AcsInputError
from acs.model.spec import (
    Appendage,
    Bus,
    InterfaceModes,
    NodalModes,
    Spacecraft,
    rotation_matrix,
)

AXES = ("x", "y", "z")
_AX = r"(x|y|z)"
#: name pattern -> kind. Appendage and hinge names are checked against the model.
PATTERNS: tuple[tuple[str, str], ...] = (
    (r"bus\.mass_scale", "factor"),
    (r"bus\.inertia_scale", "factor"),
    (rf"bus\.second_moment_scale\.{_AX}", "factor"),
    (rf"bus\.inertia_rotation_deg\.{_AX}", "value"),
    (rf"bus\.com_offset_m\.{_AX}", "value"),
    (r"appendages?(\.[^.]+)?\.(mass_scale|damping_scale)", "factor"),
    (r"appendages?(\.[^.]+)?\.freq_scale(\.[1-9][0-9]*)?", "factor"),
    (r"hinges?(\.[^.]+)?\.angle_deg", "value"),
    (r"delay_s", "nonnegative"),
    (r"star_tracker\.latency_s", "nonnegative"),
    (rf"actuator\.torque_scale(\.{_AX})?", "factor"),
    (rf"actuator\.misalignment_deg\.{_AX}", "value"),
    (rf"sensor\.(attitude|rate)_scale(\.{_AX})?", "factor"),
    (rf"sensor\.misalignment_deg\.{_AX}", "value"),
)


#: the forms of :data:`PATTERNS`, for messages.
FORMS = (
    "bus.mass_scale",
    "bus.inertia_scale",
    "bus.second_moment_scale.AX",
    "bus.inertia_rotation_deg.AX",
    "bus.com_offset_m.AX",
    "appendage.NAME.mass_scale",
    "appendage.NAME.freq_scale[.K]",
    "appendage.NAME.damping_scale",
    "appendages.mass_scale",
    "appendages.freq_scale[.K]",
    "appendages.damping_scale",
    "hinge.NAME.angle_deg",
    "hinges.angle_deg",
    "delay_s",
    "star_tracker.latency_s",
    "actuator.torque_scale[.AX]",
    "actuator.misalignment_deg.AX",
    "sensor.attitude_scale[.AX]",
    "sensor.rate_scale[.AX]",
    "sensor.misalignment_deg.AX",
)


def parameter_kind(name: str, sc: Spacecraft) -> str:
    """``"factor"`` (must stay > 0), ``"nonnegative"`` or ``"value"``; raises
    :class:`AcsInputError` for an unknown name or an appendage/hinge the model lacks."""
    for pat, kind in PATTERNS:
        m = re.fullmatch(pat, name)
        if not m:
            continue
        head = name.split(".")[0]
        if head in ("appendage", "hinge"):
            who = name.split(".")[1]
            pool = [a.name for a in (sc.hinged if head == "hinge" else sc.appendages)]
            if who not in pool:
                raise AcsInputError(
                    f"parameter {name!r}: the model has no {'hinged ' * (head == 'hinge')}"
                    f"appendage {who!r}; have {pool}"
                )
        elif head in ("appendages", "hinges") and len(name.split(".")) > 2 + (
            "freq_scale." in name
        ):
            break
        if ".freq_scale." in name:
            k = int(name.rsplit(".", 1)[1])
            apps = sc.appendages if head == "appendages" else [sc.appendage(name.split(".")[1])]
            n_min = min(a.modes.Omega.size for a in apps)
            if k > n_min:
                raise AcsInputError(f"parameter {name!r}: mode {k} > {n_min} modes")
        return kind
    close = difflib.get_close_matches(name, FORMS, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    raise AcsInputError(f"unknown parameter {name!r}{hint}; known forms: {', '.join(FORMS)}")


def physical_inertia(
    J: np.ndarray,
    *,
    scale: float | np.ndarray = 1.0,
    second_moment_scale: np.ndarray | None = None,
    rotation: np.ndarray | None = None,
) -> np.ndarray:
    """``J`` perturbed through its second-moment matrix ``Sigma = tr(J)/2 I - J``:
    ``Sigma' = scale T Sigma T^T`` with ``T = R diag(sqrt(c))``, then
    ``J' = tr(Sigma') I - Sigma'``, which stays physical for any positive factors (see the
    module docstring).

    Parameters
    ----------
    J : (3, 3) kg m^2, a physical inertia tensor.
    scale : factor on the whole tensor (> 0), scalar or ``(...)`` for a batch.
    second_moment_scale : ``(3,)`` or ``(..., 3)`` factors ``c`` (> 0) on ``Sigma`` along the
        bus axes.
    rotation : ``(3, 3)`` or ``(..., 3, 3)`` rotation ``R`` of the tensor.

    Returns
    -------
    ``(3, 3)``, or ``(..., 3, 3)`` for a batch.
    """
    J = np.asarray(J, float)
    sigma = 0.5 * np.trace(J) * np.eye(3) - J
    c = np.ones(3) if second_moment_scale is None else np.asarray(second_moment_scale, float)
    T = np.sqrt(c)[..., None, :] * np.eye(3)  # diag(sqrt(c)), batched
    if rotation is not None:
        T = np.asarray(rotation, float) @ T
    s = T @ sigma @ np.swapaxes(T, -1, -2) * np.asarray(scale, float)[..., None, None]
    s = 0.5 * (s + np.swapaxes(s, -1, -2))
    tr = np.trace(s, axis1=-2, axis2=-1)
    return tr[..., None, None] * np.eye(3) - s


def _rotvec_matrix(deg: np.ndarray) -> np.ndarray:
    v = np.radians(np.asarray(deg, float))
    a = float(np.linalg.norm(v))
    return np.eye(3) if a == 0.0 else rotation_matrix(v / a, a)


def _vec(values: Mapping[str, float], prefix: str, default: float) -> np.ndarray:
    return np.array([values.get(f"{prefix}.{ax}", default) for ax in AXES], float)


def _bus(bus: Bus, v: Mapping[str, float]) -> Bus:
    J = physical_inertia(
        bus.J,
        scale=v.get("bus.inertia_scale", 1.0),
        second_moment_scale=_vec(v, "bus.second_moment_scale", 1.0),
        rotation=_rotvec_matrix(_vec(v, "bus.inertia_rotation_deg", 0.0)),
    )
    return Bus(
        mass=bus.mass * v.get("bus.mass_scale", 1.0),
        J=J,
        com_offset=bus.com_offset + _vec(v, "bus.com_offset_m", 0.0),
    )


def _field(v: Mapping[str, float], app: str, field: str) -> float:
    return v.get(f"appendages.{field}", 1.0) * v.get(f"appendage.{app}.{field}", 1.0)


def _appendage(app: Appendage, v: Mapping[str, float]) -> Appendage:
    m = app.modes
    n = m.Omega.size
    fs = np.full(n, _field(v, app.name, "freq_scale"))
    for k in range(n):
        fs[k] *= _field(v, app.name, f"freq_scale.{k + 1}")
    ms = _field(v, app.name, "mass_scale")
    zs = _field(v, app.name, "damping_scale")
    omega = m.Omega * fs / math.sqrt(ms)  # stiffness kept under a mass factor
    new: NodalModes | InterfaceModes
    if isinstance(m, NodalModes):
        new = replace(
            m,
            m=m.m * ms,
            j=None if m.j is None else m.j * ms,
            Omega=omega,
            zeta=m.zeta * zs,
        )
    elif isinstance(m, InterfaceModes):
        new = replace(
            m,
            mass=m.mass * ms,
            S0=m.S0 * ms,
            I0=m.I0 * ms,
            M_q=m.M_q * ms,
            P_t=m.P_t * ms,
            P_r=m.P_r * ms,
            Omega=omega,
            zeta=m.zeta * zs,
        )
    else:  # pragma: no cover - the model has only these two
        raise TypeError(type(m))
    return replace(app, modes=new)


def perturbed_spacecraft(sc: Spacecraft, values: Mapping[str, float]) -> Spacecraft:
    """``sc`` with the bus and appendage parameters of ``values`` applied (parameter names
    in the module docstring; hinge, delay, actuator and sensor parameters are ignored
    here)."""
    return replace(
        sc,
        bus=_bus(sc.bus, values),
        appendages=tuple(_appendage(a, values) for a in sc.appendages),
    )


def hinge_angles(sc: Spacecraft, values: Mapping[str, float]) -> dict[str, float]:
    """Hinge angles (rad) named by ``values`` (``hinges.angle_deg`` then per hinge)."""
    out: dict[str, float] = {}
    for a in sc.hinged:
        deg = values.get(f"hinge.{a.name}.angle_deg", values.get("hinges.angle_deg"))
        if deg is not None:
            out[a.name] = math.radians(deg)
    return out


def actuator_matrix(values: Mapping[str, float]) -> np.ndarray:
    """``A`` with applied torque ``= A @ commanded``: misalignment rotation times the
    per-axis scale factors."""
    s = values.get("actuator.torque_scale", 1.0) * _vec(values, "actuator.torque_scale", 1.0)
    return _rotvec_matrix(_vec(values, "actuator.misalignment_deg", 0.0)) @ np.diag(s)


def sensor_matrices(values: Mapping[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """``(S_theta, S_omega)``, measured ``= S @ true`` for attitude and rate."""
    R = _rotvec_matrix(_vec(values, "sensor.misalignment_deg", 0.0)).T  # body -> sensor
    st = values.get("sensor.attitude_scale", 1.0) * _vec(values, "sensor.attitude_scale", 1.0)
    sw = values.get("sensor.rate_scale", 1.0) * _vec(values, "sensor.rate_scale", 1.0)
    return np.diag(st) @ R, np.diag(sw) @ R


__all__ = [
    "actuator_matrix",
    "hinge_angles",
    "parameter_kind",
    "perturbed_spacecraft",
    "physical_inertia",
    "sensor_matrices",
]
