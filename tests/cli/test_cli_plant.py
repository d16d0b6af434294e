"""CLI: acs modes / linearise / simulate, called through main([...])."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import scipy.io

from acs.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
SEED = str(ROOT / "models" / "seed_sat.toml")


def test_help_lists_commands(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    for cmd in ("modes", "linearise", "simulate", "import-nastran"):
        assert cmd in out


def test_modes_json(capsys):
    assert main(["modes", SEED, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    ant = doc["appendages"][0]
    assert ant["appendage"] == "antenna" and len(ant["modes"]) == 12
    sysm = doc["system"]["modes"]
    assert sum(m["rigid"] for m in sysm) == 3  # attitude only: the hinge has a spring
    # Coupled elastic frequencies lie above... the lowest is the sprung hinge mode.
    f = [m["freq_hz"] for m in sysm if not m["rigid"]]
    assert f == sorted(f) and f[0] > 0.1


def test_modes_text(capsys):
    assert main(["modes", SEED]) == 0
    out = capsys.readouterr().out
    assert "coupled system modes" in out and "antenna" in out


def test_linearise_writes_npz_and_mat(tmp_path, capsys):
    out = tmp_path / "lin.npz"
    rc = main(
        [
            "linearise",
            SEED,
            "--truncate",
            "modes=4",
            "--hinge-angle",
            "panel=30",
            "--operating-point",
            "lvlh",
            "--out",
            str(out),
            "--json",
        ]
    )
    assert rc == 0
    summary = json.loads(capsys.readouterr().out)
    data = np.load(out)
    n = 6 + 2 + 2 * (4 + 4)
    assert data["A"].shape == (n, n) and summary["n_states"] == n
    assert list(data["inputs"]) == ["T_x", "T_y", "T_z", "panel_M_e", "Td_x", "Td_y", "Td_z"]
    assert "antenna_boresight_x" in list(data["outputs"])
    mat = scipy.io.loadmat(tmp_path / "lin.mat")
    np.testing.assert_array_equal(mat["A"], data["A"])
    # Holding hinge torque at 30 deg = spring stiffness x angle (20 N m/rad in the model),
    # plus the gravity-gradient and centrifugal hinge loads at LVLH (~2e-5 N m: n^2 J ~ 1e-6 x
    # panel inertia ~ 20 kg m^2): tolerance 1e-4 N m.
    assert summary["trim_inputs"]["panel_M_e"] == pytest.approx(-20.0 * np.deg2rad(30), abs=1e-4)
    assert summary["trim_inputs"]["panel_M_e"] != -20.0 * np.deg2rad(30)


def test_linearise_refuses_to_overwrite(tmp_path, capsys):
    out = tmp_path / "lin.npz"
    out.write_text("user data")
    assert main(["linearise", SEED, "--out", str(out)]) == 2
    assert "exists" in capsys.readouterr().err
    assert out.read_text() == "user data"


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["linearise", "nope.toml", "--out", "x.npz"], "nope.toml"),
        (["linearise", SEED, "--truncate", "modes=-2", "--out", "x.npz"], "modes"),
        (["linearise", SEED, "--hinge-angle", "wing=10", "--out", "x.npz"], "wing"),
        (["linearise", SEED, "--hinge-angle", "panel", "--out", "x.npz"], "NAME=DEG"),
        (["linearise", SEED, "--out", "x.txt"], ".npz"),
        (["modes", SEED, "--truncate", "boom:modes=2"], "boom"),
    ],
)
def test_bad_input_exit_2_without_traceback(argv, needle, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err


def test_simulate_csv_columns(tmp_path, capsys):
    scen = tmp_path / "s.toml"
    scen.write_text(
        "schema_version = 1\nduration_s = 2.0\noutput_step_s = 0.5\n"
        "gravity_gradient = false\n"
        "[initial]\nomega_deg_s = [0.0, 0.1, 0.0]\nhinge_angles_deg = { panel = 5.0 }\n"
        "[[input]]\nt_start_s = 0.0\nt_end_s = 1.0\nbus_torque_Nm = [0.0, 0.0, 0.1]\n"
    )
    out = tmp_path / "r.csv"
    assert main(["simulate", SEED, "--scenario", str(scen), "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    header = out.read_text().splitlines()[0].split(",")
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data.shape == (5, len(header)) and summary["rows"] == 5
    for col in ("t", "quat_w", "omega_y", "panel_phi", "antenna_q1", "T_z", "energy", "H_z"):
        assert col in header
    assert data[0, header.index("panel_phi")] == pytest.approx(np.deg2rad(5.0))
    assert data[0, header.index("T_z")] == 0.1 and data[-1, header.index("T_z")] == 0.0


@pytest.mark.parametrize(
    "body,needle",
    [
        ("schema_version = 2\nduration_s = 1.0\n", "schema_version"),
        ("schema_version = 1\n", "duration_s"),
        ("schema_version = 1\nduration_s = 1.0\ndurration = 2\n", "did you mean"),
        ("schema_version = 1\nduration_s = -1.0\n", "duration_s"),
        (
            "schema_version = 1\nduration_s = 1.0\n[initial]\nhinge_angles_deg = { wing = 1.0 }\n",
            "wing",
        ),
        (
            "schema_version = 1\nduration_s = 1.0\n[[input]]\nt_start_s = 0.3\nt_end_s = 0.2\n",
            "t_end_s",
        ),
        (
            "schema_version = 1\nduration_s = 1.0\n[initial]\nquaternion = [1, 1, 0, 0]\n",
            "unit quaternion",
        ),
        # The old open-loop names: rejected, naming the key of docs/scenarios.md.
        (
            "schema_version = 1\nduration_s = 1.0\n[initial]\nattitude_quat = [1, 0, 0, 0]\n",
            "did you mean 'quaternion'",
        ),
        (
            "schema_version = 1\nduration_s = 1.0\n[initial]\nrate_deg_s = [0, 0, 0]\n",
            "did you mean 'omega_deg_s'",
        ),
        (
            "schema_version = 1\nduration_s = 1.0\n[initial]\nhinge_angle_deg = { panel = 1.0 }\n",
            "did you mean 'hinge_angles_deg'",
        ),
        (
            "schema_version = 1\nduration_s = 1.0\n[initial]\nhinge_rate_deg_s = { panel = 1.0 }\n",
            "did you mean 'hinge_rates_deg_s'",
        ),
        (
            "schema_version = 1\nduration_s = 1.0\n[initial]\nmodal_rate = { panel = [0.0] }\n",
            "did you mean 'modal_rates'",
        ),
    ],
)
def test_simulate_bad_scenario(tmp_path, capsys, body, needle):
    scen = tmp_path / "s.toml"
    scen.write_text(body)
    assert main(["simulate", SEED, "--scenario", str(scen), "--out", str(tmp_path / "r.csv")]) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err


def test_simulate_reports_hinge_limit_crossing(tmp_path, capsys):
    """seed_sat's panel has angle_limits of +/-170 deg: a hinge spun past it is reported.
    (Its 20 N m/rad spring on ~11 kg m^2 about the hinge axis pulls it back within ~0.3 s.)"""
    scen = tmp_path / "s.toml"
    scen.write_text(
        "schema_version = 1\nduration_s = 0.2\noutput_step_s = 0.05\n"
        "gravity_gradient = false\n"
        "[initial]\nhinge_angles_deg = { panel = 169.9 }\nhinge_rates_deg_s = { panel = 30.0 }\n"
    )
    assert (
        main(
            ["simulate", SEED, "--scenario", str(scen), "--out", str(tmp_path / "r.csv"), "--json"]
        )
        == 0
    )
    summary = json.loads(capsys.readouterr().out)
    assert any("angle_limits" in w and "t = 0.05 s" in w for w in summary["warnings"])
