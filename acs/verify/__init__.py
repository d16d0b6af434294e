"""Closed-loop verification on the full nonlinear model (docs/verification.md).

Light to import: designs use :mod:`acs.hardware.controller` (the controller interface),
:mod:`acs.hardware.actuators` and :mod:`acs.hardware.sensors` (hardware types) without loading the
simulator. The simulator and friends are imported on first use of these names:

* :func:`simulate_closed_loop`, :class:`SimulationFailure` (:mod:`acs.verify.simulator`)
* :class:`Scenario` (:mod:`acs.verify.scenario`), :class:`SimulationResult`
  (:mod:`acs.verify.result`)
* :class:`Controller`, :class:`LinearController`, :class:`Measurement`, :class:`Command`,
  :func:`discretise` (:mod:`acs.hardware.controller`); :func:`pd_controller` (:mod:`acs.design.pid`)
* :func:`sample_plant`, :func:`closed_loop`, :func:`crossover` (:mod:`acs.verify.sampled`)
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "simulate_closed_loop": "acs.verify.simulator",
    "SimulationFailure": "acs.verify.simulator",
    "Scenario": "acs.verify.scenario",
    "SimulationResult": "acs.verify.result",
    "Controller": "acs.hardware.controller",
    "DiscreteController": "acs.hardware.controller",
    "LinearController": "acs.hardware.controller",
    "Measurement": "acs.hardware.controller",
    "Command": "acs.hardware.controller",
    "Discretisation": "acs.hardware.controller",
    "discretise": "acs.hardware.controller",
    "pd_controller": "acs.design.pid",
    "sample_plant": "acs.verify.sampled",
    "closed_loop": "acs.verify.sampled",
    "crossover": "acs.verify.sampled",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> object:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'acs.verify' has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)
