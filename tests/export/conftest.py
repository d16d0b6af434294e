"""Bundled designs, designed once per session, and their exports."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from acs.design.controller_design import ControllerDesign, design
from acs.design.spec import DesignSpec
from acs.export.discrete import ControllerExport, export_controller
from acs.hardware.controller import LinearController, Measurement
from acs.io.design_file import load_design
from acs.io.model_file import load_model
from acs.model.spec import Spacecraft

ROOT = Path(__file__).resolve().parents[2]
DESIGNS = ROOT / "designs"
BUNDLED = tuple(sorted(p.stem for p in DESIGNS.glob("*.toml")))
LINEAR = tuple(n for n in BUNDLED if not n.endswith("mpc"))
PD = tuple(n for n in BUNDLED if n.endswith("pd_notch"))

_CACHE: dict[str, tuple[DesignSpec, Spacecraft, ControllerDesign, ControllerExport]] = {}


def bundled(name: str) -> tuple[DesignSpec, Spacecraft, ControllerDesign, ControllerExport]:
    """``(spec, spacecraft, design, export)`` of ``designs/<name>.toml`` (cached)."""
    if name not in _CACHE:
        spec = load_design(DESIGNS / f"{name}.toml")
        sc = load_model(spec.model_path)
        cd = design(spec, sc)
        _CACHE[name] = (spec, sc, cd, export_controller(cd))
    return _CACHE[name]


def measurement(names: tuple[str, ...], y: np.ndarray, t: float = 0.0) -> Measurement:
    """A :class:`Measurement` carrying only the signal vector (what linear laws read)."""
    z = np.zeros(4)
    return Measurement(t=t, names=names, y=y, q_meas=z, omega_meas=z[:3], q_ref=z,
                       hinge_angle=np.zeros(0))  # fmt: skip


def python_commands(ctrl: LinearController, Y: np.ndarray) -> np.ndarray:
    """Outputs of the Python controller on the input sequence ``Y`` (rows: its input order)."""
    names = tuple(ctrl.input_names)
    ctrl.reset()
    return np.array([ctrl.step(measurement(names, y), 0.0).torque for y in Y])


def excitation(n_steps: int, n_in: int, *, seed: int = 0) -> np.ndarray:
    """A broadband test sequence: white noise plus steps, SI-sized (1e-3)."""
    rng = np.random.default_rng(seed)
    Y = 1e-3 * rng.standard_normal((n_steps, n_in))
    Y[n_steps // 3 :] += 2e-3
    return Y
