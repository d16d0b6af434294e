"""acs campaign: bad input (exit 2, file and field named), a small run, a failing run
(exit 1), one sample re-run; the linear evaluation against acs check's baseline."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from acs.cli.campaign import load_evaluator
from acs.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
DESIGN = ROOT / "designs" / "seed_pd_notch.toml"


def _write(tmp_path: Path, body: str, name: str = "c.toml") -> Path:
    p = tmp_path / name
    p.write_text(f'schema_version = 1\ndesign = "{DESIGN.as_posix()}"\n' + body)
    return p


PARAM = """
[[parameter]]
name = "{name}"
distribution = "{dist}"
{extra}
"""


def _param(name="delay_s", dist="uniform", extra="low = 0.01\nhigh = 0.05"):
    return PARAM.format(name=name, dist=dist, extra=extra)


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ("sampels = 3\n" + _param(), "unknown key 'sampels' (did you mean 'samples'?)"),
        ("samples = 0\n" + _param(), "samples must be in [1, 10000000], got 0"),
        (_param(name="bus.inertia_scal", extra="low = 0.9\nhigh = 1.1"), "unknown parameter"),
        (_param(name="appendage.wing.freq_scale", extra="low=0.9\nhigh=1.1"), "'wing'"),
        (_param(name="bus.mass_scale", extra="low = -0.1\nhigh = 1.1"), "must stay > 0"),
        (_param(dist="gaussian"), "distribution must be one of"),
        (_param(extra="low = 0.05\nhigh = 0.01"), "low must be <= high"),
        ('requirements = ["slew-torque"]\n' + _param(), "not a loop requirement"),
        ("[statistics]\nconfidence = 1.5\n" + _param(), "statistics.confidence must be in"),
        ("", "missing required key 'parameter'"),
        (
            "[worst_case]\npopulation = 3\n" + _param(),
            "worst_case.population must be 0 (automatic) or >= 5, got 3",
        ),
        (
            "[worst_case]\nglobal_evaluations = -1\n" + _param(),
            "worst_case.global_evaluations must be in [0, 10000000], got -1",
        ),
        (
            "[worst_case]\nglobal_evaluations = 10\npopulation = 20\n" + _param(),
            "worst_case.population must be <= worst_case.global_evaluations (10), got 20",
        ),
        (
            "[worst_case]\nglobal_evals = 10\n" + _param(),
            "unknown key 'worst_case.global_evals' (did you mean 'global_evaluations'?)",
        ),
    ],
)
def test_bad_input_exit_2_names_file_and_field(tmp_path, capsys, body, message):
    load_evaluator.cache_clear()
    p = _write(tmp_path, body)
    assert main(["campaign", str(p), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert str(p) in err and message in err, err
    assert not (tmp_path / "out").exists()


def test_missing_files(tmp_path, capsys):
    assert main(["campaign", str(tmp_path / "none.toml")]) == 2
    assert "campaign file not found" in capsys.readouterr().err
    p = tmp_path / "c.toml"
    p.write_text('schema_version = 1\ndesign = "nope.toml"\n' + _param())
    assert main(["campaign", str(p)]) == 2
    assert "design: file not found" in capsys.readouterr().err


def test_nominal_sample_reproduces_the_baseline():
    # Oracle: acs check's baseline (designs/seed_pd_notch.baseline.json, written from the
    # design plant design() built); the campaign rebuilds the plant from the model at the
    # nominal values. Same linearisation, so 1e-9 relative (rounding, BLAS order).
    _, ev = load_evaluator(str(ROOT / "designs" / "campaigns" / "seed_pd_notch.toml"))
    v = ev.evaluate({})
    base = json.loads((ROOT / "designs" / "seed_pd_notch.baseline.json").read_text())["values"]

    def worst(q):
        return min(float(base[f"input.T_{a}.{q}"]) for a in "xyz")

    gm = min(
        min(
            float(base[f"input.T_{a}.gain_margin_db"]),
            float(base[f"input.T_{a}.gain_reduction_margin_db"]),
        )
        for a in "xyz"
    )
    assert v["rigid-gm"] == pytest.approx(gm, rel=1e-9)
    assert v["rigid-pm"] == pytest.approx(worst("phase_margin_deg"), rel=1e-9)
    assert v["modulus"] == pytest.approx(worst("modulus_margin"), rel=1e-9)
    # a torque factor s on T_y alone scales the broken loop T_y by s: its gain margin falls
    # by exactly 20 log10 s (T_y binds at nominal and binds harder); 1e-8 relative: the
    # margin is refined by root finding on each loop to ~1e-12
    s = 1.2
    moved = ev.evaluate({"actuator.torque_scale.y": s})
    assert moved["rigid-gm"] == pytest.approx(v["rigid-gm"] - 20 * math.log10(s), rel=1e-8)


@pytest.mark.slow
def test_small_run_then_failing_run_then_one_sample(tmp_path, capsys):
    load_evaluator.cache_clear()
    body = 'samples = 3\nseed = 1\nrequirements = ["rigid-gm"]\n' + _param()
    body += "[statistics]\nmax_failure_probability = 0.9\n"
    p = _write(tmp_path, body)
    out = tmp_path / "out"
    assert main(["campaign", str(p), "--out", str(out), "--no-progress"]) == 0
    table = (out / "table.csv").read_text().splitlines()
    assert len(table) == 4 and table[0].startswith("sample,delay_s,rigid-gm,rigid-gm.passed")
    s = json.loads((out / "summary.json").read_text())
    assert s["samples"] == 3 and s["requirements"][0]["failures"] == 0
    # the claim rule in the summary: 99.73 % at 95 % needs ceil(1108.03) = 1109 samples
    assert s["claim"]["samples_needed_zero_failures"] == math.ceil(
        math.log(0.05) / math.log(0.9973)
    )
    # running again into the same folder without --resume: refused, nothing overwritten
    before = (out / "samples.jsonl").read_bytes()
    assert main(["campaign", str(p), "--out", str(out)]) == 2
    assert (out / "samples.jsonl").read_bytes() == before
    # --resume with nothing left: the same table
    assert main(["campaign", str(p), "--out", str(out), "--resume", "--no-progress"]) == 0
    assert (out / "table.csv").read_text().splitlines()[1:] == table[1:]
    # a torque factor of 5 (-14 dB) fails rigid-gm on every sample: exit 1
    load_evaluator.cache_clear()
    bad = _write(
        tmp_path,
        body.replace("0.9", "0.01") + _param("actuator.torque_scale", "choice", "values = [5.0]"),
        "bad.toml",
    )
    capsys.readouterr()
    assert main(["campaign", str(bad), "--out", str(tmp_path / "bad"), "--samples", "2"]) == 1
    assert "[FAIL] rigid-gm" in capsys.readouterr().out
    # one sample, full output
    assert main(["campaign", str(bad), "--out", str(tmp_path / "bad"), "--sample", "1"]) == 1
    text = capsys.readouterr().out
    assert (
        "sample 1" in text and "actuator.torque_scale = 5.0" in text and "[FAIL] rigid-gm" in text
    )
    assert main(["campaign", str(bad), "--sample", "7"]) == 2


def test_one_sample_full_output_and_exit_1(tmp_path, capsys):
    # a torque factor of 5 lowers every loop gain margin by 20 log10 5 = 14 dB: the 17.98 dB
    # nominal rigid-body margin falls below 6 dB, so the sample fails rigid-gm (exit 1)
    load_evaluator.cache_clear()
    body = 'samples = 2\nrequirements = ["rigid-gm"]\n'
    p = _write(tmp_path, body + _param("actuator.torque_scale", "choice", "values = [5.0]"))
    assert main(["campaign", str(p), "--sample", "1"]) == 1
    text = capsys.readouterr().out
    assert "sample 1" in text and "actuator.torque_scale = 5.0" in text
    assert "[FAIL] rigid-gm" in text
    assert main(["campaign", str(p), "--sample", "7"]) == 2
    assert "--sample must be in [0, 1], got 7" in capsys.readouterr().err


@pytest.mark.slow
def test_worst_case_search_is_the_same_in_process_and_on_two_workers(tmp_path, capsys):
    # the whole search (shared corners, the global phase's generations on the engine, the
    # local polish here) on a small box: the same worst point, bit for bit, in-process and
    # on a real 2-worker LocalCluster; the point re-evaluates to its value on its own
    load_evaluator.cache_clear()
    body = 'samples = 6\nseed = 4\nrequirements = ["rigid-gm"]\n'
    body += _param() + _param("hinges.angle_deg", extra="low = -180.0\nhigh = 180.0")
    body += _param("appendages.freq_scale", extra="low = 0.8\nhigh = 1.2")
    body += "[worst_case]\nglobal_evaluations = 30\npopulation = 10\nmax_evaluations = 8\n"
    p = _write(tmp_path, body)
    found = []
    for extra in ([], ["--workers", "2"]):
        out = tmp_path / f"out{len(extra)}"
        assert main(["campaign", str(p), "--out", str(out), "--no-progress", *extra]) in (0, 1)
        found.append(json.loads((out / "worst_case.json").read_text())["worst"])
    assert json.dumps(found[0]) == json.dumps(found[1])
    (w,) = found[0]
    # 4 corners (the hinge angle periodic: 2 x 1 x 2), 30 in the global phase
    assert w["global_evaluations"] == 30 and w["evaluations"] > 34
    _, ev = load_evaluator(str(p.resolve()))
    assert ev.evaluate(w["parameters"])["rigid-gm"] == w["value"]
