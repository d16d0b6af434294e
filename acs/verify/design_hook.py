"""What ``acs verify DESIGN`` needs from a design: the data of the flight, and the designed
object that hands out the controllers, as two structural protocols.

A design file loads as plain data (:func:`acs.io.design_file.load_design` returns an
:class:`~acs.design.spec.DesignSpec`, which has the attributes of
:class:`VerificationDesign`); :mod:`acs.cli.verify` designs it once per model
(:func:`acs.design.controller_design.design` returns a
:class:`~acs.design.controller_design.ControllerDesign`, which has the
:meth:`~DesignedController.new_controller` of :class:`DesignedController`) and gives each
flight a fresh controller from it. The hardware and delay of each flight are chosen by
:func:`acs.verify.precedence.flight_hardware` (the design's hardware, the scenario's delay
when it states one); the simulator does the rest
(:func:`acs.verify.simulator.simulate_closed_loop`). Nothing is remembered between calls:
the caller keeps the designed object and passes it explicitly.

The protocols document that contract; no code in ``acs`` imports them
(:func:`~acs.verify.precedence.flight_hardware` is annotated with ``DesignSpec``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Protocol

from acs.hardware.actuators import ActuatorSet
from acs.hardware.controller import Controller
from acs.hardware.sensors import SensorSuite


class VerificationDesign(Protocol):
    """The design-side data of ``acs verify``.

    Attributes
    ----------
    name : str
    model_path : Path — the spacecraft model file.
    scenario_paths : tuple of Path — scenarios run when ``--scenario`` is not given.
    actuators, sensors : the flight hardware (``None``: the scenario's, else ideal/perfect).
    delay : computational delay in samples (0..1), used unless the scenario sets one.
    """

    name: str
    model_path: Path
    scenario_paths: tuple[Path, ...]
    actuators: ActuatorSet | None
    sensors: SensorSuite | None
    delay: float


class DesignedController(Protocol):
    """A design already computed on one model: it flies by handing out fresh controllers."""

    def new_controller(self) -> Controller:
        """A fresh controller object (``reset()`` is called by the simulator)."""
        ...


__all__ = ["DesignedController", "VerificationDesign"]
