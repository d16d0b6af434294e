"""The synthesis model: the plant a controller is designed on, i.e. the truncated linear
model as the controller sees it (:class:`DesignPlant`, and its sampled form
:class:`SampledPlant`).

:func:`design_plant` takes a :class:`acs.model.linearise.LinearModel` (truncated, at its
operating point) and

* closes each hinge drive's own loop (the solar-array drive holds its commanded angle with
  stiffness ``k`` and damping ``c``: ``M_e = -k phi - c phi_dot``), because the attitude
  controller commands body torque only and a free hinge is otherwise an unobservable
  integrator;
* keeps the inputs the attitude controller deals with: the body torque ``T`` (command),
  the disturbance torque ``Td`` and the reference acceleration ``alpha_ref``;
* exposes the measured signals of the controller interface (:mod:`acs.hardware.controller`):
  ``theta_*`` (attitude error), ``omega_*`` (rate error) and ``<hinge>_phi``.

Error coordinates. The controller sees the motion relative to the (possibly slewing)
reference; with ``z = z_ref + z_err`` and a rigid reference motion ``z_ref'' = (alpha_ref,
0)``, the second-order model ``M z'' + D z' + K z = B w`` gives ``M z_err'' + D z_err' +
K z_err = B w - M (alpha_ref, 0)`` (the attitude columns of ``D`` and ``K`` vanish at
inertial hold). In first-order form ``alpha_ref`` enters as ``-alpha_ref`` on the
``omega`` rows only; the modes feel it through ``M``.

:func:`sample` discretises it with a zero-order hold and a computational delay ``tau`` in
``[0, dt]`` (the command computed at ``t_k`` is applied at ``t_k + tau``)::

    x_{k+1} = Phi x_k + G0 u_k + G1 u_{k-1} + Gd d_k

with ``G0 = int_0^{dt-tau} e^{As} ds B`` and ``G1 = e^{A(dt-tau)} int_0^tau e^{As} ds B``
([1]_ §4.3.4); disturbances and the reference acceleration are held over the sample.

References
----------
.. [1] K. J. Åström, B. Wittenmark, *Computer-Controlled Systems*, 3rd ed., 1997.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import control as ct
import numpy as np
from numpy.typing import NDArray

from acs.analysis.sampling import zoh_integrals
from acs.design.errors import DesignError
from acs.model.linear_analytic import SecondOrder
from acs.model.linearise import LinearModel
from acs.model.modes import SystemModes, system_modes
from acs.model.roles import Role, StateRoles

FloatArray = NDArray[np.float64]

TORQUE = ("T_x", "T_y", "T_z")
DISTURBANCE = ("Td_x", "Td_y", "Td_z")
ALPHA_REF = ("alpha_ref_x", "alpha_ref_y", "alpha_ref_z")
THETA = ("theta_x", "theta_y", "theta_z")
OMEGA = ("omega_x", "omega_y", "omega_z")

__all__ = ["DesignPlant", "HingeDrive", "SampledPlant", "design_plant", "sample"]


@dataclass(frozen=True, kw_only=True)
class HingeDrive:
    """The inner position loop of a hinge drive, as seen by the structure.

    Attributes
    ----------
    stiffness : float
        ``k`` (N m/rad), >= 0, added to the hinge's own spring.
    damping : float
        ``c`` (N m s/rad), >= 0, added to the hinge's own damper.
    """

    stiffness: float
    damping: float

    def __post_init__(self) -> None:
        for name in ("stiffness", "damping"):
            v = float(getattr(self, name))
            if not math.isfinite(v) or v < 0.0:
                raise DesignError(f"hinge drive {name} must be >= 0, got {v}")


@dataclass(frozen=True, kw_only=True)
class DesignPlant:
    """The continuous truncated plant the controller is designed on, in error coordinates:
    hinge drives closed, inputs body torque, disturbance torque and reference acceleration
    (which enters as ``-alpha_ref`` on the rate rows; module docstring).

    Attributes
    ----------
    sys : StateSpace
        Inputs ``T_x, T_y, T_z, Td_x, Td_y, Td_z, alpha_ref_x, alpha_ref_y, alpha_ref_z``;
        outputs every state then the pointing outputs of the linear model.
    J : (3, 3)
        Rigid-body inertia of the whole spacecraft about its centre of mass (kg m^2): the
        attitude block of the mass matrix (appendages moving with the bus).
    modes : SystemModes
        Coupled modes with the hinge drives closed.
    second_order : SecondOrder
        ``M, D, K, B`` with the hinge drives closed.
    hinge_names : tuple of str
    hinge_drives : mapping
        Drive loops closed on the plant, by hinge name.
    roles : StateRoles
        Role of every state (those of the linear model: :mod:`acs.model.roles`).
    """

    sys: ct.StateSpace
    J: FloatArray
    modes: SystemModes
    second_order: SecondOrder
    hinge_names: tuple[str, ...]
    hinge_drives: Mapping[str, HingeDrive] = field(default_factory=dict)
    roles: StateRoles

    def indices(self, *roles: Role, owner: str | None = None) -> list[int]:
        """State indices of the given roles, e.g. ``plant.indices(Role.MODAL_RATE)``."""
        return self.roles.indices(*roles, owner=owner)

    @property
    def state_names(self) -> tuple[str, ...]:
        return tuple(self.sys.state_labels)

    @property
    def n(self) -> int:
        return int(self.sys.nstates)

    @property
    def A(self) -> FloatArray:
        return np.asarray(self.sys.A, dtype=float)

    def input_matrix(self, names: tuple[str, ...]) -> FloatArray:
        """Columns of ``B`` for the named inputs."""
        labels = list(self.sys.input_labels)
        return np.asarray(self.sys.B, dtype=float)[:, [_index(labels, n, "input") for n in names]]

    def output_matrix(self, names: tuple[str, ...]) -> tuple[FloatArray, FloatArray]:
        """Rows of ``(C, D)`` for the named outputs (states or pointing outputs)."""
        labels = list(self.sys.output_labels)
        rows = [_index(labels, n, "output") for n in names]
        return np.asarray(self.sys.C, dtype=float)[rows], np.asarray(self.sys.D, dtype=float)[rows]

    def flexible_modes(self) -> list[int]:
        """Indices into :attr:`modes` of the non-rigid modes."""
        return [k for k in range(self.modes.freq_hz.size) if not self.modes.rigid[k]]

    def dispersion_shares(self) -> tuple[tuple[float, float, float], ...]:
        """``(omega rad/s, e_K, e_D)`` of every flexible coupled mode: the share of its
        modal stiffness ``phi^T K phi`` and damping ``phi^T D phi`` held by the appendages'
        cantilever modal coordinates (the rest: hinge springs and drives, which a cantilever
        frequency dispersion does not move). Scaling every cantilever frequency by ``k``
        and damping ratio by ``c`` moves the mode, to first order in its shape (Rayleigh),
        to ``omega' = omega sqrt(1 + (k^2 - 1) e_K)`` with damping ``2 zeta' omega' = 2 zeta
        omega (1 + (k c - 1) e_D)`` (:mod:`acs.analysis.flexible`)."""
        so = self.second_order
        nq0 = 3 + len(self.hinge_names)
        K = 0.5 * (so.K + so.K.T)
        Dm = 0.5 * (so.D + so.D.T)
        out = []
        for k in self.flexible_modes():
            phi = self.modes.shapes[:, k]
            kt, dt_ = float(phi @ K @ phi), float(phi @ Dm @ phi)
            kq = float(phi[nq0:] @ K[nq0:, nq0:] @ phi[nq0:])
            dq = float(phi[nq0:] @ Dm[nq0:, nq0:] @ phi[nq0:])
            e_k = min(max(kq / kt, 0.0), 1.0) if kt > 0 else 1.0
            e_d = min(max(dq / dt_, 0.0), 1.0) if dt_ > 0 else 1.0
            out.append((2.0 * math.pi * float(self.modes.freq_hz[k]), e_k, e_d))
        return tuple(out)


def _index(labels: list[str], name: str, what: str) -> int:
    try:
        return labels.index(name)
    except ValueError:
        raise DesignError(f"the design plant has no {what} {name!r}") from None


def design_plant(
    lin: LinearModel,
    *,
    hinge_drives: Mapping[str, HingeDrive] | None = None,
    rigid_hz: float = 1e-3,
) -> DesignPlant:
    """Build the :class:`DesignPlant` of ``lin``: close each hinge drive loop
    (``M_e = -k phi - c phi_dot``), keep the inputs ``T``, ``Td`` and ``alpha_ref`` and
    recompute the coupled modes with the drives closed.

    Parameters
    ----------
    lin
        Truncated linear model (``acs.model.truncated_model.linear_model``).
    hinge_drives
        Drive loop per hinge name; hinges not named keep only their own spring/damper.
        A hinge with neither spring nor drive is a free rigid-body motion the attitude
        loop cannot hold: an error.
    rigid_hz
        Coupled modes below this frequency (Hz) count as rigid-body modes.

    Raises
    ------
    DesignError
        A drive names no hinge of the model, or a hinge has neither spring nor drive.
    """
    drives = dict(hinge_drives or {})
    hinges = tuple(lin.layout.hinge_names)
    for name in drives:
        if name not in hinges:
            raise DesignError(f"hinge drive for {name!r}: no such hinge; hinges: {list(hinges)}")
    so = lin.second_order
    sys = lin.sys
    A = np.array(sys.A, dtype=float)
    B = np.array(sys.B, dtype=float)
    states = list(sys.state_labels)
    inputs = list(sys.input_labels)
    roles = lin.roles
    K2, D2 = so.K.copy(), so.D.copy()
    for i, h in enumerate(hinges):
        drive = drives.get(h)
        if drive is None:
            continue
        b = B[:, inputs.index(f"{h}_M_e")]
        ip, iv = roles.index(Role.HINGE_ANGLE, h), roles.index(Role.HINGE_RATE, h)
        A[:, ip] -= b * drive.stiffness
        A[:, iv] -= b * drive.damping
        bz = so.B[:, 3 + i]
        K2[:, 3 + i] += bz * drive.stiffness
        D2[:, 3 + i] += bz * drive.damping
    so2 = SecondOrder(M=so.M, D=D2, K=K2, B=so.B)
    for i, h in enumerate(hinges):
        if K2[3 + i, 3 + i] <= 0.0:
            raise DesignError(
                f"hinge {h!r} has no spring and no drive loop: give its drive stiffness and "
                f"damping (actuators.hinge_drive.{h})"
            )
    E = np.zeros((A.shape[0], 3))
    for j, i in enumerate(roles.indices(Role.RATE)):
        E[i, j] = -1.0
    Bn = np.hstack(
        [B[:, [inputs.index(n) for n in TORQUE]], B[:, [inputs.index(n) for n in DISTURBANCE]], E]
    )
    new = ct.ss(
        A,
        Bn,
        np.asarray(sys.C, dtype=float),
        np.hstack(
            [
                np.asarray(sys.D, dtype=float)[:, [inputs.index(n) for n in TORQUE + DISTURBANCE]],
                np.zeros((sys.noutputs, 3)),
            ]
        ),
        states=states,
        inputs=list(TORQUE + DISTURBANCE + ALPHA_REF),
        outputs=list(sys.output_labels),
        name=f"{sys.name}_design",
    )
    modes = system_modes(so2, lin.layout, rigid_hz=rigid_hz)
    J = 0.5 * (so.M[0:3, 0:3] + so.M[0:3, 0:3].T)
    return DesignPlant(
        sys=new,
        J=J,
        modes=modes,
        second_order=so2,
        hinge_names=hinges,
        hinge_drives=drives,
        roles=roles,
    )


@dataclass(frozen=True, kw_only=True)
class SampledPlant:
    """Zero-order-hold discretisation of a design plant with computational delay ``tau``:
    ``x_{k+1} = Phi x_k + G0 u_k + G1 u_{k-1} + Gd d_k + Ga alpha_k`` (see the module docstring).

    Attributes
    ----------
    Phi, G0, G1 : arrays
        ``(n, n)``, ``(n, 3)``, ``(n, 3)`` (``G1 = 0`` without delay).
    Gd : (n, 3)
        Disturbance torque input.
    Ga : (n, 3)
        Reference acceleration input.
    dt, delay : float
        Sample period and computational delay (s).
    state_names : tuple of str
    """

    Phi: FloatArray
    G0: FloatArray
    G1: FloatArray
    Gd: FloatArray
    Ga: FloatArray
    dt: float
    delay: float
    state_names: tuple[str, ...]

    @property
    def n(self) -> int:
        return self.Phi.shape[0]

    @property
    def has_delay(self) -> bool:
        return self.delay > 0.0

    def augmented(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, tuple[str, ...]]:
        """``(Phi_a, G_a, Gd_a, Ga_a, names)`` of ``xi = (x, u_prev)``; without delay
        the plant itself (``xi = x``)."""
        if not self.has_delay:
            return self.Phi, self.G0, self.Gd, self.Ga, self.state_names
        n = self.n
        Phi = np.block([[self.Phi, self.G1], [np.zeros((3, n)), np.zeros((3, 3))]])
        G = np.vstack([self.G0, np.eye(3)])
        Gd = np.vstack([self.Gd, np.zeros((3, 3))])
        Ga = np.vstack([self.Ga, np.zeros((3, 3))])
        names = self.state_names + tuple(f"{t}_prev" for t in TORQUE)
        return Phi, G, Gd, Ga, names


def sample(plant: DesignPlant, *, dt: float, delay: float = 0.0) -> SampledPlant:
    """Discretise ``plant`` with a zero-order hold and a computational delay.

    ``G0 = int_0^{dt-tau} e^{As} ds B`` and ``G1 = e^{A(dt-tau)} int_0^tau e^{As} ds B``
    for the torque; the disturbance and the reference acceleration are held over the
    whole sample.

    Parameters
    ----------
    plant
        The continuous design plant.
    dt
        Sample period (s), > 0.
    delay
        Computational delay ``tau`` (s) in ``[0, dt]``.

    Returns
    -------
    SampledPlant

    Raises
    ------
    DesignError
        ``dt`` not > 0 or ``delay`` outside ``[0, dt]``.
    """
    dt, delay = float(dt), float(delay)
    if not math.isfinite(dt) or dt <= 0.0:
        raise DesignError(f"sample period must be > 0 s, got {dt}")
    if not math.isfinite(delay) or not 0.0 <= delay <= dt * (1 + 1e-12):
        raise DesignError(f"computational delay must be in [0, dt = {dt:g}] s, got {delay}")
    delay = min(delay, dt)
    A = plant.A
    Bu = plant.input_matrix(TORQUE)
    Bd = plant.input_matrix(DISTURBANCE)
    Ba = plant.input_matrix(ALPHA_REF)
    Phi, Gfull = zoh_integrals(A, np.hstack([Bu, Bd, Ba]), dt)
    Gu, Gd, Ga = Gfull[:, 0:3], Gfull[:, 3:6], Gfull[:, 6:9]
    if delay > 0.0:
        E1, G0 = zoh_integrals(A, Bu, dt - delay)
        _, Gtau = zoh_integrals(A, Bu, delay)
        G1 = E1 @ Gtau
    else:
        G0, G1 = Gu, np.zeros_like(Gu)
    return SampledPlant(
        Phi=Phi, G0=G0, G1=G1, Gd=Gd, Ga=Ga, dt=dt, delay=delay, state_names=plant.state_names
    )
