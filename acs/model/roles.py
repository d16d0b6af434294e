"""What each state of a linear model is, from the model's structure (never from its label).

The linear state vector (:func:`acs.model.linearise.state_order`) is ``theta (3), omega (3),
then (phi, phi_dot) per hinge, then (q, q_dot) per appendage``. Its signal names are built
from user-chosen hinge and appendage names, so a name must never be parsed back to decide
what a state is (a hinge named ``solar_quad`` has a rate ``solar_quad_phi_dot`` that ends in
``_dot`` and contains ``_q``; an appendage named ``omega_boom`` has modal coordinates
``omega_boom_q1`` that start with ``omega_``). :func:`state_roles` lays the roles out from the
:class:`acs.model.nonlinear.Layout` instead, in the same order as the state vector, and
:meth:`StateRoles.indices` answers "which states are modal rates" by role.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from acs.model.nonlinear import Layout

__all__ = ["POSITIONS", "RATES", "Role", "StateRoles", "state_roles"]


class Role(enum.Enum):
    """Physical role of a linear-model state."""

    ATTITUDE = "attitude"  #: ``theta`` (rad), bus rotation from the reference frame
    RATE = "rate"  #: ``omega`` (rad/s), bus rate relative to the reference frame
    HINGE_ANGLE = "hinge_angle"  #: ``phi`` of a hinge (rad)
    HINGE_RATE = "hinge_rate"  #: ``phi_dot`` of a hinge (rad/s)
    MODAL = "modal"  #: modal coordinate ``q`` of an appendage (kg^0.5 m)
    MODAL_RATE = "modal_rate"  #: its rate ``q_dot``


#: Roles of the coordinates ``z = (theta, phi, q)`` of the second-order form.
POSITIONS = (Role.ATTITUDE, Role.HINGE_ANGLE, Role.MODAL)
#: Roles of their rates ``z_dot``.
RATES = (Role.RATE, Role.HINGE_RATE, Role.MODAL_RATE)


@dataclass(frozen=True, kw_only=True)
class StateRoles:
    """Role of every state, in state order.

    Attributes
    ----------
    roles : tuple of Role
        One per state.
    owners : tuple of str
        The body axis (``"x"``, ``"y"``, ``"z"``) of attitude and rate states, the hinge
        name of hinge states, the appendage name of modal states.
    """

    roles: tuple[Role, ...]
    owners: tuple[str, ...]

    def __post_init__(self) -> None:
        if len(self.roles) != len(self.owners):
            raise ValueError(f"{len(self.roles)} roles but {len(self.owners)} owners")

    def __len__(self) -> int:
        return len(self.roles)

    def indices(self, *roles: Role, owner: str | None = None) -> list[int]:
        """State indices (ascending) whose role is one of ``roles`` (and whose owner is
        ``owner``, when given)."""
        want = set(roles)
        return [
            i
            for i, (r, o) in enumerate(zip(self.roles, self.owners, strict=True))
            if r in want and (owner is None or o == owner)
        ]

    def index(self, role: Role, owner: str) -> int:
        """The one state of ``role`` owned by ``owner`` (an axis or a hinge name)."""
        idx = self.indices(role, owner=owner)
        if len(idx) != 1:
            raise KeyError(f"{len(idx)} states of role {role.value} owned by {owner!r}")
        return idx[0]

    def positions(self) -> list[int]:
        """Indices of the coordinates ``z`` (second-order order: theta, hinges, modes)."""
        return self.indices(*POSITIONS)

    def rates(self) -> list[int]:
        """Indices of the rates ``z_dot`` (same order as :meth:`positions`)."""
        return self.indices(*RATES)


def state_roles(layout: Layout) -> StateRoles:
    """The role and owner of every state of the linear state vector of a model with this
    layout, in state order: ``theta`` and ``omega`` (owners ``x, y, z``), then
    ``(phi, phi_dot)`` per hinge and ``n`` modal coordinates then ``n`` modal rates per
    appendage (owner the hinge or appendage name); built from the layout, never from the
    state labels."""
    roles = [Role.ATTITUDE] * 3 + [Role.RATE] * 3
    owners = ["x", "y", "z"] * 2
    for h in layout.hinge_names:
        roles += [Role.HINGE_ANGLE, Role.HINGE_RATE]
        owners += [h, h]
    for a, n in zip(layout.appendage_names, layout.n_modes, strict=True):
        roles += [Role.MODAL] * n + [Role.MODAL_RATE] * n
        owners += [a] * (2 * n)
    return StateRoles(roles=tuple(roles), owners=tuple(owners))
