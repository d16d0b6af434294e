"""Shared, session-cached plants for the design tests (linearisation takes ~0.3 s each)."""

from __future__ import annotations

from pathlib import Path

import pytest

from acs.design.synthesis_model import DesignPlant, HingeDrive, design_plant
from acs.io.model_file import load_model
from acs.model.truncated_model import Truncation, linear_model
from acs.model.truncation import TruncationRule

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "models"
DESIGNS = ROOT / "designs"


def _plant(model: str, rule: str, drives: dict[str, HingeDrive] | None = None) -> DesignPlant:
    sc = load_model(MODELS / model)
    lin, _ = linear_model(sc, truncation=Truncation(default=TruncationRule.parse(rule)))
    return design_plant(lin, hinge_drives=drives)


@pytest.fixture(scope="session")
def seed_plant() -> DesignPlant:
    """Seed satellite, 6 modes per appendage, inertial hold."""
    return _plant("seed_sat.toml", "modes=6")


@pytest.fixture(scope="session")
def seed_plant_small() -> DesignPlant:
    """Seed satellite, 2 modes per appendage (fast MPC tests)."""
    return _plant("seed_sat.toml", "modes=2")


@pytest.fixture(scope="session")
def two_wing_plant() -> DesignPlant:
    """Two-wing satellite, 3 modes per wing, drives kp = kd = 5."""
    d = HingeDrive(stiffness=5.0, damping=5.0)
    return _plant("two_wing_sat.toml", "modes=3", {"wing_plus_y": d, "wing_minus_y": d})
