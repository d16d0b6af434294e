"""Record the measurement sequence a controller receives in a full scenario flight."""

from __future__ import annotations

import numpy as np

from acs.hardware.controller import Command, LinearController, Measurement
from acs.io.scenario_file import load_scenario
from acs.verify.simulator import SimulationResult, simulate_closed_loop
from tests.export.conftest import bundled


class Recorder(LinearController):
    """The Python controller, logging its input vectors and commands (per-sample loop)."""

    def __init__(self, linear: LinearController) -> None:
        super().__init__(linear.ss, name=linear.name, discretisation=linear.discretisation)
        self.Y: list[np.ndarray] = []
        self.U: list[np.ndarray] = []

    def step(self, measurement: Measurement, t: float) -> Command:
        cmd = super().step(measurement, t)
        assert self._in_idx is not None
        self.Y.append(np.array(measurement.y[self._in_idx]))
        self.U.append(np.array(cmd.torque))
        return cmd


def fly(name: str, controller: object, scenario: int = 0) -> SimulationResult:
    """Fly scenario ``scenario`` of bundled design ``name`` with ``controller``."""
    spec, sc, _, _ = bundled(name)
    scn = load_scenario(spec.scenario_paths[scenario], orbit=sc.orbit)
    return simulate_closed_loop(
        sc, scn, controller, actuators=spec.actuators, sensors=spec.sensors, delay=spec.delay
    )


def recorded(name: str, scenario: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """``(Y, U)``: inputs and Python commands of a full flight of the design's scenario."""
    _, _, cd, _ = bundled(name)
    rec = Recorder(cd.new_controller())
    fly(name, rec, scenario)
    return np.array(rec.Y), np.array(rec.U)
