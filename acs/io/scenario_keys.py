"""The one ``[initial]`` vocabulary of open- and closed-loop scenario files (docs/scenarios.md).

Open-loop files (``acs simulate``) used other names for the same initial state before; those
names are rejected with a message naming the key that replaced them.
"""

from __future__ import annotations

from acs.io.toml_schema import Table

__all__ = ["RENAMED_INITIAL_KEYS", "reject_renamed"]

#: Old open-loop ``[initial]`` key -> the key both scenario formats use now.
RENAMED_INITIAL_KEYS = {
    "attitude_quat": "quaternion",
    "rate_deg_s": "omega_deg_s",
    "hinge_angle_deg": "hinge_angles_deg",
    "hinge_rate_deg_s": "hinge_rates_deg_s",
    "modal_rate": "modal_rates",
}


def reject_renamed(t: Table) -> None:
    """Raise the table's error for the first old ``[initial]`` key it has."""
    for old, new in RENAMED_INITIAL_KEYS.items():
        if t.has(old):
            raise t.error(
                f"unknown key {t.name(old)!r} (did you mean {new!r}? the scenario "
                f"vocabulary of docs/scenarios.md renamed it)"
            )
