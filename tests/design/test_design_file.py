"""Design files: the bundled designs, the verification contract, bad input (exit 2)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from acs.cli.main import main
from acs.design.controller_design import design
from acs.design.errors import DesignError
from acs.design.spec import ControllerFamily, Quantity
from acs.design.summary import design_summary, text_lines
from acs.hardware.controller import Controller, LinearController
from acs.io.design_file import load_design
from acs.io.design_output import _jsonable
from acs.io.model_file import load_model

from .conftest import DESIGNS, MODELS

BUNDLED = sorted(DESIGNS.glob("*.toml"))


def test_one_design_per_family_for_seed_and_one_for_two_wing() -> None:
    fams = {}
    for p in BUNDLED:
        s = load_design(p)
        fams.setdefault(s.model_path.name, set()).add(s.family)
    assert fams["seed_sat.toml"] == set(ControllerFamily)
    assert fams["two_wing_sat.toml"]


@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: p.stem)
def test_bundled_design_is_stable_and_complete(path: Path) -> None:
    spec = load_design(path)
    sc = load_model(spec.model_path)
    d = design(spec, sc)
    assert d.stable, d.warnings
    q = {r.quantity for r in spec.requirements}
    assert {
        Quantity.GAIN_MARGIN_DB,
        Quantity.PHASE_MARGIN_DEG,
        Quantity.MODULUS_MARGIN,
        Quantity.FLEXIBLE_ATTENUATION_DB,
    } <= q
    for r in spec.requirements:
        if r.quantity is Quantity.FLEXIBLE_ATTENUATION_DB:
            assert r.params["frequency_dispersion"] == pytest.approx(0.2)
    for p in spec.scenario_paths:
        assert p.is_file(), p
    # the verification engine's design contract: the spec is data, the design flies
    assert spec.delay == pytest.approx(spec.sampling.delay / spec.sampling.dt)
    assert not any(hasattr(spec, a) for a in ("build_controller", "remember_design", "_cache"))
    ctrl = d.new_controller()
    assert isinstance(ctrl, Controller) and ctrl.dt == pytest.approx(spec.sampling.dt)
    assert d.new_controller() is not ctrl  # a fresh object per flight, one design
    if spec.family is not ControllerFamily.MPC:
        assert isinstance(ctrl, LinearController)
        assert list(ctrl.ss.output_labels) == ["T_x", "T_y", "T_z"]
    assert d.compensator.dt == pytest.approx(spec.sampling.dt)
    # The loop for the analysis package: the sampled plant (delay as states) in positive
    # feedback with the feedback part of the compensator has the design's closed-loop poles.
    P, K = d.loop_plant(), d.feedback_compensator
    iy = [list(P.output_labels).index(n) for n in K.input_labels]
    Ap, Bp, Cp, Dp = (np.asarray(M) for M in (P.A, P.B, P.C, P.D))
    Ak, Bk, Ck, Dk = (np.asarray(M) for M in (K.A, K.B, K.C, K.D))
    assert np.all(Dp[iy] == 0)
    Acl = np.block([[Ap + Bp @ Dk @ Cp[iy], Bp @ Ck], [Bk @ Cp[iy], Ak]])
    ev = np.linalg.eigvals(Acl)
    # same matrices up to state order: moduli agree to eigen-solver rounding
    assert np.sort(np.abs(ev)) == pytest.approx(np.sort(np.abs(d.closed_loop_poles)), abs=1e-8)
    s = json.loads(json.dumps(_jsonable(design_summary(d)), allow_nan=False))
    assert s["closed_loop"]["stable"] and len(s["requirements"]) == len(spec.requirements)
    assert any(line.startswith("  closed loop") for line in text_lines(s))


def _variant(tmp_path: Path, src: str, edits: dict[str, str]) -> Path:
    text = (DESIGNS / src).read_text()
    text = text.replace('model = "../models/', f'model = "{MODELS.as_posix()}/')
    text = text.replace(
        'scenarios = ["scenarios/', f'scenarios = ["{DESIGNS.as_posix()}/scenarios/'
    )
    text = text.replace(', "scenarios/', f', "{DESIGNS.as_posix()}/scenarios/')
    for old, new in edits.items():
        assert old in text, old
        text = text.replace(old, new, 1)
    p = tmp_path / src
    p.write_text(text)
    return p


BAD = [
    ("seed_pd_notch.toml", {'model = "': 'model = "nowhere/'}, "model: file not found"),
    ("seed_pd_notch.toml", {"zeta = 0.8": "zeta_ = 0.8"}, "did you mean 'zeta'"),
    (
        "seed_pd_notch.toml",
        {"schema_version = 1": "schema_version = 7"},
        "unsupported schema_version 7",
    ),
    ("seed_pd_notch.toml", {"delay_s = 0.02": "delay_s = 0.5"}, "at most one sample"),
    (
        "seed_pd_notch.toml",
        {'loops = ["T_x", "T_y", "T_z"]': 'loops = ["T_q"]'},
        "unknown loop 'T_q'",
    ),
    (
        "seed_pd_notch.toml",
        {'scenario = "slew_30deg"': 'scenario = "nope"'},
        "scenario 'nope' is not among",
    ),
    ("seed_pd_notch.toml", {"min = 6.0": "max = 6.0"}, "give 'min', not 'max'"),
    (
        "seed_pd_notch.toml",
        {
            "[controller.rolloff]": "[[controller.notch]]\nfreq_hz = 7.0\n"
            "depth_db = 20.0\nq = 1.0\n\n[controller.rolloff]"
        },
        "must be below the Nyquist frequency 5 Hz",
    ),
    (
        "seed_pd_notch.toml",
        {
            "[controller.rolloff]": "[[controller.notch]]\nfreq_hz = -1.0\n"
            "depth_db = 20.0\nq = 1.0\n\n[controller.rolloff]"
        },
        "freq_hz must be > 0",
    ),
    ("seed_pd_notch.toml", {"freq_hz = 0.45": "freq_hz = 6.0"}, "below the Nyquist"),
    ("seed_pd_notch.toml", {'family = "pd_notch"': 'family = "lqg"'}, "does not apply"),
    ("seed_lqg.toml", {"theta_max_deg = 0.36": "theta_max_deg = -0.36"}, "must be > 0"),
    ("seed_lqg.toml", {"torque_max_Nm = 0.2 ": "torque_max_Nm = 0.0 "}, "must be > 0"),
    (
        "seed_lqg.toml",
        {"estimate_gyro_bias = true": "estimate_gyro_bias = 1"},
        "must be true or false",
    ),
    ("seed_mpc.toml", {"horizon = 20": "horizon = 0"}, "horizon must be in \\[1, 500\\]"),
    (
        "seed_mpc.toml",
        {'formulation = "condensed"': 'formulation = "condenced"'},
        "did you mean 'condensed'",
    ),
    (
        "seed_mpc.toml",
        {"[actuators.wheels]": "[actuators.wheelz]"},
        "actuators: unknown key 'wheelz' \\(did you mean 'wheels'",
    ),
    (
        "seed_pd_notch.toml",
        {
            'quantity = "modulus_margin"\nmin = 0.5': (
                'quantity = "modulus_margin"\nmin = 0.5\nphase_margin_deg = 30.0'
            )
        },
        "phase_margin_deg applies to flexible_attenuation_db",
    ),
    (
        "seed_pd_notch.toml",
        {"[[requirement]]": "[check]\nbaselin = 'x.json'\n\n[[requirement]]"},
        "did you mean 'baseline'",
    ),
    (
        "seed_pd_notch.toml",
        {"[[requirement]]": "[check.tolerances]\nphase_margin = 2.0\n\n[[requirement]]"},
        "did you mean 'phase_margin_deg'",
    ),
    (
        "seed_pd_notch.toml",
        {"[[requirement]]": "[check.tolerances]\nphase_margin_deg = -2.0\n\n[[requirement]]"},
        "must be >= 0",
    ),
    (
        "seed_pd_notch.toml",
        {'over = "hinge_angles"': 'over = "hinge"'},
        "over must be one of 'hinge_angles', got 'hinge'",
    ),
    (
        "seed_pd_notch.toml",
        {
            'quantity = "settling_time_s"\nmax = 100.0': (
                'quantity = "settling_time_s"\nmax = 100.0\nover = "hinge_angles"'
            )
        },
        "over = 'hinge_angles' applies to gain, phase",
    ),
]


@pytest.mark.parametrize(("src", "edits", "match"), BAD, ids=[b[2][:30] for b in BAD])
def test_bad_design_files(
    tmp_path: Path, src: str, edits: dict[str, str], match: str, capsys: pytest.CaptureFixture[str]
) -> None:
    p = _variant(tmp_path, src, edits)
    with pytest.raises(DesignError, match=match):
        load_design(p)
    assert main(["design", str(p), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("acs design: error: ") and str(p) in err and len(err.splitlines()) == 1


def test_missing_design_file(tmp_path: Path) -> None:
    with pytest.raises(DesignError, match="design file not found"):
        load_design(tmp_path / "nope.toml")


def test_cli_writes_summary_and_compensator(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    assert main(["design", str(DESIGNS / "seed_pd_notch.toml"), "--out", str(out), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["family"] == "pd_notch" and s["closed_loop"]["stable"]
    notches = [f for a in s["pd"]["axes"] for f in a["filters"] if f["type"] == "notch"]
    assert notches and all("phase_at_crossover_deg" in f for f in notches)
    saved = json.loads((out / "design.json").read_text())
    assert saved["design"] == "seed_pd_notch"
    z = np.load(out / "compensator.npz")
    assert list(z["outputs"]) == ["T_x", "T_y", "T_z"] and float(z["dt"]) == pytest.approx(0.1)
    # outside reports/, existing files are kept unless --force
    assert main(["design", str(DESIGNS / "seed_pd_notch.toml"), "--out", str(out)]) == 2
    assert main(["design", str(DESIGNS / "seed_pd_notch.toml"), "--out", str(out), "--force"]) == 0
    text = capsys.readouterr().out
    assert "notch mode 5" in text and "closed loop (truncated, sampled): stable" in text
