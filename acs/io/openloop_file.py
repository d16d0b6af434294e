"""Open-loop simulation files (``acs simulate MODEL --scenario FILE``), TOML.

Format (SI with unit suffixes; everything but ``schema_version`` and ``duration_s`` optional)::

    schema_version = 1
    duration_s = 1000.0
    output_step_s = 0.1          # output grid (default 0.1 s); input segments start on it
    integrator_step_s = 0.0025   # ETDRK4 step (default: from the highest kept mode)
    gravity_gradient = false     # default: true when the model has an [orbit]
    formulation = "exact"        # or "small_mass"

    [initial]
    quaternion = [1, 0, 0, 0]    # q_IB, scalar first; or attitude_zyx_deg = [yaw, pitch, roll]
    omega_deg_s = [0.1, 0.2, -0.1]                  # body rate, bus axes
    hinge_angles_deg = { panel = 10.0 }
    hinge_rates_deg_s = { panel = 0.5 }
    modal = { antenna = [0.01, 0.0] }               # leading modal coordinates
    modal_rates = { panel = [0.0, 0.02] }

The ``[initial]`` keys are those of closed-loop scenario files (``docs/scenarios.md``); the
old names (``attitude_quat``, ``rate_deg_s``, ``hinge_angle_deg``, ...) are errors naming
the new key.

    [[input]]                    # piecewise constant, summed where segments overlap
    t_start_s = 0.0
    t_end_s = 10.0
    bus_torque_Nm = [0.0, 0.05, 0.0]
    hinge_torque_Nm = { panel = 0.1 }
    disturbance_torque_Nm = [0.0, 0.0, 0.0]
    force_N = [0.0, 0.0, 0.0]    # at the bus CoM, bus axes
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from acs.errors import AcsInputError, DataFileError
from acs.io.model_file import dcm_from_zyx_deg
from acs.io.nodal_csv import read_text
from acs.io.scenario_keys import reject_renamed
from acs.io.toml_schema import Table
from acs.model.attitude import from_dcm
from acs.model.nonlinear import Formulation, NonlinearPlant
from acs.model.spec import Spacecraft
from acs.sim.open_loop import InputSegment, OpenLoopRun

SCHEMA_VERSION = 1
_TOP = (
    "schema_version",
    "description",
    "duration_s",
    "output_step_s",
    "integrator_step_s",
    "gravity_gradient",
    "formulation",
    "initial",
    "input",
)
_INITIAL = (
    "quaternion",
    "attitude_zyx_deg",
    "omega_deg_s",
    "hinge_angles_deg",
    "hinge_rates_deg_s",
    "modal",
    "modal_rates",
)
_INPUT = (
    "t_start_s",
    "t_end_s",
    "bus_torque_Nm",
    "hinge_torque_Nm",
    "disturbance_torque_Nm",
    "force_N",
)


@dataclass(frozen=True, kw_only=True)
class OpenLoopScenario:
    """A parsed open-loop file; :meth:`build` turns it into a plant and a run."""

    doc: dict
    where: str
    gravity_gradient: bool | None
    formulation: Formulation

    def build(self, sc: Spacecraft) -> tuple[NonlinearPlant, OpenLoopRun]:
        top = Table.of(self.doc, where=self.where, name="scenario")
        plant = NonlinearPlant(
            sc, formulation=self.formulation, gravity_gradient=self.gravity_gradient
        )
        L = plant.layout
        x0 = plant.initial_state()
        if top.has("initial"):
            ini = top.table("initial")
            reject_renamed(ini)
            ini.check_keys(_INITIAL)
            key = ini.at_most_one(("quaternion", "attitude_zyx_deg"))
            if key == "quaternion":
                q = ini.array(key, (4,))
                nq = np.linalg.norm(q)
                if abs(nq - 1.0) > 1e-6:
                    raise ini.error(
                        f"initial.quaternion must be a unit quaternion, got norm {nq:.9g}"
                    )
                x0[L.quat] = q / nq
            elif key == "attitude_zyx_deg":
                x0[L.quat] = from_dcm(dcm_from_zyx_deg(*ini.array(key, (3,))))
            if ini.has("omega_deg_s"):
                x0[L.u.start : L.u.start + 3] = np.deg2rad(ini.array("omega_deg_s", (3,)))
            for field_name, base in (
                ("hinge_angles_deg", L.s.start),
                ("hinge_rates_deg_s", L.u.start + 3),
            ):
                for name, val in _named(ini, field_name, L.hinge_names, "hinged appendage"):
                    x0[base + L.hinge_names.index(name)] = np.deg2rad(
                        ini.to_array(val, f"initial.{field_name}.{name}", ())
                    )
            for field_name, base in (("modal", L.s.start), ("modal_rates", L.u.start + 3)):
                for name, val in _named(ini, field_name, L.appendage_names, "appendage"):
                    k = L.appendage_names.index(name)
                    arr = ini.to_array(val, f"initial.{field_name}.{name}", (None,))
                    if arr.size > L.n_modes[k]:
                        raise ini.error(
                            f"initial.{field_name}.{name} has {arr.size} values, "
                            f"appendage {name!r} has {L.n_modes[k]} modes"
                        )
                    sl = L.modal_slice(k)
                    x0[base + sl.start : base + sl.start + arr.size] = arr
        segments = []
        for i, entry in enumerate(top.table_list("input")):
            seg = Table.of(entry, where=f"{self.where}: input {i + 1}", name="input")
            seg.check_keys(_INPUT, required=("t_start_s", "t_end_s"))
            t0 = seg.number("t_start_s", nonnegative=True)
            t1 = seg.number("t_end_s", positive=True)
            if t1 <= t0:
                raise seg.error(f"t_end_s must be > t_start_s, got {t0} .. {t1}")
            w = np.zeros(L.nw)
            w[0:3] = seg.array("bus_torque_Nm", (3,), default=np.zeros(3))
            for name, val in _named(seg, "hinge_torque_Nm", L.hinge_names, "hinged appendage"):
                w[3 + L.hinge_names.index(name)] = float(
                    seg.to_array(val, f"hinge_torque_Nm.{name}", ())
                )
            w[3 + L.nh : 6 + L.nh] = seg.array("disturbance_torque_Nm", (3,), default=np.zeros(3))
            w[6 + L.nh : 9 + L.nh] = seg.array("force_N", (3,), default=np.zeros(3))
            segments.append(InputSegment(t_start=t0, t_end=t1, w=w))
        duration = top.number("duration_s", positive=True)  # errors name the file (top)
        output_step = top.number("output_step_s", default=0.1, positive=True)
        if top.has("integrator_step_s"):
            step = top.number("integrator_step_s", positive=True)
        else:  # from the highest kept mode and the 1e-10 drift target (acs.sim.step)
            from acs.sim.step import default_step

            angles = {h: float(x0[L.s.start + i]) for i, h in enumerate(L.hinge_names)}
            step = default_step(plant, hinge_angles=angles)
        try:
            run = OpenLoopRun(
                x0=x0,
                duration=duration,
                output_step=output_step,
                step=step,
                segments=tuple(segments),
            )
        except AcsInputError as exc:  # the grid and step-count checks: not located yet
            raise exc.located(self.where) from None
        return plant, run


def _named(table: Table, key: str, names: tuple[str, ...], what: str):
    if not table.has(key):
        return []
    sub = table.table(key)
    for name in sub.data:
        if name not in names:
            raise sub.error(f"{key}: no {what} {name!r}; have {list(names)}")
    return list(sub.data.items())


def load_openloop(path: Path) -> OpenLoopScenario:
    """Read an open-loop simulation file (checks keys; values are checked in ``build``)."""
    path = Path(path)
    try:
        doc = tomllib.loads(read_text(path))
    except (ValueError, RecursionError) as exc:
        raise DataFileError(f"not valid TOML ({exc})", where=str(path)) from None
    top = Table.of(doc, where=str(path), name="scenario")
    if top.data.get("schema_version") != SCHEMA_VERSION:
        raise top.error(
            f"unsupported schema_version {top.data.get('schema_version')!r} "
            f"(this acs reads {SCHEMA_VERSION})"
        )
    top.check_keys(_TOP, required=("duration_s",))
    gg = top.data.get("gravity_gradient")
    if gg is not None and not isinstance(gg, bool):
        raise top.error(f"gravity_gradient must be true or false, got {gg!r}")
    form = top.string("formulation", default="exact", choices=("exact", "small_mass"))
    return OpenLoopScenario(
        doc=doc, where=str(path), gravity_gradient=gg, formulation=Formulation(form)
    )


def write_openloop_csv(path: Path, names: list[str], data: np.ndarray) -> Path:
    """Write an open-loop result as CSV, atomically (whole or not at all).

    Parameters
    ----------
    path
        The final ``.csv`` (checked by the caller before the run).
    names
        Column names, written as the header line.
    data
        ``(rows, len(names))`` values, written with 17 significant digits (round-trips).

    Returns
    -------
    Path
        ``path``.
    """
    from acs.io.atomic import atomic_path

    with atomic_path(path) as tmp:
        np.savetxt(tmp, data, delimiter=",", header=",".join(names), comments="", fmt="%.17g")
    return Path(path)
