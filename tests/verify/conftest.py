"""Shared fixtures of the verification tests: the seed satellite, its plant and PD laws."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from acs.design.pid import pd_controller
from acs.io.model_file import load_model
from acs.model.linearise import OperatingPoint, jacobian_second_order, to_state_space, trim
from acs.model.spec import Spacecraft
from acs.verify.simulator import build_plant, locked_inertia

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "designs" / "scenarios"
SEED_SAT = ROOT / "models" / "seed_sat.toml"


@pytest.fixture(scope="session")
def seed_sat() -> Spacecraft:
    return load_model(SEED_SAT)


@pytest.fixture(scope="session")
def seed_inertia(seed_sat: Spacecraft) -> np.ndarray:
    plant, _ = build_plant(seed_sat, gravity_gradient=False, wheels=None)
    return locked_inertia(plant, plant.initial_state())


@pytest.fixture(scope="session")
def seed_linear(seed_sat: Spacecraft):  # noqa: ANN201
    """Untruncated linear model at inertial hold (phi = phi_ref), python-control."""
    plant, _ = build_plant(seed_sat, gravity_gradient=False, wheels=None)
    op = OperatingPoint()
    tr = trim(plant, op)
    so = jacobian_second_order(plant, op, tr)
    return to_state_space(plant, so, name="seed_sat").to_control()


def pd(
    J: np.ndarray,
    *,
    bandwidth_hz: float = 0.03,
    damping: float = 0.7,
    dt: float = 0.1,
    feedforward: bool = False,
):  # noqa: ANN201
    return pd_controller(J, bandwidth_hz=bandwidth_hz, zeta=damping, dt=dt, feedforward=feedforward)
