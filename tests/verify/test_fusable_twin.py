"""A LinearController subclass with its own step_vector (the C twin of acs.export.sil) is never
flown by the fused engine, which would fly the Python matrices in its place."""

from __future__ import annotations

import control as ct
import numpy as np

from acs.hardware.controller import LinearController
from acs.sim.integrator import IntervalIntegrator
from acs.verify.fused import fusable


class Twin(LinearController):
    def step_vector(self, y: np.ndarray) -> np.ndarray:
        return np.zeros(3)


def test_subclass_stepping_its_own_way_is_not_fused() -> None:
    ss = ct.ss(
        [],
        [],
        [],
        np.zeros((3, 3)),
        dt=0.1,
        inputs=["theta_x", "theta_y", "theta_z"],
        outputs=["T_x", "T_y", "T_z"],
    )
    integ = object.__new__(IntervalIntegrator)
    assert not fusable(Twin(ss, name="twin"), None, integ, None)
