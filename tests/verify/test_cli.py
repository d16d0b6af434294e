"""``acs verify`` end to end: outputs, JSON, exit codes 0/1/2, never overwriting."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from acs.cli.main import main
from tests.verify.conftest import SEED_SAT

SHORT = """
schema_version = 1
name = "short_step"
duration_s = 8.0

[reference]
kind = "hold"
quaternion = [0.9999996192, 0.0008726646, 0.0, 0.0]   # 0.1 deg about x

[initial]
quaternion = [1.0, 0.0, 0.0, 0.0]

[controller]
kind = "pd"
bandwidth_hz = 0.05
damping = 0.7
sample_period_s = 0.1
{extra}
"""


def scenario(tmp_path: Path, extra: str = "", name: str = "s.toml") -> Path:
    p = tmp_path / name
    p.write_text(SHORT.format(extra=extra))
    return p


def test_verify_writes_outputs_and_json(tmp_path, capsys) -> None:
    out = tmp_path / "out"
    code = main(
        [
            "verify",
            str(SEED_SAT),
            "--scenario",
            str(scenario(tmp_path)),
            "--out",
            str(out),
            "--json",
            "--progress",
            "never",
        ]
    )
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["scenario"] == "short_step" and summary["passed"]
    assert summary["info"]["sample_period_s"] == 0.1
    files = sorted(p.name for p in out.iterdir())
    assert files == ["short_step.csv", "short_step.json", "short_step.npz"]
    header = (out / "short_step.csv").read_text().splitlines()[0].split(",")
    for col in (
        "t",
        "theta_x",
        "pointing_error",
        "antenna_q1",
        "panel_q15_dot",
        "panel_phi",
        "antenna_boresight_error",
        "T_cmd_x",
        "meas_theta_x",
        "H_x",
    ):
        assert col in header
    npz = np.load(out / "short_step.npz")
    assert list(npz["names"]) == header and npz["data"].shape == (81, len(header))
    # Never overwrite: the same --out again is refused (exit 2), the files are untouched.
    before = (out / "short_step.csv").read_bytes()
    assert (
        main(
            [
                "verify",
                str(SEED_SAT),
                "--scenario",
                str(scenario(tmp_path)),
                "--out",
                str(out),
                "--progress",
                "never",
            ]
        )
        == 2
    )
    assert "refusing to overwrite" in capsys.readouterr().err
    assert (out / "short_step.csv").read_bytes() == before


def test_default_output_folder_under_reports(tmp_path, monkeypatch, capsys) -> None:
    monkeypatch.chdir(tmp_path)
    s = scenario(tmp_path)
    assert main(["verify", str(SEED_SAT), "--scenario", str(s), "--progress", "never"]) == 0
    assert main(["verify", str(SEED_SAT), "--scenario", str(s), "--progress", "never"]) == 0
    dirs = sorted(p.name for p in (tmp_path / "reports" / "verify").iterdir())
    assert dirs == ["seed_sat-short_step", "seed_sat-short_step-2"]
    text = capsys.readouterr().out
    assert "settling" in text and "bus pointing" in text and "wrote" in text


def test_progress_bar(tmp_path, capsys) -> None:
    assert (
        main(
            [
                "verify",
                str(SEED_SAT),
                "--scenario",
                str(scenario(tmp_path)),
                "--out",
                str(tmp_path / "o"),
                "--progress",
                "always",
            ]
        )
        == 0
    )
    assert "100.0%" in capsys.readouterr().err


def test_failed_check_exit_1(tmp_path, capsys) -> None:
    s = scenario(tmp_path, "[checks]\nmax_settling_time_s = 1.0\n")
    assert (
        main(
            [
                "verify",
                str(SEED_SAT),
                "--scenario",
                str(s),
                "--out",
                str(tmp_path / "o"),
                "--progress",
                "never",
            ]
        )
        == 1
    )
    assert "[FAIL] settling_time" in capsys.readouterr().out


def test_simulation_failure_exit_1(tmp_path, capsys) -> None:
    s = scenario(tmp_path, "[integrator]\nrate_limit_deg_s = 5.0\n")
    s.write_text(s.read_text().replace("[initial]\n", "[initial]\nomega_deg_s = [10.0, 0, 0]\n"))
    assert (
        main(
            [
                "verify",
                str(SEED_SAT),
                "--scenario",
                str(s),
                "--out",
                str(tmp_path / "o"),
                "--progress",
                "never",
            ]
        )
        == 1
    )
    err = capsys.readouterr().err
    assert "simulation failed: t = 0.1 s: body rate exceeds the rate limit" in err
    assert "(state: omega_x = 0.1" in err


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (["--scenario", "MISSING.toml"], "scenario file not found"),
        ([], "a model file needs --scenario"),
    ],
)
def test_bad_input_exit_2(tmp_path, capsys, args, match) -> None:
    args = [a if a != "MISSING.toml" else str(tmp_path / a) for a in args]
    assert main(["verify", str(SEED_SAT), *args, "--out", str(tmp_path / "o")]) == 2
    assert match in capsys.readouterr().err


def test_bad_scenario_and_design_exit_2(tmp_path, capsys) -> None:
    s = scenario(tmp_path, "bandwith_hz = 0.1\n")  # lands in [controller]: a typo
    assert main(["verify", str(SEED_SAT), "--scenario", str(s), "--out", str(tmp_path / "o")]) == 2
    assert "did you mean 'bandwidth_hz'" in capsys.readouterr().err
    no_ctrl = tmp_path / "noctrl.toml"
    no_ctrl.write_text('schema_version = 1\nname = "x"\nduration_s = 1.0\n')
    assert (
        main(["verify", str(SEED_SAT), "--scenario", str(no_ctrl), "--out", str(tmp_path / "o")])
        == 2
    )
    assert "no [controller] table" in capsys.readouterr().err
    design = tmp_path / "design.toml"
    design.write_text('schema_version = 1\nmodel = "seed_sat.toml"\n')
    assert main(["verify", str(design), "--scenario", str(s)]) == 2
    err = capsys.readouterr().err
    assert "missing required key" in err and str(design) in err and "Traceback" not in err
