"""Design specification: what a design file says, as frozen data (SI units inside).

A :class:`DesignSpec` names the model, the truncation and operating point, sampling and
delay, actuators and sensors, the controller family and its parameters, the requirements
the design must meet and the verification scenarios. It is produced by
:mod:`acs.io.design_file` and consumed by :func:`acs.design.controller_design.design`.
Requirements are stored as data (:class:`Requirement`); evaluating them is the analysis
package's job (margins, flexible-mode attenuation) and the verification package's
(time-domain metrics).
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from acs.design.errors import DesignError
from acs.design.filters import Notch
from acs.design.kalman import ProcessNoise
from acs.design.lqg import LqrWeights
from acs.design.mpc import MpcSettings
from acs.design.placement import NotchPolicy
from acs.hardware.actuators import ActuatorSet
from acs.hardware.sensors import SensorSuite
from acs.model.linearise import Reference
from acs.model.truncated_model import Truncation

__all__ = [
    "CheckSpec",
    "ControllerFamily",
    "DesignSpec",
    "EstimatorOptions",
    "LqgSpec",
    "MpcSpec",
    "NotchSpec",
    "PdNotchSpec",
    "PlantSpec",
    "Quantity",
    "Requirement",
    "SamplingSpec",
]

#: Loop names a requirement may name: the body-torque channels at the plant input,
#: ``mimo`` for all three at once, ``mimo_io`` for every plant input and output at once
#: (input-output disk margin; disk and disk-based gain/phase margins only).
LOOP_NAMES = ("T_x", "T_y", "T_z", "mimo", "mimo_io")


class ControllerFamily(enum.Enum):
    PD_NOTCH = "pd_notch"
    LQG = "lqg"
    MPC = "mpc"


class Decoupling(enum.Enum):
    INERTIA = "inertia"  #: full inertia matrix (MIMO decoupled)
    DIAGONAL = "diagonal"  #: per axis, diagonal of the inertia


@dataclass(frozen=True, kw_only=True)
class PlantSpec:
    """Truncation and operating point of the design model (hinge angles in rad)."""

    truncation: Truncation | None = None
    reference: Reference = Reference.INERTIAL
    hinge_angles: Mapping[str, float] = field(default_factory=dict)
    static_correction: bool = False


@dataclass(frozen=True, kw_only=True)
class SamplingSpec:
    """Controller sample period ``dt`` (s) and computational delay in ``[0, dt]`` (s)."""

    dt: float
    delay: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.dt) and self.dt > 0):
            raise DesignError(f"sample period must be > 0 s, got {self.dt}")
        if not (math.isfinite(self.delay) and 0.0 <= self.delay <= self.dt * (1 + 1e-12)):
            raise DesignError(
                f"computational delay must be in [0, {self.dt:g}] s (one sample), got {self.delay}"
            )

    @property
    def nyquist_hz(self) -> float:
        return 0.5 / self.dt


@dataclass(frozen=True, kw_only=True)
class EstimatorOptions:
    """What the Kalman estimator uses besides the sensor noise of the hardware.

    ``noise``: process noise; ``estimate_gyro_bias``: add gyro-bias states (needs a gyro
    rate random walk > 0); ``use_encoders``: add the hinge encoders as measurements.
    """

    noise: ProcessNoise
    estimate_gyro_bias: bool = False
    use_encoders: bool = False


@dataclass(frozen=True, kw_only=True)
class NotchSpec:
    """An explicitly placed notch on the named torque axes (0, 1, 2)."""

    notch: Notch
    axes: tuple[int, ...] = (0, 1, 2)


@dataclass(frozen=True, kw_only=True)
class PdNotchSpec:
    """PD/PID + roll-off + notches (:mod:`acs.design.pid`).

    Exactly one of ``bandwidth_hz`` (``w_n / 2 pi``) and ``phase_margin_deg`` (the
    bandwidth helper picks the largest ``w_n`` with that rigid-body margin).
    """

    bandwidth_hz: float | None = None
    phase_margin_deg: float | None = None
    zeta: float = 0.7
    integral_ratio: float | None = None
    decoupling: Decoupling = Decoupling.INERTIA
    feedforward: bool = True
    rolloff_hz: float | None = None
    rolloff_order: int = 2
    notch_policy: NotchPolicy | None = field(default_factory=NotchPolicy)
    notches: tuple[NotchSpec, ...] = ()

    def __post_init__(self) -> None:
        if (self.bandwidth_hz is None) == (self.phase_margin_deg is None):
            raise DesignError("PD: give exactly one of bandwidth_hz and phase_margin_deg")
        if not (math.isfinite(self.zeta) and self.zeta > 0):
            raise DesignError(f"PD zeta must be > 0, got {self.zeta}")


@dataclass(frozen=True, kw_only=True)
class LqgSpec:
    """LQR weights (Bryson maxima) and the estimator options."""

    weights: LqrWeights
    estimator: EstimatorOptions
    feedforward: bool = True


@dataclass(frozen=True, kw_only=True)
class MpcSpec:
    """MPC settings, LQR-equivalent weights, estimator options."""

    weights: LqrWeights
    estimator: EstimatorOptions
    settings: MpcSettings


class Quantity(enum.Enum):
    """Requirement quantities: name, unit, sense (``min``: value >= limit) and context."""

    GAIN_MARGIN_DB = ("gain_margin_db", "min", "loop")
    PHASE_MARGIN_DEG = ("phase_margin_deg", "min", "loop")
    MODULUS_MARGIN = ("modulus_margin", "min", "loop")
    DELAY_MARGIN_S = ("delay_margin_s", "min", "loop")
    DISK_MARGIN_DB = ("disk_gain_margin_db", "min", "loop")
    FLEXIBLE_ATTENUATION_DB = ("flexible_attenuation_db", "min", "loop")
    SETTLING_TIME_S = ("settling_time_s", "max", "scenario")
    TRACKING_SETTLING_TIME_S = ("tracking_settling_time_s", "max", "scenario")
    OVERSHOOT_PERCENT = ("overshoot_percent", "max", "scenario")
    RISE_TIME_S = ("rise_time_s", "max", "scenario")
    PEAK_TIME_S = ("peak_time_s", "max", "scenario")
    POINTING_ERROR_DEG = ("pointing_error_deg", "max", "scenario")
    TORQUE_PEAK_NM = ("torque_peak_Nm", "max", "scenario")
    TORQUE_RMS_NM = ("torque_rms_Nm", "max", "scenario")
    MOMENTUM_PEAK_NMS = ("momentum_peak_Nms", "max", "scenario")
    SATURATION_TIME_S = ("saturation_time_s", "max", "scenario")

    @property
    def key(self) -> str:
        return self.value[0]

    @property
    def sense(self) -> str:
        return self.value[1]

    @property
    def context(self) -> str:
        return self.value[2]

    @classmethod
    def from_key(cls, key: str) -> Quantity:
        for q in cls:
            if q.key == key:
                return q
        raise KeyError(key)


@dataclass(frozen=True, kw_only=True)
class Requirement:
    """One requirement (stored as data; evaluated by analysis/verification).

    Attributes
    ----------
    id : str
        Unique within the design.
    quantity : Quantity
    limit : float
        ``value >= limit`` (``sense == "min"``) or ``value <= limit`` (``"max"``), in the
        quantity's unit (named in its key).
    loops : tuple of str
        Loop-context quantities: which loops (``LOOP_NAMES``), broken at the plant input.
    scenario : str or None
        Scenario-context quantities: the scenario's name (file stem) in the design's
        verification list.
    params : mapping
        Further parameters, e.g. ``frequency_dispersion`` (relative, 0.2 = +-20 %),
        ``stabilisation`` (``"gain"`` or ``"gain_or_phase"``), ``band_deg`` (settling
        band of ``settling_time_s`` and ``tracking_settling_time_s``), ``metric``
        (``peak``/``rms``/``ape``/``rpe``), ``signal``, ``window_s``, ``after_s``.
    description : str
    """

    id: str
    quantity: Quantity
    limit: float
    loops: tuple[str, ...] = ()
    scenario: str | None = None
    params: Mapping[str, float | str] = field(default_factory=dict)
    description: str = ""

    @property
    def sense(self) -> str:
        return self.quantity.sense

    def to_dict(self) -> dict[str, object]:
        return {
            "id": self.id,
            "quantity": self.quantity.key,
            "sense": self.sense,
            "limit": self.limit,
            "loops": list(self.loops),
            "scenario": self.scenario,
            "params": dict(self.params),
            "description": self.description,
        }


@dataclass(frozen=True, kw_only=True)
class CheckSpec:
    """The ``[check]`` table: where the margin baseline lives and how far each quantity may
    worsen (``tolerances[quantity] = (abs, rel)``; see :mod:`acs.review.baseline`)."""

    baseline: Path | None = None
    tolerances: Mapping[str, tuple[float, float]] = field(default_factory=dict)


@dataclass(frozen=True, kw_only=True)
class DesignSpec:
    """A whole design file (see ``docs/design.md``).

    ``actuators`` and ``sensors`` are the flight hardware in the verification engine's
    types (:mod:`acs.hardware.actuators`, :mod:`acs.hardware.sensors`; ``None``: ideal torque,
    perfect sensors); the design derives from them its torque bound, hinge-drive loops and
    estimator noise (:mod:`acs.design.hardware`). Plain data: designing it is
    :func:`acs.design.controller_design.design` (``design(spec, sc)`` returns the
    :class:`~acs.design.controller_design.ControllerDesign` whose ``new_controller()`` flies);
    ``scenario_paths`` and ``delay`` (in samples) are the fields of the verification engine's
    design contract (:class:`acs.verify.design_hook.VerificationDesign`).
    """

    name: str
    description: str
    model_path: Path
    plant: PlantSpec
    sampling: SamplingSpec
    actuators: ActuatorSet | None
    sensors: SensorSuite | None
    family: ControllerFamily
    controller: PdNotchSpec | LqgSpec | MpcSpec
    requirements: tuple[Requirement, ...] = ()
    scenarios: tuple[Path, ...] = ()
    check: CheckSpec = field(default_factory=CheckSpec)
    campaign: Path | None = None  #: robustness campaign file included by ``acs report``
    source: Path | None = None

    @property
    def scenario_paths(self) -> tuple[Path, ...]:
        return self.scenarios

    @property
    def delay(self) -> float:
        """Computational delay in samples (0..1)."""
        return self.sampling.delay / self.sampling.dt

    def __post_init__(self) -> None:
        kinds = {
            ControllerFamily.PD_NOTCH: PdNotchSpec,
            ControllerFamily.LQG: LqgSpec,
            ControllerFamily.MPC: MpcSpec,
        }
        if not isinstance(self.controller, kinds[self.family]):
            raise DesignError(
                f"controller family {self.family.value!r} needs {kinds[self.family].__name__}"
            )
        ids = [r.id for r in self.requirements]
        dup = sorted({i for i in ids if ids.count(i) > 1})
        if dup:
            raise DesignError(f"duplicate requirement id(s): {dup}")
        names = {p.stem for p in self.scenarios}
        for r in self.requirements:
            for loop in r.loops:
                if loop not in LOOP_NAMES:
                    raise DesignError(
                        f"requirement {r.id!r}: unknown loop {loop!r}; loops: {list(LOOP_NAMES)}"
                    )
            if r.scenario is not None and r.scenario not in names:
                raise DesignError(
                    f"requirement {r.id!r}: scenario {r.scenario!r} is not among the design's "
                    f"verification scenarios {sorted(names)}"
                )
