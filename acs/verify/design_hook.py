"""What ``acs verify DESIGN`` needs from a design (the design issue implements it).

A design file loader ``acs.io.design_file.load_design(path) -> VerificationDesign`` is looked
up at run time; until it exists ``acs verify`` accepts model files only. A design provides
the model, the hardware and timing, the controller and its scenarios; the simulator does the
rest (:func:`acs.verify.simulator.simulate_closed_loop`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Protocol

from acs.hardware.actuators import ActuatorSet
from acs.hardware.controller import Controller
from acs.hardware.sensors import SensorSuite
from acs.model.spec import Spacecraft


class VerificationDesign(Protocol):
    """The design-side contract of ``acs verify``.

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

    def build_controller(self, sc: Spacecraft) -> Controller:
        """A fresh controller object (``reset()`` is called by the simulator)."""
        ...
