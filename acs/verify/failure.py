"""How a closed-loop run fails: :class:`SimulationFailure` (time and state in the message)
and the messages both sample loops use (the same words whichever loop ran)."""

from __future__ import annotations

import numpy as np

from acs.errors import AcsError
from acs.model.attitude import FloatArray
from acs.model.nonlinear import NonlinearPlant

__all__ = [
    "NONFINITE",
    "SimulationFailure",
    "command_message",
    "rate_message",
    "state_summary",
]


class SimulationFailure(AcsError):
    """The plant integration failed (non-finite state, runaway rate, bad controller output)."""

    def __init__(self, message: str, *, t: float, state: dict[str, float] | None = None) -> None:
        self.t = t
        self.state = state or {}
        detail = ", ".join(f"{k} = {v:.6g}" for k, v in self.state.items())
        super().__init__(f"t = {t:.6g} s: {message}" + (f" (state: {detail})" if detail else ""))


def state_summary(plant: NonlinearPlant, x: FloatArray) -> dict[str, float]:
    """The state quoted in a failure message: body rate, quaternion norm, hinges, modes."""
    L = plant.layout
    out = {f"omega_{a}": float(x[L.u.start + i]) for i, a in enumerate("xyz")}
    out["|quat|"] = float(np.linalg.norm(x[L.quat]))
    for i, h in enumerate(L.hinge_names):
        out[f"{h}_phi"] = float(x[L.s.start + i])
    if L.ns > L.nh:
        out["max|q|"] = float(np.max(np.abs(x[L.s][L.nh :])))
    return out


#: failure messages of the sample loops (per-sample and fused: the same words)
NONFINITE = "the plant state became non-finite (integrator failure)"


def rate_message(limit: float) -> str:
    return f"body rate exceeds the rate limit {limit:g} rad/s (unstable loop or integrator failure)"


def command_message(torque: object, hinge: object | None = None, nh: int = 0) -> str:
    if hinge is None:
        return f"controller returned an invalid torque command {torque!r} (need 3 finite values)"
    return f"controller returned an invalid hinge torque command {hinge!r} (need {nh})"
