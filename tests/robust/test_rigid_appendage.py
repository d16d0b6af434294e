# ruff: noqa: E501  (fixed-width solver lines and long literal inputs)
"""Defect 3 of issue 12: rigid appendages (mass, centre of mass, inertia; no modes).

A rigid panel hinged about the bus z axis on a free-floating bus: with every offset in the
x-y plane and no xz/yz products of inertia the yaw of the bus and the hinge angle decouple
from roll and pitch. Translation is eliminated about the system centre of mass, so with the
reduced mass ``mu = m_b m / (m_b + m)``, ``d = h + c`` (bus CoM to panel CoM, ``h`` the hinge
point, ``c`` the panel CoM from the hinge) and the panel inertia ``I_c`` about its own CoM:

    T = 1/2 J_b th'^2 + 1/2 I_c (th' + ph')^2 + 1/2 mu |z x (d th' + c ph')|^2

    M = [[J_b + I_c + mu |d|^2,  I_c + mu d.c],
         [I_c + mu d.c,          I_c + mu |c|^2]],   K = diag(0, k)

and ``det(K - w^2 M) = 0`` gives the one elastic root ``w^2 = k M_11 / det M`` (plus a rigid
yaw root at 0). The test writes the same panel in every input format and compares that
closed form with ``acs modes --json`` and ``acs linearise`` (its JSON and the eigenvalues
of the A matrix it writes).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from acs.cli.main import main
from acs.io.nodal import write_nodal_npz
from acs.io.nodal_csv import write_nodal_csv
from acs.model.spec import NodalModes

BUS_MASS, BUS_J = 100.0, (10.0, 12.0, 14.0)
HINGE = np.array([0.5, 0.0, 0.0])
K_SPRING = 3.0
# The panel: three point masses in the bus x-y plane (nodal formats; a flat body, so
# J_zz = J_xx + J_yy, allowed); the same mass, centre of mass and inertia about it for the
# rigid and interface formats.
NODES = np.array([[0.5, 0.3, 0.0], [1.5, -0.3, 0.0], [1.2, 0.4, 0.0]])
NODE_MASS = np.array([5.0, 5.0, 2.0])
MASS = float(NODE_MASS.sum())
COM = (NODE_MASS @ NODES) / MASS
_rel = NODES - COM
I_COM = sum(
    mi * (np.dot(r, r) * np.eye(3) - np.outer(r, r)) for mi, r in zip(NODE_MASS, _rel, strict=True)
)
I_HINGE = I_COM + MASS * (np.dot(COM, COM) * np.eye(3) - np.outer(COM, COM))
#: Both sides are a handful of double operations and one small symmetric eigen-solve
#: (relative error ~1e-15); 1e-10 leaves room and still catches any modelling slip.
RTOL = 1e-10


def closed_form_hz() -> float:
    mu = BUS_MASS * MASS / (BUS_MASS + MASS)
    c, d = COM[:2], (HINGE + COM)[:2]
    ic = I_COM[2, 2]
    m11, m12, m22 = BUS_J[2] + ic + mu * d @ d, ic + mu * d @ c, ic + mu * c @ c
    return math.sqrt(K_SPRING * m11 / (m11 * m22 - m12**2)) / (2.0 * math.pi)


def _mat(a) -> str:
    return "[" + ", ".join("[" + ", ".join(repr(float(v)) for v in row) + "]" for row in a) + "]"


def _vec(v) -> str:
    return "[" + ", ".join(repr(float(x)) for x in v) + "]"


def _modal_data(fmt: str, folder: Path) -> str:
    nodal = NodalModes(node_ids=np.array([1, 2, 3]), r=NODES, m=NODE_MASS,
                       phi_t=np.zeros((3, 3, 0)), Omega=np.zeros(0), zeta=np.zeros(0))  # fmt: skip
    if fmt == "npz":
        write_nodal_npz(folder / "panel.npz", nodal)
        return 'file = "panel.npz"'
    if fmt == "csv":
        write_nodal_csv(folder / "panel.csv", nodal)
        return 'file = "panel.csv"'
    if fmt == "rigid":
        return (
            f"rigid = {{ mass_kg = {MASS!r}, com_m = {_vec(COM)}, inertia_kgm2 = {_mat(I_COM)} }}"
        )
    iface = {"mass_kg": MASS, "first_moment_kgm": (MASS * COM).tolist(),
             "inertia_kgm2": I_HINGE.tolist(), "frequencies_hz": []}  # fmt: skip
    if fmt == "json":
        (folder / "panel.json").write_text(json.dumps(iface))
        return 'interface_file = "panel.json"'
    return (
        f"interface = {{ mass_kg = {MASS!r}, first_moment_kgm = {_vec(MASS * COM)}, "
        f"inertia_kgm2 = {_mat(I_HINGE)}, frequencies_hz = [] }}"
    )


def write_model(folder: Path, fmt: str, kind: str = "hinged") -> Path:
    hinge = (
        f"axis = [0.0, 0.0, 1.0]\nspring_Nm_per_rad = {K_SPRING!r}\n" if kind == "hinged" else ""
    )
    path = folder / f"rigid_{fmt}.toml"
    path.write_text(
        f'schema_version = 1\nname = "rigid_{fmt}"\n[bus]\nmass_kg = {BUS_MASS!r}\n'
        f"inertia_kgm2 = {_mat(np.diag(BUS_J))}\n"
        f'[[appendage]]\nname = "panel"\nkind = "{kind}"\npoint_m = {_vec(HINGE)}\n{hinge}'
        f"[appendage.modal_data]\n{_modal_data(fmt, folder)}\n"
    )
    return path


FORMATS = ("rigid", "interface", "json", "npz", "csv")


@pytest.mark.parametrize("fmt", FORMATS)
def test_hinged_rigid_panel_frequency_closed_form(tmp_path, capsys, fmt):
    model = write_model(tmp_path, fmt)
    want = closed_form_hz()
    assert main(["modes", str(model), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["appendages"][0]["modes"] == [] and out["warnings"] == []
    elastic = [m["freq_hz"] for m in out["system"]["modes"] if not m["rigid"]]
    assert len(elastic) == 1 and elastic[0] == pytest.approx(want, rel=RTOL, abs=0)

    npz = tmp_path / "reports" / "lin.npz"
    assert main(["linearise", str(model), "--out", str(npz), "--json"]) == 0
    lin = json.loads(capsys.readouterr().out)
    assert lin["elastic_freq_hz"] == [pytest.approx(want, rel=RTOL, abs=0)]
    with np.load(npz) as data:
        lam = np.linalg.eigvals(data["A"])
    # A's eigenvalues: six zeros (attitude) and +-i w (the hinge); spring only, no damper.
    w = np.sort(np.abs(lam.imag))[-1] / (2.0 * math.pi)
    assert w == pytest.approx(want, rel=RTOL, abs=0)


@pytest.mark.parametrize("fmt", FORMATS)
def test_clamped_rigid_panel_adds_its_inertia(tmp_path, capsys, fmt):
    """Clamped: a rigid satellite, B's torque block is the inverse of the system inertia."""
    model = write_model(tmp_path, fmt, kind="clamped")
    npz = tmp_path / "reports" / "lin.npz"
    assert main(["linearise", str(model), "--out", str(npz), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["elastic_freq_hz"] == []
    mu = BUS_MASS * MASS / (BUS_MASS + MASS)
    d = HINGE + COM
    J_sys = np.diag(BUS_J) + I_COM + mu * (d @ d * np.eye(3) - np.outer(d, d))  # parallel axis
    with np.load(npz) as data:
        inputs = [str(s) for s in data["inputs"]]
        states = [str(s) for s in data["states"]]
        B = data["B"]
    rows = [states.index(f"omega_{a}") for a in "xyz"]
    cols = [inputs.index(f"T_{a}") for a in "xyz"]
    # Same conditioning argument as RTOL: a 3x3 inverse of a well-conditioned inertia.
    np.testing.assert_allclose(B[np.ix_(rows, cols)], np.linalg.inv(J_sys), rtol=RTOL, atol=1e-14)


def test_rigid_nodal_npz_does_not_crash_the_mass_check(tmp_path, capsys):
    """The issue's reproduction: a nodal file with zero modes (argmax of an empty sequence)."""
    assert main(["modes", str(write_model(tmp_path, "npz"))]) == 0
    assert "0 cantilever modes" in capsys.readouterr().out


def test_rigid_table_errors_name_the_field(tmp_path, capsys):
    model = write_model(tmp_path, "rigid")
    model.write_text(model.read_text().replace("com_m", "com_mm"))
    assert main(["modes", str(model)]) == 2
    err = capsys.readouterr().err
    assert "rigid" in err and "com_mm" in err and str(model) in err
    model = write_model(tmp_path, "interface")
    model.write_text(model.read_text().replace("frequencies_hz = []",
                                               "frequencies_hz = [], participation_t = [[1.0]]"))  # fmt: skip
    assert main(["modes", str(model)]) == 2
    assert "participation_t" in capsys.readouterr().err
