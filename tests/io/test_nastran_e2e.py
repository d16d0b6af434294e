"""End to end: Nastran files -> ``acs import-nastran`` -> model file -> the rest of acs.

The model-file loader and the ``modes``/``linearise`` commands belong to other modules; the
steps that need them are skipped (with the reason) where they are not available.
"""

from __future__ import annotations

import importlib.util
import json
import re
from pathlib import Path

import numpy as np
import pytest

from acs.cli.main import main
from acs.io.nastran import (
    ImportOptions,
    ResultKey,
    import_nastran,
    read_f06,
    read_interface_json,
    write_interface_json,
)

DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "nastran"
pytestmark = pytest.mark.skipif(
    not DATA.is_dir(), reason=f"Nastran test data not found at {DATA} (shared/ beside the repo)"
)
BEAM_F06 = DATA / "pynastran_beam_modes" / "beam_modes.f06"
BEAM_DAT = DATA / "pynastran_beam_modes" / "beam_modes.dat"
#: Frequencies go through 2 pi and back (NPZ stores Hz): an ulp or two.
FREQ_RTOL = 1e-14

MODEL = """\
schema_version = 1
name = "nastran_beam_sat"

[bus]
mass_kg = 100.0
inertia_kgm2 = [[10.0, 0.0, 0.0], [0.0, 12.0, 0.0], [0.0, 0.0, 9.0]]

[[appendage]]
name = "beam"
kind = "clamped"
point_m = [0.5, 0.0, 0.0]

[appendage.modal_data]
{source}
"""


def _have(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except ModuleNotFoundError:
        return False


@pytest.fixture(scope="module")
def nastran_hz() -> np.ndarray:
    return read_f06(BEAM_F06).eigenvalues[ResultKey(0, 1)].cycles


@pytest.fixture
def beam_model(tmp_path: Path) -> Path:
    """beam_modes (in-lbf-s, scaled into SI by the import) as an NPZ in a model file."""
    npz = tmp_path / "beam.npz"
    args = ["import-nastran", str(BEAM_F06), str(BEAM_DAT), "--units", "in-lbf-s"]
    assert main([*args, "--out", str(npz)]) == 0
    model = tmp_path / "beam_sat.toml"
    model.write_text(MODEL.format(source='file = "beam.npz"'))
    return model


def test_model_file_loads_the_imported_beam(beam_model, nastran_hz):
    if not _have("acs.io.model_file"):
        pytest.skip("acs.io.model_file (the model loader) is not available")
    from acs.io.model_file import load_model

    sat = load_model(beam_model)
    modes = sat.appendage("beam").modes
    np.testing.assert_allclose(modes.Omega / (2 * np.pi), nastran_hz, rtol=FREQ_RTOL)
    np.testing.assert_allclose(modes.modal_mass(), np.eye(10), atol=1e-6)


@pytest.mark.parametrize("command", ["modes", "linearise"])
def test_modes_and_linearise_run_on_it(beam_model, nastran_hz, command, tmp_path, capsys):
    if not _have(f"acs.cli.{command}"):
        pytest.skip(f"the acs {command} command (acs.cli.{command}) is not available")
    capsys.readouterr()
    extra = ["--json"] if command == "modes" else ["--out", str(tmp_path / "lin.npz")]
    assert main([command, str(beam_model), *extra]) == 0
    if command == "modes":
        numbers = [
            float(x) for x in re.findall(r"-?\d+\.\d+(?:[eE][-+]?\d+)?", capsys.readouterr().out)
        ]
        for f in nastran_hz:  # the cantilever table lists the Nastran frequencies
            assert any(abs(x - f) <= 1e-9 * f for x in numbers), f


def test_interface_json_for_the_model_file(tmp_path):
    """An interface model is written in the model file's interface_file layout."""
    nod = import_nastran([BEAM_F06, BEAM_DAT], ImportOptions(units="in-lbf-s")).modes
    from acs.model.spec import InterfaceModes

    a = nod.node_ids != 1
    m, r = nod.m[a], nod.r[a]
    I0 = sum(mi * ((ri @ ri) * np.eye(3) - np.outer(ri, ri)) for mi, ri in zip(m, r, strict=True))
    itf = InterfaceModes(
        mass=m.sum(),
        S0=(m[:, None] * r).sum(axis=0),
        I0=I0 + nod.j[a].sum(axis=0),
        M_q=np.eye(10),
        P_t=np.einsum("i,iak->ak", nod.m, nod.phi_t),
        P_r=np.einsum("i,iak->ak", nod.m, np.cross(nod.r[:, :, None], nod.phi_t, axis=1)),
        Omega=nod.Omega,
        zeta=nod.zeta,
    )
    path = tmp_path / "beam_interface.json"
    write_interface_json(path, itf)
    back = read_interface_json(path)
    np.testing.assert_array_equal(back.P_t, itf.P_t)
    np.testing.assert_allclose(back.Omega, itf.Omega, rtol=FREQ_RTOL)
    assert set(json.loads(path.read_text())) >= {"mass_kg", "participation_t", "frequencies_hz"}
    if not _have("acs.io.model_file"):
        pytest.skip("acs.io.model_file (the model loader) is not available")
    from acs.io.model_file import load_model

    model = tmp_path / "sat.toml"
    model.write_text(MODEL.format(source='interface_file = "beam_interface.json"'))
    loaded = load_model(model).appendage("beam").modes
    np.testing.assert_allclose(loaded.P_t, itf.P_t, rtol=1e-15)
    np.testing.assert_allclose(loaded.Omega, itf.Omega, rtol=FREQ_RTOL)


def test_linear_model_carries_the_nastran_cantilever_frequencies(beam_model, nastran_hz):
    """In the linearised model (small-mass form: the modal block is not corrected by 1/m),
    the modal stiffness and mass blocks give back the Nastran frequencies (1e-12: round-off
    of a 10x10 eigenproblem); on a bus 1e9 times heavier the coupled elastic frequencies
    tend to them (1e-6: O(m_beam / m_bus) coupling)."""
    import dataclasses

    import scipy.linalg as sla

    from acs.io.model_file import load_model
    from acs.model.nonlinear import Formulation
    from acs.model.truncated_model import linear_model

    sat = load_model(beam_model)
    lin, _ = linear_model(sat, formulation=Formulation.SMALL_MASS)
    so = lin.second_order
    q = slice(3, 3 + 10)
    f = np.sqrt(sla.eigh(so.K[q, q], so.M[q, q], eigvals_only=True)) / (2 * np.pi)
    np.testing.assert_allclose(np.sort(f), np.sort(nastran_hz), rtol=1e-12)
    heavy = dataclasses.replace(
        sat, bus=dataclasses.replace(sat.bus, mass=sat.bus.mass * 1e9, J=sat.bus.J * 1e9)
    )
    lin_h, _ = linear_model(heavy)
    so = lin_h.second_order
    lam = np.sort(sla.eigh(so.K, so.M, eigvals_only=True))[3:]
    np.testing.assert_allclose(np.sqrt(lam) / (2 * np.pi), np.sort(nastran_hz), rtol=1e-6)
