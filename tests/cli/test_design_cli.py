"""``acs design`` checks the design's own loop requirements (issue 10), and every command
refuses, at load time, a requirement the evaluation cannot handle.

The degenerate-notch design (tests/design/degenerate_notch.py: the bundled seed PD + notch
design at 0.04 Hz bandwidth) used to exit 0 with a Q 0.039 "notch" and a rigid PM of 6.7 deg
against its own 30 deg requirement. Now the notch is bounded, the 0.835 Hz mode is left at
2 dB of attenuation against the 6 dB flexible requirement, and ``acs design`` exits 1 naming
it; with the bounds opened through the file (the old behaviour) it exits 1 naming rigid-pm.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from acs.cli.main import main
from tests.design.degenerate_notch import ROOT, write_degenerate

OPEN_BOUNDS = "min_q = 0.001\nmax_phase_cost_deg = 89.0\n"


def _open_bounds(path: Path) -> Path:
    """The same design with the notch bounds opened (the pre-issue-10 placement)."""
    text = path.read_text(encoding="utf-8")
    text = text.replace("[controller.notch_auto]\n", "[controller.notch_auto]\n" + OPEN_BOUNDS)
    out = path.with_name("open_bounds.toml")
    out.write_text(text, encoding="utf-8")
    return out


def test_degenerate_notch_design_fails_acs_design(tmp_path, capsys) -> None:  # noqa: ANN001
    path = write_degenerate(tmp_path)
    assert main(["design", str(path), "--out", str(tmp_path / "out")]) == 1
    out = capsys.readouterr().out
    line = next(x for x in out.splitlines() if "design check: FAIL" in x)
    # the failing requirement named with its value and its limit
    # the binding mode: short of 6 dB (dB), or, under gain_or_phase, below 0 dB but short of
    # it and judged on its peak phase margin against its own 30 deg
    assert re.search(
        r"flex-gain \(flexible_attenuation_db = [0-9.]+ "
        r"(dB .*required >= 6 dB|deg .*required >= 30 deg: .*phase-stabilised at its peak)",
        line,
    ), line
    assert "rigid-pm" not in line  # the bounded notch keeps the rigid margins
    assert "[FAIL] flex-gain" in out
    assert "warning: notch placement: mode 5 (0.835 Hz) on axis y" in out
    assert "3 scenario requirements: run acs verify/acs report" in out
    assert "over the hinge angle: the design point and 8 angles" in out
    # design.json carries the requirement results
    doc = json.loads((tmp_path / "out" / "design.json").read_text(encoding="utf-8"))
    check = doc["check"]
    assert not check["passed"] and [f["id"] for f in check["failed"]] == ["flex-gain"]
    ids = [r["id"] for r in check["requirements"]]
    assert ids == ["rigid-gm", "rigid-pm", "modulus", "flex-gain"]  # loop requirements only
    assert check["scenario_requirements_not_flown"] == ["slew-settling", "slew-torque", "hold-ape"]
    assert check["over_hinge_angles"]["angles_deg"] == pytest.approx(
        [-180, -135, -90, -45, 0, 45, 90, 135], abs=1e-9
    )
    flex = next(r for r in check["requirements"] if r["id"] == "flex-gain")
    assert not flex["passed"] and flex["limit"] == 6.0
    own = flex["binding_limit"] if flex["binding_limit"] is not None else flex["limit"]
    assert flex["value"] < own


def test_unbounded_degenerate_notch_fails_on_rigid_pm(tmp_path, capsys) -> None:  # noqa: ANN001
    path = _open_bounds(write_degenerate(tmp_path))
    assert main(["design", str(path), "--out", str(tmp_path / "out"), "--json"]) == 1
    doc = json.loads(capsys.readouterr().out)
    failed = {f["id"]: f for f in doc["check"]["failed"]}
    assert "rigid-pm" in failed
    pm = failed["rigid-pm"]
    # the figure: about 7 deg left on z against 30 (the 47 deg notch); 2 deg slack
    # for the hinge sweep's worst angle
    assert pm["limit"] == 30.0 and pm["value"] < 9.0
    assert "rigid-pm (phase_margin_deg = " in pm["text"] and "required >= 30 deg" in pm["text"]


def test_no_check_skips_the_requirements(tmp_path, capsys) -> None:  # noqa: ANN001
    path = write_degenerate(tmp_path)
    assert main(["design", str(path), "--out", str(tmp_path / "out"), "--no-check"]) == 0
    out = capsys.readouterr().out
    assert "requirements: not checked (--no-check)" in out and "design check" not in out


@pytest.mark.slow
@pytest.mark.parametrize("name", ["seed_pd_notch", "two_wing_pd_notch", "seed_lqg", "seed_mpc"])
def test_bundled_designs_pass_their_own_check(name: str, tmp_path, capsys) -> None:  # noqa: ANN001
    path = ROOT / "designs" / f"{name}.toml"
    assert main(["design", str(path), "--out", str(tmp_path / "out")]) == 0
    assert "design check: PASS" in capsys.readouterr().out


# -- one validator: every command refuses at load time, naming the file ------------------------

MIMO_DELAY = """
[[requirement]]
id = "mimo-delay"
quantity = "delay_margin_s"
min = 0.1
loops = ["mimo"]
"""


@pytest.mark.parametrize(
    "argv",
    [["design"], ["check", "--no-fly"], ["report", "--no-fly"], ["verify"]],
    ids=["design", "check", "report", "verify"],
)
def test_mimo_delay_margin_refused_by_every_command(argv, tmp_path, capsys) -> None:  # noqa: ANN001
    path = write_degenerate(tmp_path, extra=MIMO_DELAY)
    cmd = [argv[0], str(path), *argv[1:]]
    if argv[0] in ("design", "report", "verify"):
        cmd += ["--out", str(tmp_path / "out")]
    assert main(cmd) == 2
    err = capsys.readouterr().err
    assert f"{path}: requirement 'mimo-delay': loops = " in err
    assert "mimo" in err and "delay_margin_s has no 'mimo' form" in err
    assert not (tmp_path / "out").exists()  # refused before any computation


def test_mimo_delay_margin_refused_by_the_pytest_plugin(tmp_path) -> None:  # noqa: ANN001
    path = write_degenerate(tmp_path, extra=MIMO_DELAY)
    cmd = [sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-q", str(path)]
    res = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path)
    assert res.returncode == 2, res.stdout + res.stderr  # collection error
    assert "requirement 'mimo-delay': loops = " in res.stdout
    assert "degenerate_notch.toml" in res.stdout


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (
            '[[requirement]]\nid = "x"\nquantity = "gain_margin_db"\nmin = 6.0\nband_deg = 0.1\n',
            "requirement 'x': band_deg = 0.1: does not apply to gain_margin_db",
        ),
        (
            '[[requirement]]\nid = "x"\nquantity = "modulus_margin"\nmin = 0.5\n'
            'loops = ["mimo_io"]\n',
            "requirement 'x': loops = ['mimo_io']: modulus_margin has no 'mimo_io' form",
        ),
        (
            '[[requirement]]\nid = "x"\nquantity = "gain_margin_db"\nmin = 6.0\n'
            'loops = ["mimo_io"]\nover = "hinge_angles"\n',
            "requirement 'x': over = 'hinge_angles': the hinge sweep analyses the plant input",
        ),
        (
            '[[requirement]]\nid = "x"\nquantity = "flexible_attenuation_db"\nmin = 6.0\n'
            'loops = ["T_x"]\n',
            "requirement 'x': loops = ['T_x']: flexible_attenuation_db assesses every kept mode",
        ),
        (
            '[[requirement]]\nid = "x"\nquantity = "flexible_attenuation_db"\nmin = 6.0\n'
            "frequency_dispersion = 1.5\n",
            "requirement 'x': frequency_dispersion = 1.5: must be in [0, 1)",
        ),
        (
            '[[requirement]]\nid = "x"\nquantity = "pointing_error_deg"\nmax = 0.1\n'
            'scenario = "slew_30deg"\nmetric = "final"\nwindow_s = 10.0\n',
            "requirement 'x': window_s = 10.0: metric = 'final' reads the last sample",
        ),
        (
            '[[requirement]]\nid = "x"\nquantity = "torque_peak_Nm"\nmax = 0.1\n'
            'scenario = "slew_30deg"\nstabilisation = "gain"\n',
            "requirement 'x': stabilisation = 'gain': does not apply to torque_peak_Nm",
        ),
        (
            '[[requirement]]\nid = "x"\nquantity = "settling_time_s"\nmax = 60.0\n'
            'scenario = "slew_30deg"\nband_deg = 0.0\n',
            "requirement 'x': band_deg = 0.0: must be > 0",
        ),
    ],
)
def test_requirements_evaluation_cannot_handle_refused_at_load(
    extra: str,
    message: str,
    tmp_path,
    capsys,  # noqa: ANN001
) -> None:
    path = write_degenerate(tmp_path, extra=extra)
    assert main(["design", str(path), "--no-check", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert f"{path}: {message}" in err


def test_momentum_requirement_needs_wheels_when_the_design_names_actuators(
    tmp_path,
    capsys,  # noqa: ANN001
) -> None:
    extra = (
        '[[requirement]]\nid = "h"\nquantity = "momentum_peak_Nms"\nmax = 1.0\n'
        'scenario = "slew_30deg"\n'
    )
    text = write_degenerate(tmp_path, extra=extra).read_text(encoding="utf-8")
    start, end = text.index("[actuators.wheels]"), text.index("[sensors.star_tracker]")
    ideal = tmp_path / "ideal.toml"
    ideal.write_text(
        text[:start] + '[actuators]\ntorque = "ideal"\n\n' + text[end:], encoding="utf-8"
    )
    assert main(["design", str(ideal), "--no-check", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert f"{ideal}: requirement 'h': quantity = 'momentum_peak_Nms': needs reaction wheels" in err
