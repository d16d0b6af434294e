"""Events and pass/fail checks of a run, from its :class:`~acs.verify.result.Metrics` and the
scenario's ``[checks]`` (:class:`~acs.verify.scenario.Scenario`)."""

from __future__ import annotations

import numpy as np

from acs.verify.result import CheckResult, Event, Metrics
from acs.verify.scenario import Scenario

__all__ = ["evaluate_checks", "saturation_events", "settling_events"]


def saturation_events(m: Metrics, has_wheels: bool) -> list[Event]:
    """Where the torque, momentum and drive limits were reached (one event each)."""
    out = []
    if m.torque_saturation_first is not None:
        what = "wheel motor torque limit" if has_wheels else "torque limit"
        out.append(
            Event(
                t=m.torque_saturation_first,
                kind="torque_saturation",
                message=(
                    f"{what} reached at t = {m.torque_saturation_first:.4g} s; saturated for "
                    f"{m.torque_saturation_time:.4g} s in total"
                ),
            )
        )
    if m.momentum_saturation_first is not None:
        out.append(
            Event(
                t=m.momentum_saturation_first,
                kind="momentum_saturation",
                message=(
                    f"wheel momentum limit reached at t = {m.momentum_saturation_first:.4g} s "
                    f"(torque withheld for {m.momentum_saturation_time:.4g} s in total): the "
                    "wheels cannot absorb more momentum"
                ),
            )
        )
    if m.drive_saturation_time > 0:
        out.append(
            Event(
                t=0.0,
                kind="drive_saturation",
                message=(f"hinge drive torque limit active for {m.drive_saturation_time:.4g} s"),
            )
        )
    return out


def settling_events(m: Metrics, t_end: float) -> list[Event]:
    """A run that ends outside its settle band (settling time not reached)."""
    if m.settling_time is not None or m.settle_band is None:
        return []
    return [
        Event(
            t=float(t_end),
            kind="not_settled",
            message=(
                f"the bus error to the final target is outside the settle band "
                f"{np.rad2deg(m.settle_band):.3g} deg at the end of the run"
            ),
        )
    ]


def evaluate_checks(scenario: Scenario, m: Metrics) -> tuple[CheckResult, ...]:
    """The scenario's ``[checks]`` limits against the metrics, one result per limit."""
    c = scenario.checks
    out: list[CheckResult] = []

    def limit(
        name: str, value: float | None, lim: float | None, unit: str, scale: float = 1.0
    ) -> None:
        if lim is None:
            return
        ok = value is not None and value <= lim
        shown = "not reached" if value is None else f"{value * scale:.4g} {unit}"
        out.append(
            CheckResult(
                name=name,
                passed=bool(ok),
                value=value,
                limit=lim,
                message=(f"{name}: {shown} (limit {lim * scale:.4g} {unit})"),
            )
        )

    deg = 180.0 / np.pi
    limit("settling_time", m.settling_time, c.max_settling_time, "s")
    limit("overshoot", m.overshoot, c.max_overshoot, "%", 100.0)
    limit("ape", m.bus.ape, c.max_ape, "deg", deg)
    limit("rpe", m.bus.rpe, c.max_rpe, "deg", deg)
    for key, st in m.nodes.items():
        limit(f"{key}_ape", st.ape, c.max_boresight_ape, "deg", deg)
        limit(f"{key}_rpe", st.rpe, c.max_boresight_rpe, "deg", deg)
    if not c.allow_torque_saturation:
        ok = m.torque_saturation_time == 0.0
        out.append(
            CheckResult(
                name="torque_saturation",
                passed=ok,
                value=m.torque_saturation_time,
                limit=False,
                message=(f"torque saturation: {m.torque_saturation_time:.4g} s (none allowed)"),
            )
        )
    if not c.allow_momentum_saturation:
        ok = m.momentum_saturation_time == 0.0
        out.append(
            CheckResult(
                name="momentum_saturation",
                passed=ok,
                value=m.momentum_saturation_time,
                limit=False,
                message=(f"momentum saturation: {m.momentum_saturation_time:.4g} s (none allowed)"),
            )
        )
    return tuple(out)
