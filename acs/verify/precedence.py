"""Which flight hardware and delay a design flies a scenario with (one rule, two callers).

``acs verify DESIGN`` (:mod:`acs.cli.verify`) and the design review
(:func:`acs.review.review.fly`) fly a design's scenarios with the same rule:

* actuators and sensors: the design's, the scenario's where the design has none;
* computational delay (fraction of the sample period): the scenario's when it states one,
  else the design's.

The asymmetry is deliberate: the hardware is part of the design (what the controller was
designed for), while a scenario may stress the timing (a late frame) without changing it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from acs.design.spec import DesignSpec
    from acs.hardware.actuators import ActuatorSet
    from acs.hardware.sensors import SensorSuite
    from acs.verify.scenario import Scenario

__all__ = ["FlightHardware", "flight_hardware"]


@dataclass(frozen=True, kw_only=True)
class FlightHardware:
    """The keyword arguments of :func:`acs.verify.simulator.simulate_closed_loop` that
    :func:`flight_hardware` chooses (``None``: the simulator's default)."""

    actuators: ActuatorSet | None
    sensors: SensorSuite | None
    delay: float | None


def flight_hardware(spec: DesignSpec, scenario: Scenario) -> FlightHardware:
    """Actuators, sensors and delay to fly ``scenario`` with ``spec``: the design's
    actuators and sensors (the scenario's where the design has none), the scenario's delay
    when it states one, else the design's."""
    return FlightHardware(
        actuators=spec.actuators or scenario.actuators,
        sensors=spec.sensors or scenario.sensors,
        delay=spec.delay if scenario.delay is None else scenario.delay,
    )
