"""A hub and a hinged rigid panel on a spring and damper (the Basilisk comparison case).

The same physics is written for acs as a model file and an open-loop scenario (TOML, via the
documented formats: docs/model-format.md §6.6, docs/scenarios.md §2) and, in
``tests/benchmarks/bench_basilisk.py``, for Basilisk's ``spacecraft`` with a
``spinningBodyOneDOFStateEffector``. Bus axes ``B`` are the hub's frame; the panel's frame is
``B`` at zero hinge angle (identity orientation), so every vector below is in bus axes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, kw_only=True)
class HubPanel:
    """Hub + hinged rigid panel, SI units, bus axes."""

    hub_mass: float = 750.0  # kg
    hub_com: tuple[float, float, float] = (0.02, -0.01, 0.05)  # m, from the bus origin
    hub_inertia: tuple[tuple[float, ...], ...] = (  # kg m^2 about the hub CoM
        (900.0, -12.0, 8.0),
        (-12.0, 800.0, 5.0),
        (8.0, 5.0, 600.0),
    )
    hinge_point: tuple[float, float, float] = (0.8, 0.0, 0.1)  # m, from the bus origin
    hinge_axis: tuple[float, float, float] = (0.0, 0.98480775301220802, 0.17364817766693033)
    panel_mass: float = 40.0  # kg
    panel_com: tuple[float, float, float] = (1.5, 0.0, 0.0)  # m, from the hinge point
    panel_inertia: tuple[tuple[float, ...], ...] = (  # kg m^2 about the panel CoM
        (7.5, 0.3, 0.0),
        (0.3, 30.0, 0.0),
        (0.0, 0.0, 37.5),
    )
    spring: float = 50.0  # N m / rad, neutral at zero angle
    damper: float = 0.1  # N m s / rad
    omega0: tuple[float, float, float] = (0.01, -0.005, 0.02)  # rad/s, bus axes
    theta0: float = np.deg2rad(5.0)  # rad
    theta_dot0: float = 0.0  # rad/s


def _vec(v: tuple[float, ...]) -> str:
    return "[" + ", ".join(repr(float(x)) for x in v) + "]"


def _mat(m: tuple[tuple[float, ...], ...]) -> str:
    return "[" + ", ".join(_vec(r) for r in m) + "]"


def model_toml(c: HubPanel) -> str:
    """The acs model file of ``c``."""
    rigid = (
        f"{{ mass_kg = {c.panel_mass!r}, com_m = {_vec(c.panel_com)}, "
        f"inertia_kgm2 = {_mat(c.panel_inertia)} }}"
    )
    return f"""schema_version = 1
name = "hub_panel"
description = "hub + hinged rigid panel on a spring and damper (tests/sim/hub_panel.py)"

[bus]
mass_kg = {c.hub_mass!r}
inertia_kgm2 = {_mat(c.hub_inertia)}
com_offset_m = {_vec(c.hub_com)}

[[appendage]]
name = "panel"
kind = "hinged"
point_m = {_vec(c.hinge_point)}
axis = {_vec(c.hinge_axis)}
spring_Nm_per_rad = {c.spring!r}
damper_Nms_per_rad = {c.damper!r}

[appendage.modal_data]
rigid = {rigid}
"""


def scenario_toml(c: HubPanel, *, duration: float, output_step: float = 0.1) -> str:
    """The acs open-loop scenario: free motion from ``c``'s initial state (the step is left
    to the default rule or ``--step``)."""
    deg = np.rad2deg
    return f"""schema_version = 1
description = "free motion of the hub + panel"
duration_s = {duration!r}
output_step_s = {output_step!r}

[initial]
quaternion = [1.0, 0.0, 0.0, 0.0]
omega_deg_s = {_vec(tuple(deg(np.array(c.omega0))))}
hinge_angles_deg = {{ panel = {float(deg(c.theta0))!r} }}
hinge_rates_deg_s = {{ panel = {float(deg(c.theta_dot0))!r} }}
"""


def attitude_error(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Rotation angle (rad) between attitude quaternions (rows, scalar first), sign-free and
    accurate for small angles: twice the norm of the vector part of ``q1^-1 q2``."""
    w1, v1 = q1[:, 0], q1[:, 1:]
    w2, v2 = q2[:, 0], q2[:, 1:]
    v = w1[:, None] * v2 - w2[:, None] * v1 - np.cross(v1, v2)
    return 2.0 * np.arcsin(np.minimum(1.0, np.linalg.norm(v, axis=1)))
