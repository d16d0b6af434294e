# ruff: noqa: E501  (fixed-width solver lines and long literal inputs)
"""Small synthetic input files for the issue-12 robustness tests (written by the tests).

Every writer returns the path it wrote. The inputs are chosen cheap to run: a bus with one
hinged two-node appendage with two modes (nodal data, mass-orthonormal by construction),
open-loop and closed-loop scenarios of a second or two, and a tiny Nastran SOL 103 job
(three grids, two modes) as f06, punch and bulk data.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from acs.io.nodal import write_nodal_npz
from acs.io.nodal_csv import write_nodal_csv
from acs.model.spec import NodalModes

#: Two nodes of 2 kg at x = 1 and 2 m (y = 0.2, 0.3 m); the hinge axis is z, normal to the mode shapes; modes z-translations (0.5, 0.5) and (0.5, -0.5):
#: sum m phi^T phi = I exactly.
NODE_MASS = 2.0
FREQ_HZ = (1.5, 4.0)


def nodal_modes() -> NodalModes:
    phi = np.zeros((2, 3, 2))
    phi[:, 2, 0] = (0.5, 0.5)
    phi[:, 2, 1] = (0.5, -0.5)
    return NodalModes(
        node_ids=np.array([1, 2]),
        r=np.array([[1.0, 0.2, 0.0], [2.0, 0.3, 0.0]]),
        m=np.full(2, NODE_MASS),
        phi_t=phi,
        Omega=2 * np.pi * np.array(FREQ_HZ),
        zeta=np.full(2, 0.01),
    )


def write_npz(path: Path) -> Path:
    write_nodal_npz(path, nodal_modes())
    return path


def write_csv(path: Path) -> Path:
    write_nodal_csv(path, nodal_modes())
    return path


def interface_dict() -> dict:
    m = nodal_modes()
    r, A = m.r, m.phi_t
    P_t = np.einsum("i,iak->ak", m.m, A)
    P_r = np.einsum("i,iak->ak", m.m, np.cross(r[:, :, None], A, axis=1))
    I0 = sum(mi * (ri @ ri * np.eye(3) - np.outer(ri, ri)) for mi, ri in zip(m.m, r, strict=True))
    I0 = I0 + 0.01 * np.eye(3)  # a little rotary inertia: a valid (non-line) inertia tensor
    return {
        "mass_kg": float(m.m.sum()),
        "first_moment_kgm": (m.m @ r).tolist(),
        "inertia_kgm2": I0.tolist(),
        "participation_t": P_t.tolist(),
        "participation_r": P_r.tolist(),
        "frequencies_hz": list(FREQ_HZ),
    }


def write_interface_json(path: Path) -> Path:
    path.write_text(json.dumps(interface_dict(), indent=1))
    return path


MODEL_TOML = """schema_version = 1
name = "tiny"
[bus]
mass_kg = 100.0
inertia_kgm2 = [[10.0, 0.0, 0.0], [0.0, 12.0, 0.0], [0.0, 0.0, 14.0]]
com_offset_m = [0.0, 0.0, 0.0]

[[appendage]]
name = "wing"
kind = "hinged"
point_m = [0.5, 0.0, 0.0]
axis = [0.0, 0.0, 1.0]
spring_Nm_per_rad = 5.0
damper_Nms_per_rad = 1.0

[appendage.modal_data]
{source}
"""


def write_model(folder: Path, source: str = "npz") -> Path:
    """The tiny model with its modal data from ``npz``, ``csv``, ``json`` or ``rigid``."""
    if source == "npz":
        write_npz(folder / "wing.npz")
        line = 'file = "wing.npz"'
    elif source == "csv":
        write_csv(folder / "wing.csv")
        line = 'file = "wing.csv"'
    elif source == "json":
        write_interface_json(folder / "wing.json")
        line = 'interface_file = "wing.json"'
    else:
        line = "rigid = { mass_kg = 4.0, com_m = [1.5, 0.0, 0.0], inertia_kgm2 = [[0.1, 0, 0], [0, 1.0, 0], [0, 0, 1.0]] }"
    path = folder / "tiny.toml"
    path.write_text(MODEL_TOML.format(source=line))
    return path


OPENLOOP_TOML = """schema_version = 1
duration_s = 2.0
output_step_s = 0.1
integrator_step_s = 0.01

[initial]
quaternion = [1.0, 0.0, 0.0, 0.0]
omega_deg_s = [0.0, 0.0, 0.5]
hinge_angles_deg = { wing = 0.0 }

[[input]]
t_start_s = 0.0
t_end_s = 1.0
bus_torque_Nm = [0.01, 0.0, -0.02]
"""


def write_openloop(path: Path) -> Path:
    path.write_text(OPENLOOP_TOML)
    return path


CLOSEDLOOP_TOML = """schema_version = 1
name = "tiny_hold"
duration_s = 2.0
seed = 1

[reference]
kind = "hold"

[[disturbance]]
kind = "constant"
torque_Nm = [1.0e-4, 0.0, 0.0]

[controller]
kind = "pd"
bandwidth_hz = 0.05
damping = 0.7
sample_period_s = 0.1
"""


def write_closedloop(path: Path) -> Path:
    path.write_text(CLOSEDLOOP_TOML)
    return path


# ----------------------------------------------------------------------------- Nastran

_LAM = [(2 * math.pi * f) ** 2 for f in FREQ_HZ]
_PAGE = "1    TINY SOL 103                                  DECEMBER  1, 2026  SIMCENTER NASTRAN  PAGE {:5d}"


def f06_text() -> str:
    """Eigenvalues and eigenvectors of the three-grid job (grid 1 the clamp)."""
    m = nodal_modes()
    out = [_PAGE.format(1), "     ", "0                                                       SUBCASE 1",
           "                                              R E A L   E I G E N V A L U E S",
           "   MODE    EXTRACTION      EIGENVALUE            RADIANS             CYCLES            GENERALIZED         GENERALIZED",
           "    NO.       ORDER                                                                       MASS              STIFFNESS"]  # fmt: skip
    for k, lam in enumerate(_LAM, start=1):
        w = math.sqrt(lam)
        out.append(f"{k:9d}{k:10d}        {lam:.6E}        {w:.6E}        {w / 2 / math.pi:.6E}"
                   f"        {1.0:.6E}        {lam:.6E}")  # fmt: skip
    for k in range(2):
        out += [_PAGE.format(2 + k), "     ", "0                                                       SUBCASE 1",
                f"      EIGENVALUE =  {_LAM[k]:.6E}",
                f"          CYCLES =  {FREQ_HZ[k]:.6E}         R E A L   E I G E N V E C T O R   N O .{k + 1:11d}",
                "",
                "      POINT ID.   TYPE          T1             T2             T3             R1             R2             R3"]  # fmt: skip
        out.append(
            f"{1:14d}      G      0.0            0.0            0.0            0.0            0.0            0.0"
        )
        for g in range(2):
            z = m.phi_t[g, 2, k]
            out.append(
                f"{g + 2:14d}      G      0.0            0.0           {z: .6E}   0.0            0.0            0.0"
            )
    out.append("0                                   * * * END OF JOB * * *")
    return "\n".join(out) + "\n"


def pch_text() -> str:
    m = nodal_modes()
    lines = []
    for k in range(2):
        lines += ["$TITLE   = TINY", "$EIGENVECTOR", "$REAL OUTPUT", "$SUBCASE ID =           1",
                  f"$EIGENVALUE =  {_LAM[k]:.7E}  MODE =     {k + 1}"]  # fmt: skip
        for g in range(3):
            z = 0.0 if g == 0 else m.phi_t[g - 1, 2, k]
            lines.append(f"{g + 1:10d}{'G':>8s}{0.0:18.6E}{0.0:18.6E}{z:18.6E}")
            lines.append(f"-CONT-{'':12s}{0.0:18.6E}{0.0:18.6E}{0.0:18.6E}")
    return "\n".join(f"{ln:72s}{n + 1:8d}" for n, ln in enumerate(lines)) + "\n"


def bulk_text() -> str:
    return "\n".join([
        "$ tiny deck: SI units",
        "GRID,1,0,0.,0.,0.",
        "GRID,2,0,1.,0.2,0.",
        "GRID,3,0,2.,0.3,0.",
        f"CONM2,12,2,0,{NODE_MASS}",
        f"CONM2,13,3,0,{NODE_MASS}",
        "ENDDATA",
    ]) + "\n"  # fmt: skip


def write_nastran(folder: Path) -> tuple[Path, Path, Path]:
    f06, pch, bdf = folder / "tiny.f06", folder / "tiny.pch", folder / "tiny.bdf"
    f06.write_text(f06_text(), encoding="latin-1")
    pch.write_text(pch_text(), encoding="latin-1")
    bdf.write_text(bulk_text(), encoding="latin-1")
    return f06, pch, bdf
