"""The controller interface shared by every design (no simulator import: designs import this).

A controller is a discrete-time object with a sample period ``dt`` (s), ``reset()`` and
``step(measurement, t) -> Command``. The closed-loop simulator (:mod:`acs.verify.simulator`)
calls ``reset()`` once, then ``step`` at every sample ``t_k = k dt`` with the sensor outputs
of that instant; the command is applied after the computational delay of the scenario (zero
to one sample) and held until the next command (zero-order hold).

Linear controllers also carry their python-control :class:`~control.StateSpace` (attribute
``ss``, discrete time with ``ss.dt == dt``), so one object serves linear analysis (margins at
the plant input, :mod:`acs.verify.sampled`) and nonlinear simulation. Continuous designs are
discretised with :func:`discretise` (Tustin with optional prewarping, or ZOH: stated in the
result).

Signals (python-control names, no dots; SI units, bus axes)
-----------------------------------------------------------
Measurement signals a controller may use as ``ss`` inputs:

* ``theta_x, theta_y, theta_z`` — attitude error (rad): rotation vector of
  ``q_ref^-1 (x) q_meas``, the measured bus attitude relative to the reference. At an inertial
  or LVLH operating point this is the ``theta`` state output of :func:`acs.model.linearise`.
* ``omega_x, omega_y, omega_z`` — rate error (rad/s): gyro rate minus the reference rate
  (bus axes), the linear model's ``omega``.
* ``omega_ref_x.., alpha_ref_x..`` — reference rate (rad/s) and acceleration (rad/s^2), bus
  axes (feedforward).
* ``<hinge>_phi`` — hinge encoder angle minus the drive's commanded angle (rad).
* ``wheel<i>_h`` — wheel spin momentum from the tachometers (N m s).

Command signals (``ss`` outputs):

* ``T_x, T_y, T_z`` — body torque demand (N m, bus axes), realised by the actuators;
* ``<hinge>_M_e`` — extra hinge motor torque (N m) added to the drive's own loop.

Sign convention: the command is what the controller wants applied; a stabilising PD law is
``T = -Kp theta - Kd omega``.
"""

from __future__ import annotations

import enum
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import control as ct
import numpy as np
from numpy.typing import NDArray

from acs.errors import AcsInputError

FloatArray = NDArray[np.float64]

#: Body-axis signal suffixes.
AXES = ("x", "y", "z")
TORQUE_NAMES = ("T_x", "T_y", "T_z")
THETA_NAMES = ("theta_x", "theta_y", "theta_z")
OMEGA_NAMES = ("omega_x", "omega_y", "omega_z")
OMEGA_REF_NAMES = ("omega_ref_x", "omega_ref_y", "omega_ref_z")
ALPHA_REF_NAMES = ("alpha_ref_x", "alpha_ref_y", "alpha_ref_z")


#: Suffixes of the per-hinge signals (``<hinge>_phi`` measured, ``<hinge>_M_e`` commanded).
_HINGE_MEAS, _HINGE_CMD = "_phi", "_M_e"
#: The measurement vector starts with these fixed signals; the hinge angles follow.
_FIXED_MEAS = THETA_NAMES + OMEGA_NAMES + OMEGA_REF_NAMES + ALPHA_REF_NAMES


def measurement_names(hinge_names: tuple[str, ...], n_wheels: int) -> tuple[str, ...]:
    """Names of the measurement vector, in order, for a plant with these hinges and wheels."""
    return (
        _FIXED_MEAS
        + tuple(f"{h}{_HINGE_MEAS}" for h in hinge_names)
        + tuple(f"wheel{i + 1}_h" for i in range(n_wheels))
    )


def command_names(hinge_names: tuple[str, ...]) -> tuple[str, ...]:
    """Names a controller may output."""
    return TORQUE_NAMES + tuple(f"{h}{_HINGE_CMD}" for h in hinge_names)


def measurement_hinges(measurement: Measurement) -> tuple[str, ...]:
    """Hinge names of a measurement laid out by :func:`measurement_names`: its hinge signals
    are the ``len(hinge_angle)`` names after the fixed ones (by position, not by suffix)."""
    nh = int(np.size(measurement.hinge_angle))
    start = len(_FIXED_MEAS)
    return tuple(n[: -len(_HINGE_MEAS)] for n in measurement.names[start : start + nh])


@dataclass(frozen=True, kw_only=True, slots=True)
class Measurement:
    """What the sensors report at one sample (SI units, bus axes).

    Attributes
    ----------
    t : float — sample time (s).
    names : tuple of str — signal names of ``y`` (see the module docstring).
    y : (n,) — the signal vector, ``y[names.index("theta_x")]`` etc.
    q_meas : (4,) — star-tracker attitude ``q_IB`` (latest output, latency included).
    omega_meas : (3,) — gyro rate (rad/s).
    q_ref : (4,) — reference attitude ``q_IR`` at ``t``.
    hinge_angle : (nh,) — encoder angles (rad).
    star_tracker_new : bool — a new star-tracker output arrived at this sample.
    """

    t: float
    names: tuple[str, ...]
    y: FloatArray
    q_meas: FloatArray
    omega_meas: FloatArray
    q_ref: FloatArray
    hinge_angle: FloatArray
    star_tracker_new: bool = True

    def get(self, name: str) -> float:
        """One signal by name."""
        try:
            return float(self.y[self.names.index(name)])
        except ValueError:
            raise AcsInputError(
                f"no measurement signal {name!r}; available: {', '.join(self.names)}"
            ) from None

    @property
    def theta(self) -> FloatArray:
        return self.y[0:3]

    @property
    def omega(self) -> FloatArray:
        return self.y[3:6]

    @property
    def omega_ref(self) -> FloatArray:
        return self.y[6:9]

    @property
    def alpha_ref(self) -> FloatArray:
        return self.y[9:12]


@dataclass(frozen=True, kw_only=True, slots=True)
class Command:
    """A controller's output: body torque demand (3,) N m and optional hinge torques (nh,)."""

    torque: FloatArray
    hinge_torque: FloatArray | None = None


@runtime_checkable
class Controller(Protocol):
    """What the simulator needs from a controller.

    ``dt`` is the sample period (s); ``ss`` is the discrete python-control model for linear
    controllers and ``None`` otherwise.
    """

    dt: float

    def reset(self) -> None: ...

    def step(self, measurement: Measurement, t: float) -> Command: ...


class DiscreteController(ABC):
    """Base class: checks the sample period; subclasses implement ``reset`` and ``step``."""

    ss: ct.StateSpace | None = None

    def __init__(self, *, dt: float, name: str = "controller") -> None:
        dt = float(dt)
        if not np.isfinite(dt) or dt <= 0.0:
            raise AcsInputError(f"controller {name!r}: sample period must be > 0 s, got {dt}")
        self.dt = dt
        self.name = name

    @abstractmethod
    def reset(self) -> None: ...

    @abstractmethod
    def step(self, measurement: Measurement, t: float) -> Command: ...

    def check_signals(  # noqa: B027 - an optional hook, empty by default
        self, measurement: tuple[str, ...], commands: tuple[str, ...]
    ) -> None:
        """Raise :class:`AcsInputError` if the controller needs signals the setup lacks."""


class Discretisation(enum.Enum):
    """How a continuous linear controller becomes a discrete one."""

    TUSTIN = "tustin"  #: bilinear; optional prewarping at one frequency
    ZOH = "zoh"  #: zero-order hold on the controller input


def discretise(
    sys: ct.StateSpace,
    dt: float,
    *,
    method: Discretisation = Discretisation.TUSTIN,
    prewarp_hz: float | None = None,
) -> ct.StateSpace:
    """Discretise a continuous-time controller (signal names kept).

    Parameters
    ----------
    sys
        Continuous-time ``StateSpace`` (``dt == 0``).
    dt
        Sample period (s), > 0.
    method
        :class:`Discretisation`.
    prewarp_hz
        Tustin only: frequency (Hz, below Nyquist) at which the discrete frequency response
        equals the continuous one exactly.
    """
    if not np.isfinite(dt) or dt <= 0.0:
        raise AcsInputError(f"sample period must be > 0 s, got {dt}")
    if not ct.isctime(sys, strict=True):
        raise AcsInputError(f"discretise needs a continuous-time system, got dt = {sys.dt}")
    kw: dict[str, float] = {}
    if prewarp_hz is not None:
        if method is not Discretisation.TUSTIN:
            raise AcsInputError("prewarp_hz applies to the Tustin method only")
        if not 0.0 < prewarp_hz < 0.5 / dt:
            raise AcsInputError(
                f"prewarp_hz must be in (0, Nyquist = {0.5 / dt:g} Hz), got {prewarp_hz}"
            )
        kw["prewarp_frequency"] = 2.0 * np.pi * prewarp_hz
    return ct.sample_system(sys, dt, method=method.value, name=sys.name, **kw)


def _read_only(a: FloatArray) -> FloatArray:
    v = a.view()
    v.flags.writeable = False
    return v


@dataclass(frozen=True, kw_only=True)
class ControllerMatrices:
    """``x+ = A x + B y, u = C x + D y`` of a :class:`LinearController` (read-only views)."""

    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray


@dataclass(frozen=True, kw_only=True)
class SignalBinding:
    """How a :class:`LinearController` reads the measurement vector and fills the command
    (set by :meth:`LinearController.check_signals`).

    Attributes
    ----------
    inputs : index in the measurement vector of each controller input.
    torque_rows : ``(output row, body axis)`` of each torque output.
    hinge_rows : ``(output row, hinge index among the commands)`` of each hinge output.
    """

    inputs: NDArray[np.int_]
    torque_rows: tuple[tuple[int, int], ...]
    hinge_rows: tuple[tuple[int, int], ...]


class LinearController(DiscreteController):
    """A discrete linear controller ``x+ = A x + B y, u = C x + D y``.

    Parameters
    ----------
    sys
        Discrete ``StateSpace`` with ``dt > 0``; input names from the measurement signals,
        output names from the command signals (listed in the module docstring).
    discretisation
        How it was obtained from a continuous design (``None``: designed in discrete time);
        kept for reports.
    """

    def __init__(
        self,
        sys: ct.StateSpace,
        *,
        name: str | None = None,
        discretisation: Discretisation | None = None,
    ) -> None:
        name = name or sys.name or "linear"
        if not ct.isdtime(sys, strict=True) or sys.dt is True:
            raise AcsInputError(
                f"controller {name!r}: a LinearController needs a discrete StateSpace with a "
                f"numeric sample period, got dt = {sys.dt} (use discretise())"
            )
        super().__init__(dt=float(sys.dt), name=name)
        self.ss = sys
        self.discretisation = discretisation
        self.input_names = tuple(sys.input_labels)
        self.output_names = tuple(sys.output_labels)
        self._A = np.asarray(sys.A, dtype=float)
        self._B = np.asarray(sys.B, dtype=float)
        self._C = np.asarray(sys.C, dtype=float)
        self._D = np.asarray(sys.D, dtype=float)
        self._x = np.zeros(sys.nstates)
        self._in_idx: np.ndarray | None = None
        self._in_key: tuple[str, ...] | None = None
        self._torque_rows: list[tuple[int, int]] = []
        self._hinge_rows: list[tuple[int, int]] = []
        self._hinges: tuple[str, ...] | None = None

    @classmethod
    def from_continuous(
        cls,
        sys: ct.StateSpace,
        dt: float,
        *,
        method: Discretisation = Discretisation.TUSTIN,
        prewarp_hz: float | None = None,
        name: str | None = None,
    ) -> LinearController:
        """Discretise a continuous controller (:func:`discretise`) and wrap it; the method is
        recorded in :attr:`discretisation` (and in the simulation result)."""
        return cls(
            discretise(sys, dt, method=method, prewarp_hz=prewarp_hz),
            name=name,
            discretisation=method,
        )

    def reset(self) -> None:
        self._x = np.zeros(self.ss.nstates)

    @property
    def matrices(self) -> ControllerMatrices:
        """The compensator's matrices (read-only views)."""
        A, B, C, D = (_read_only(m) for m in (self._A, self._B, self._C, self._D))
        return ControllerMatrices(A=A, B=B, C=C, D=D)

    @property
    def state(self) -> FloatArray:
        """The compensator state ``x`` (a copy)."""
        return self._x.copy()

    def restore_state(self, x: FloatArray) -> None:
        """Set the compensator state: a loop that stepped this law outside :meth:`step` (the
        fused sample loop, :mod:`acs.verify.fused`) hands back the state it ended in."""
        x = np.array(x, dtype=float).reshape(-1)
        if x.shape != self._x.shape:
            raise AcsInputError(
                f"controller {self.name!r}: state of size {x.size}, expected {self._x.size}"
            )
        self._x = x

    @property
    def binding(self) -> SignalBinding:
        """The signal binding of the last :meth:`check_signals` call."""
        if self._in_idx is None:
            raise AcsInputError(
                f"controller {self.name!r}: no signal binding yet (call check_signals first)"
            )
        return SignalBinding(
            inputs=_read_only(self._in_idx),
            torque_rows=tuple(self._torque_rows),
            hinge_rows=tuple(self._hinge_rows),
        )

    def check_signals(self, measurement: tuple[str, ...], commands: tuple[str, ...]) -> None:
        missing = [n for n in self.input_names if n not in measurement]
        if missing:
            raise AcsInputError(
                f"controller {self.name!r}: input(s) {missing} are not measured; available: "
                f"{', '.join(measurement)}"
            )
        bad = [n for n in self.output_names if n not in commands]
        if bad:
            raise AcsInputError(
                f"controller {self.name!r}: output(s) {bad} are not commands of this setup; "
                f"available: {', '.join(commands)}"
            )
        self._bind(measurement, commands)

    def _bind(self, measurement: tuple[str, ...], commands: tuple[str, ...]) -> None:
        self._in_idx = np.array([measurement.index(n) for n in self.input_names], dtype=int)
        self._in_key = measurement
        # command_names(): the three torques, then one hinge torque per hinge in hinge order
        # (the hinge commands are known by position, never by parsing their names).
        hinge_cmds = tuple(commands[len(TORQUE_NAMES) :])
        self._hinges = tuple(c[: -len(_HINGE_CMD)] for c in hinge_cmds)
        self._torque_rows = [
            (i, TORQUE_NAMES.index(n)) for i, n in enumerate(self.output_names) if n in TORQUE_NAMES
        ]
        self._hinge_rows = [
            (i, hinge_cmds.index(n)) for i, n in enumerate(self.output_names) if n in hinge_cmds
        ]

    def step_vector(self, y: np.ndarray) -> np.ndarray:
        """One sample of the compensator on its input vector: ``u = C x + D y``, then
        ``x <- A x + B y`` (what :meth:`step` applies after ordering the measurement)."""
        u = self._C @ self._x + self._D @ y
        self._x = self._A @ self._x + self._B @ y
        return u

    def step(self, measurement: Measurement, t: float) -> Command:
        if self._in_key is not measurement.names:
            self.check_signals(measurement.names, command_names(measurement_hinges(measurement)))
        u = self.step_vector(measurement.y[self._in_idx])
        torque = np.zeros(3)
        for i, j in self._torque_rows:
            torque[j] = u[i]
        hinge = None
        if self._hinge_rows:
            hinge = np.zeros(len(self._hinges or ()))
            for i, j in self._hinge_rows:
                hinge[j] = u[i]
        return Command(torque=torque, hinge_torque=hinge)


__all__ = [
    "ALPHA_REF_NAMES",
    "Command",
    "Controller",
    "ControllerMatrices",
    "DiscreteController",
    "Discretisation",
    "LinearController",
    "Measurement",
    "OMEGA_NAMES",
    "OMEGA_REF_NAMES",
    "SignalBinding",
    "THETA_NAMES",
    "TORQUE_NAMES",
    "command_names",
    "discretise",
    "measurement_names",
]
