"""Where flight metrics are printed — ``acs verify``'s text summary and the report's
flight-metrics table — settling (from the manoeuvre start), tracking settling, overshoot,
rise and peak time are shown with their units and the values of the run's metrics."""

from __future__ import annotations

import contextlib
import io
import json
import re
from pathlib import Path
from types import SimpleNamespace

import pytest

from acs.cli.main import main
from acs.report.html import html_table
from acs.report.tables import flights_table, fmt
from tests.verify.conftest import SEED_SAT
from tests.verify.test_cli import scenario

METRICS = ("settling_time", "tracking_settling_time", "overshoot", "rise_time", "peak_time")


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[str, dict]:
    """The text summary of one ``acs verify`` run (a 0.1 deg hold error, 40 s) and its JSON
    summary file."""
    tmp = tmp_path_factory.mktemp("verify")
    s = scenario(tmp, "[metrics]\nsettle_band_deg = 0.002\n")
    s.write_text(s.read_text().replace("duration_s = 8.0", "duration_s = 40.0"))
    out = tmp / "out"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["verify", str(SEED_SAT), "--scenario", str(s), "--out", str(out),
                     "--progress", "never"])  # fmt: skip
    assert code == 0
    summary = json.loads(next(out.glob("*.json")).read_text())
    return buf.getvalue(), summary["metrics"]


def test_verify_text_shows_settling_tracking_and_step_quantities(run) -> None:  # noqa: ANN001
    text, m = run
    assert all(m[k] is not None for k in METRICS), m
    line = next(x for x in text.splitlines() if x.strip().startswith("settling "))
    assert f"settling {m['settling_time']:.4g} s from the manoeuvre start (0 s)" in line
    assert f"tracking settling {m['tracking_settling_time']:.4g} s from the reference end" in line
    assert "band 0.002 deg" in line
    step = next(x for x in text.splitlines() if x.strip().startswith("step ("))
    assert f"overshoot {100 * m['overshoot']:.3g} %" in step
    assert f"rise (10-90 %) {m['rise_time']:.4g} s" in step
    assert f"peak time {m['peak_time']:.4g} s" in step
    assert "step (0.1 deg)" in step


def test_report_flight_table_shows_them_with_units(run) -> None:  # noqa: ANN001
    _, m = run
    metrics = SimpleNamespace(
        **{k: m[k] for k in METRICS},
        settle_band=m["settle_band"],
        bus=SimpleNamespace(ape=0.0, rpe=0.0),
        torque_peak=(0.0, 0.0, 0.0),
        wheel_momentum_peak=None,
        torque_saturation_time=0.0,
        momentum_saturation_time=0.0,
    )
    review = SimpleNamespace(
        flights=[
            SimpleNamespace(scenario="ok", result=SimpleNamespace(metrics=metrics), failure=""),
            SimpleNamespace(scenario="bad", result=None, failure="boom"),
        ]
    )
    html = html_table(flights_table(review))  # type: ignore[arg-type]
    head = re.findall(r"<th[^>]*>(.*?)</th>", html)
    for h in ("settling s (from start)", "tracking settling s (from end)", "overshoot %",
              "rise 10-90 % s", "peak time s"):  # fmt: skip
        assert h in head, head
    cells = re.findall(r"<td[^>]*>(.*?)</td>", html)
    row = cells[: len(head)]
    assert row[1:6] == [
        fmt(m["settling_time"]),
        fmt(m["tracking_settling_time"]),
        fmt(100 * m["overshoot"]),
        fmt(m["rise_time"]),
        fmt(m["peak_time"]),
    ]
    assert len(cells) == 2 * len(head)  # the failed flight's row is as wide


def test_not_settled_is_said(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A band the 8 s run cannot reach: both settling times read 'not settled'."""
    s = scenario(tmp_path, "[metrics]\nsettle_band_deg = 1e-7\n")
    code = main(["verify", str(SEED_SAT), "--scenario", str(s), "--out",
                 str(tmp_path / "o"), "--progress", "never"])  # fmt: skip
    assert code == 0
    line = next(x for x in capsys.readouterr().out.splitlines() if "settling" in x)
    assert line.count("not settled") == 2
