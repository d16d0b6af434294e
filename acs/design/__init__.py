"""Controller design on the truncated linear plant: PD/PID with notches, LQR/LQG, MPC.

The public names below are loaded on first use (the numerical modules import scipy, python-
control and OSQP only when needed). Data flow: a :class:`DesignSpec` (from a design file,
:mod:`acs.io.design_file`) and a spacecraft go into :func:`design`, which returns a
:class:`ControllerDesign` with the discrete compensator (``compensator``, loop broken at the
plant input) and fresh controller objects for simulation (``new_controller()``,
:mod:`acs.hardware.controller` interface).

Modules: :mod:`~acs.design.filters` (notches, roll-off, Tustin with prewarping),
:mod:`~acs.design.pid` (PD/PID, bandwidth helper), :mod:`~acs.design.placement` (automatic
notches), :mod:`~acs.design.synthesis_model` (design plant, sampling with delay),
:mod:`~acs.design.riccati` (CARE/DARE, Bryson), :mod:`~acs.design.kalman` (steady-state
estimator), :mod:`~acs.design.pbh` (uncontrollable/unobservable modes, named),
:mod:`~acs.design.lqg`, :mod:`~acs.design.mpc_qp` and :mod:`~acs.design.mpc` (OSQP),
:mod:`~acs.design.spec`, :mod:`~acs.design.controller_design`, :mod:`~acs.design.summary`.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "ControllerDesign": "controller_design",
    "design": "controller_design",
    "DesignError": "errors",
    "FilterChain": "filters",
    "LowPass": "filters",
    "Notch": "filters",
    "butterworth_rolloff": "filters",
    "Estimator": "kalman",
    "design_estimator": "kalman",
    "LqrWeights": "lqg",
    "design_regulator": "lqg",
    "lqg_compensator": "lqg",
    "bryson": "riccati",
    "dlqr": "riccati",
    "lqr": "riccati",
    "MpcController": "mpc",
    "MpcSettings": "mpc",
    "design_mpc": "mpc",
    "QpFormulation": "mpc_qp",
    "StateBounds": "mpc_qp",
    "pbh_losses": "pbh",
    "PdGains": "pid",
    "bandwidth_for_phase_margin": "pid",
    "pd_compensator": "pid",
    "NotchPolicy": "placement",
    "place_notches": "placement",
    "DesignPlant": "synthesis_model",
    "design_plant": "synthesis_model",
    "sample": "synthesis_model",
    "DesignSpec": "spec",
    "Requirement": "spec",
    "design_summary": "summary",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    try:
        mod = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module 'acs.design' has no attribute {name!r}") from None
    return getattr(importlib.import_module(f"acs.design.{mod}"), name)
