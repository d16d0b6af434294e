"""The default ETDRK4 step of an open-loop run: from the highest kept mode and an accuracy.

ETDRK4 (:mod:`acs.sim.etd`) integrates the linearised dynamics exactly; its error is the
fourth-order error on the nonlinear remainder, whose fastest content follows the fastest
coupled mode ``omega_max``. The relative energy drift of a free motion over a fixed time is
therefore ``C (h omega_max)^4``. The step for a drift target ``tol`` is

.. math::

    h = \\min\\Big(h_{max},\\ \\frac{(s\\,\\mathrm{tol} / C)^{1/4}}{\\omega_{max}}\\Big),

with ``C`` calibrated on the seed satellite's undamped free motion over 200 s
(``tests/benchmarks/bench_open_loop.py``'s case: bus rates ~1 deg/s, hinge swinging, two modes
excited; output every 0.1 s, a relinearisation per sample; ``omega_max`` = 836 rad/s):
drift 1.47e-8 at h = 2.5 ms and 8.5e-10 at 1.25 ms (ratio 17.3: fourth order), ``C`` =
7.7e-10 (the larger of the two fits), and a safety factor ``s = 1/2``. The default
``tol`` is 1e-10 (issue 16), ``h_max`` the previous fixed step, 2.5 ms: h = 0.60 ms on the seed
satellite. ``omega_max`` is the highest undamped frequency of the coupled linearised model
about inertial hold at the run's hinge angles (analytic form, no casadi). A larger motion
(faster nonlinear terms) or a longer run drifts more: the target is a calibrated estimate,
not a bound; ``integrator_step_s`` or ``--step`` set the step explicitly.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from acs.model.linearise import Method, OperatingPoint, Reference, linearise
from acs.model.nonlinear import NonlinearPlant

#: relative energy drift over 200 s per ``(h omega_max)^4`` (calibration, module docstring)
DRIFT_CONSTANT = 7.7e-10
#: the default drift target, relative, over 200 s of free motion
DEFAULT_DRIFT = 1e-10
#: the previous fixed step, now the largest default step (s)
MAX_STEP = 0.0025
SAFETY = 0.5


def highest_mode(plant: NonlinearPlant, hinge_angles: dict[str, float] | None = None) -> float:
    """Highest undamped natural frequency (rad/s) of the coupled linearised plant about
    inertial hold at ``hinge_angles`` (rad; default each hinge's ``phi_ref``); 0 for a rigid
    spacecraft."""
    if not plant.layout.ns:
        return 0.0
    op = OperatingPoint(reference=Reference.INERTIAL, hinge_angles=dict(hinge_angles or {}))
    so = linearise(plant.without_gravity_gradient(), op, method=Method.ANALYTIC).second_order
    K, M = 0.5 * (so.K + so.K.T), 0.5 * (so.M + so.M.T)
    lam = sla.eigh(K, M, eigvals_only=True)
    return float(np.sqrt(max(float(lam.max()), 0.0)))


def default_step(
    plant: NonlinearPlant,
    *,
    drift: float = DEFAULT_DRIFT,
    hinge_angles: dict[str, float] | None = None,
) -> float:
    """The ETDRK4 step (s) for a relative energy drift ``drift`` over 200 s of free motion,
    at most :data:`MAX_STEP`: ``(SAFETY drift / DRIFT_CONSTANT)^(1/4) / w_max`` with
    ``w_max`` the highest kept mode's angular frequency (rad/s) at ``hinge_angles``."""
    w = highest_mode(plant, hinge_angles)
    if w <= 0.0:
        return MAX_STEP
    return float(min(MAX_STEP, (SAFETY * drift / DRIFT_CONSTANT) ** 0.25 / w))


__all__ = ["DEFAULT_DRIFT", "MAX_STEP", "default_step", "highest_mode"]
