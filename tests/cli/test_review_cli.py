"""acs check, its baselines and the pytest plugin, on a small design written here (PD +
notches on the seed satellite, loop requirements only: no flights, a few seconds each).

The degraded design raises the PD bandwidth; its margins fall beyond tolerance and acs check
names them; --update-baseline rewrites the baseline file only; the plugin gives the same
verdicts and messages; bad input exits 2.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from pathlib import Path

import pytest

from acs.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
MODEL = (ROOT / "models" / "seed_sat.toml").as_posix()

DESIGN = """schema_version = 1
name = "{name}"
model = "{model}"

[plant]
truncation = "modes=6"

[sampling]
rate_hz = 10.0
delay_s = 0.02

[controller]
family = "pd_notch"

[controller.pd]
bandwidth_hz = {bw}
zeta = 0.8

[controller.rolloff]
freq_hz = 0.45
order = 2

[controller.notch_auto]
uncertainty = 0.2
margin_db = 6.5
depth_db = 30.0

[[requirement]]
id = "rigid-gm"
quantity = "gain_margin_db"
min = 6.0

[[requirement]]
id = "rigid-pm"
quantity = "phase_margin_deg"
min = {pm_min}
{extra}"""


def write(
    tmp: Path, *, bw: float = 0.025, pm_min: float = 30.0, name: str = "small", extra: str = ""
) -> Path:
    p = tmp / f"{name}.toml"
    p.write_text(DESIGN.format(name=name, model=MODEL, bw=bw, pm_min=pm_min, extra=extra))
    return p


def digest(folder: Path) -> dict[str, str]:
    return {
        p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in folder.iterdir() if p.is_file()
    }


@pytest.fixture(scope="module")
def based(tmp_path_factory) -> Path:  # noqa: ANN001
    """A design with its baseline."""
    tmp = tmp_path_factory.mktemp("check")
    d = write(tmp)
    assert main(["check", str(d), "--update-baseline", "--progress", "never"]) == 0
    assert (tmp / "small.baseline.json").is_file()
    return d


def test_check_passes_against_its_own_baseline(based: Path, capsys) -> None:  # noqa: ANN001
    assert main(["check", str(based), "--progress", "never"]) == 0
    out = capsys.readouterr().out
    assert "[PASS] baseline" in out and "quantities within tolerance" in out
    assert "[PASS] rigid-pm: phase_margin_deg" in out


def test_degraded_design_regresses_and_is_named(based: Path, capsys, tmp_path) -> None:  # noqa: ANN001
    """Raising the bandwidth from 0.025 to 0.03 Hz costs margin (the delay and the roll-off
    are closer to crossover) while every requirement still holds: exit 1 from the baseline
    alone, the loop and quantity named, old -> new."""
    before = digest(based.parent)
    write(based.parent, bw=0.03)  # same file name: the user's degraded design
    junit = tmp_path / "junit.xml"
    rc = main(["check", str(based), "--progress", "never", "--junit", str(junit)])
    out = capsys.readouterr().out
    assert rc == 1
    assert "[FAIL] baseline" in out and "quantities regressed beyond tolerance" in out
    assert "[PASS] rigid-pm: phase_margin_deg = 49.42 deg (T_y)" in out
    assert "small: input.T_y.phase_margin_deg regressed: 52.0934 -> 49.4163" in out
    xml = junit.read_text()
    assert "<failure" in xml and "input.T_y.phase_margin_deg regressed" in xml
    # --update-baseline rewrites the baseline and nothing else
    after_edit = digest(based.parent)
    assert main(["check", str(based), "--update-baseline", "--progress", "never"]) == 0
    now = digest(based.parent)
    changed = {k for k in now if now[k] != after_edit.get(k)}
    assert changed == {"small.baseline.json"}
    assert now["small.toml"] == after_edit["small.toml"] != before["small.toml"]
    assert main(["check", str(based), "--progress", "never"]) == 0
    write(based.parent)  # restore the original for the other tests
    assert main(["check", str(based), "--update-baseline", "--progress", "never"]) == 0


def test_requirement_failure_exits_1(tmp_path, capsys) -> None:  # noqa: ANN001
    d = write(tmp_path, pm_min=60.0)
    assert main(["check", str(d), "--progress", "never"]) == 1
    out = capsys.readouterr().out
    assert "[FAIL] rigid-pm: phase_margin_deg = 52.09 deg (T_y), required >= 60" in out
    assert "[SKIP] no baseline" in out


def test_unstable_design_fails_without_margins(tmp_path, capsys) -> None:  # noqa: ANN001
    d = write(tmp_path, bw=0.3, name="wild")
    assert main(["check", str(d), "--progress", "never", "--json"]) == 1
    doc = json.loads(capsys.readouterr().out)
    items = {i["name"]: i for i in doc["items"]}
    assert not items["stable-design-plant"]["passed"]
    assert "unstable" in items["rigid-gm"]["message"] and not items["rigid-gm"]["passed"]


def test_pytest_plugin_matches_acs_check(based: Path, tmp_path) -> None:
    """One item per requirement, stability check and baseline; same verdicts as acs check."""
    bad = write(tmp_path, pm_min=60.0, name="strict")
    cmd = [sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-q", "-rA"]
    ok = subprocess.run([*cmd, str(based)], capture_output=True, text=True, cwd=tmp_path)
    assert ok.returncode == 0, ok.stdout + ok.stderr
    names = ("rigid-gm", "rigid-pm", "stable-design-plant", "stable-full-model", "baseline")
    for n in names:
        assert f"PASSED {Path('..') / based.parent.name / based.name}::{n}" in ok.stdout
    assert "5 passed" in ok.stdout
    fail = subprocess.run([*cmd, str(bad)], capture_output=True, text=True, cwd=tmp_path)
    assert fail.returncode == 1, fail.stdout + fail.stderr
    assert "rigid-pm: phase_margin_deg = 52.09 deg (T_y), required >= 60" in fail.stdout
    assert "1 failed, 3 passed, 1 skipped" in fail.stdout  # skipped: no baseline


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "no [[requirement]] tables"),
        (
            '[[requirement]]\nid = "x"\nquantity = "gain_margin_db"\nmin = 6.0\nloops = ["T_q"]\n',
            "unknown loop 'T_q'",
        ),
    ],
)
def test_bad_design_exits_2(tmp_path, capsys, text: str, message: str) -> None:  # noqa: ANN001
    d = tmp_path / "bad.toml"
    src = DESIGN.format(name="bad", model=MODEL, bw=0.025, pm_min=30.0, extra="")
    head = src.split("[[requirement]]")[0]
    d.write_text(head + text)
    assert main(["check", str(d)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_baseline_of_another_design_or_schema_exits_2(based: Path, tmp_path, capsys) -> None:  # noqa: ANN001
    doc = json.loads((based.parent / "small.baseline.json").read_text())
    other = tmp_path / "other.json"
    other.write_text(json.dumps({**doc, "design": "seed_lqg"}))
    assert main(["check", str(based), "--baseline", str(other)]) == 2
    assert "baseline of design 'seed_lqg', not 'small'" in capsys.readouterr().err
    other.write_text(json.dumps({**doc, "schema": "acs.baseline/9"}))
    assert main(["check", str(based), "--baseline", str(other)]) == 2
    assert "not a baseline this acs reads" in capsys.readouterr().err
    assert main(["check", str(based), str(based), "--baseline", str(other)]) == 2
    assert main(["check", str(based), "--baseline", str(tmp_path / "none.json")]) == 2
    assert "baseline file not found" in capsys.readouterr().err
