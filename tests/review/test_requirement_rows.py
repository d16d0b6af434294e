"""A requirement row's value, worst item and verdict come from one binding item.

Regression of issue 10: a ``flexible_attenuation_db`` row showed the smallest attenuation of
the gain-stabilised modes (7.55 dB >= 6, fine) with verdict FAIL, because another mode was
phase-stabilised at PM 23.9 deg < 30 deg; the reason was only in margins.json. The items are
built directly (no loop analysis), so the expected rows are known exactly.
"""

from __future__ import annotations

import dataclasses
import math

import pytest

from acs.analysis.flexible import ModeCase, ModeStabilisation, Stabilisation
from acs.analysis.freqresp import PlantMode
from acs.analysis.loop import LoopPoint
from acs.design.spec import Quantity, Requirement
from acs.review.requirements import ItemValue, _flexible_items, _result


def _mode(  # noqa: ANN202
    name: str, hz: float, kind: Stabilisation, att: float, pm: float | None, peak_pm: float = 10.0
):
    case = ModeCase(
        freq_scale=0.8,
        zeta=0.005,
        channel="T_x",
        peak_omega=2 * math.pi * hz,
        peak_db=-att,
        phase_deg=-180.0 + peak_pm,
        phase_margin_deg=pm,
    )
    return ModeStabilisation(
        mode=PlantMode(index=0, name=name, omega=2 * math.pi * hz, zeta=0.005),
        at=LoopPoint.INPUT,
        nominal=case,
        kind=kind,
        worst_peak_db=-att,
        attenuation_db=att,
        worst_phase_margin_deg=pm,
        worst_case=case,
        freq_uncertainty=0.2,
        zeta_range=(0.0025, 0.005),
        peak_phase_margin_deg=peak_pm,
    )


def _flex(rule: str = "gain_or_phase", pm: float = 30.0) -> Requirement:
    params: dict[str, float | str] = {"stabilisation": rule, "frequency_dispersion": 0.2}
    if rule == "gain_or_phase":
        params["phase_margin_deg"] = pm
    return Requirement(
        id="flex",
        quantity=Quantity.FLEXIBLE_ATTENUATION_DB,
        limit=6.0,
        loops=("T_x", "T_y", "T_z"),
        params=params,
    )


GAIN = _mode("antenna_q1", 1.2, Stabilisation.GAIN, 7.55, None)
GAIN_LOW = _mode("panel_q3", 2.5, Stabilisation.GAIN, 4.0, None)
PHASE = _mode("panel_q1", 0.5, Stabilisation.PHASE, -12.0, 23.9)
PHASE_OK = _mode("hinge_q1", 0.2, Stabilisation.PHASE, -20.0, 41.0)
INSIDE = _mode("hinge_q2", 0.05, Stabilisation.PHASE, -40.0, None)


def _eval(r: Requirement, modes):  # noqa: ANN001, ANN202
    return _result(r, _flexible_items(r, modes), context="loop")


def test_failing_phase_stabilised_mode_binds_value_worst_and_verdict() -> None:
    res = _eval(_flex(), [GAIN, PHASE, PHASE_OK])
    # before the fix: value 7.55 (antenna_q1's attenuation), worst panel_q1, FAIL
    assert not res.passed
    assert res.worst == "panel_q1 0.5 Hz"
    assert res.value == pytest.approx(23.9, abs=0)  # the binding item's own number, unrounded
    assert res.unit == "deg"
    assert res.binding_limit == 30.0
    assert res.why == "phase-stabilised, PM 23.9 deg < 30"
    assert "23.9 deg" in res.message and "panel_q1" in res.message
    assert "7.55" not in res.message


def test_passing_row_is_the_smallest_attenuation_in_db() -> None:
    res = _eval(_flex(), [GAIN, PHASE_OK, INSIDE])
    assert res.passed and res.worst == "antenna_q1 1.2 Hz"
    assert res.value == 7.55 and res.unit == "dB" and res.binding_limit is None


def test_every_mode_phase_stabilised_shows_the_smallest_pm() -> None:
    res = _eval(_flex(), [PHASE_OK, INSIDE])
    assert res.passed and res.worst == "hinge_q1 0.2 Hz"
    assert res.value == 41.0 and res.unit == "deg" and res.binding_limit == 30.0
    assert res.why == "phase-stabilised, PM 41 deg >= 30"


def test_the_larger_relative_shortfall_binds() -> None:
    """Of several failing items the largest shortfall relative to the item's own limit binds.
    "gain_or_phase": a mode short of the attenuation (4 dB < 6) must be phase-stabilised at
    its peak; 10 deg from -180 against 30 (2/3 short) binds before PM 23.9 vs 30 (0.2
    short), 29 deg (1/30 short) does not. "gain": 4 dB vs 6 (1/3 short) binds alone, the
    not-gain-stabilised mode's -12 dB (3 times short) before it."""
    res = _eval(_flex(), [GAIN, GAIN_LOW, PHASE])
    assert not res.passed and res.worst == "panel_q3 2.5 Hz"
    assert res.value == 10.0 and res.unit == "deg" and res.binding_limit == 30.0
    assert (
        res.why == "attenuation 4 dB < 6: phase-stabilised at its peak, phase 10 deg from -180 < 30"
    )
    near = _mode("panel_q3", 2.5, Stabilisation.GAIN, 4.0, None, peak_pm=29.0)
    res = _eval(_flex(), [GAIN, near, PHASE])
    assert res.worst == "panel_q1 0.5 Hz" and res.value == 23.9  # 1/30 short vs 6.1/30
    res = _eval(_flex(rule="gain"), [GAIN, GAIN_LOW])
    assert res.worst == "panel_q3 2.5 Hz" and res.value == 4.0 and res.unit == "dB"
    assert res.why == "gain-stabilised, attenuation 4 dB < 6"
    res = _eval(_flex(rule="gain"), [GAIN, GAIN_LOW, PHASE])
    assert res.worst == "panel_q1 0.5 Hz" and res.value == -12.0 and res.unit == "dB"


def test_rule_gain_names_the_not_gain_stabilised_mode() -> None:
    res = _eval(_flex(rule="gain"), [GAIN, PHASE_OK])
    assert not res.passed and res.worst == "hinge_q1 0.2 Hz"
    assert res.value == -20.0 and res.unit == "dB"
    assert res.why.startswith("not gain-stabilised: peak +20 dB")


def test_only_modes_inside_the_bandwidth_have_no_number() -> None:
    res = _eval(_flex(), [INSIDE])
    assert res.passed and res.value is None and res.worst == "hinge_q2 0.05 Hz"
    assert "inside the bandwidth" in res.why


def test_generic_items_failing_row_says_why() -> None:
    r = Requirement(id="pm", quantity=Quantity.PHASE_MARGIN_DEG, limit=30.0, loops=("T_x", "T_y"))
    items = [
        ItemValue(item="T_x", value=45.0, passed=True),
        ItemValue(item="T_y", value=25.0, passed=False),
    ]
    res = _result(r, items, context="loop")
    assert not res.passed and res.worst == "T_y" and res.value == 25.0 and res.unit == "deg"
    assert res.why == "25 deg < 30"
    ok = _result(r, items[:1], context="loop")
    assert ok.passed and ok.why == ""


def test_an_unevaluated_item_binds_a_failing_row() -> None:
    r = Requirement(id="pm", quantity=Quantity.PHASE_MARGIN_DEG, limit=30.0, loops=("T_x",))
    items = [
        ItemValue(item="T_x", value=25.0, passed=False),
        ItemValue(item="90 deg", value=None, passed=False, note="unstable"),
    ]
    res = _result(r, items, context="loop over the hinge angle")
    assert not res.passed and res.worst == "90 deg" and res.value is None
    assert res.why == "unstable" and "unstable" in res.message


def test_report_row_shows_the_binding_item_and_why() -> None:
    """The table printed by acs report (terminal), the HTML and the PDF share these rows."""
    from types import SimpleNamespace

    from acs.report.tables import REQ_HEAD, requirement_rows

    res = _eval(_flex(), [GAIN, PHASE, PHASE_OK])
    ok = _eval(_flex(), [GAIN, PHASE_OK])
    rows = requirement_rows(SimpleNamespace(requirements=[res, ok], checks=[]))  # type: ignore[arg-type]
    row = dict(zip(REQ_HEAD, rows[0], strict=True))
    assert row["value"] == "23.9 deg" and row["worst"] == "panel_q1 0.5 Hz"
    assert row["verdict"] == "FAIL" and row["why"] == "phase-stabilised, PM 23.9 deg < 30"
    assert row["required"] == "≥ 6 dB (this item ≥ 30 deg)"
    row = dict(zip(REQ_HEAD, rows[1], strict=True))
    assert row["value"] == "7.55 dB" and row["verdict"] == "PASS" and row["why"] == ""


def test_mimo_io_requirement_reads_the_io_disk_margin() -> None:
    """loops = ["mimo_io"]: disk-based GM and PM of the input-output disk margin, whose
    value tests/analysis/test_io_disk.py checks against closed forms; the disk_gain_phase
    conversion is checked against python-control in tests/analysis/test_disk.py."""
    from acs.analysis import AnalysisSettings, analyse_loop
    from acs.analysis.disk import disk_gain_phase
    from acs.errors import AcsInputError
    from tests.analysis.test_io_disk import _decoupled_loop

    a = analyse_loop(_decoupled_loop(), settings=AnalysisSettings(flexible=None))
    assert a.io_disk is not None
    gmin, gmax, pm = disk_gain_phase(a.io_disk.alpha)
    gm_db = min(-20 * math.log10(gmin), 20 * math.log10(gmax))

    def io(q: Quantity, limit: float, **params) -> Requirement:  # noqa: ANN003
        return Requirement(id="io", quantity=q, limit=limit, loops=("mimo_io",), params=params)

    from acs.review.requirements import evaluate_loop_requirement

    for q, want in (
        (Quantity.DISK_MARGIN_DB, gm_db),
        (Quantity.GAIN_MARGIN_DB, gm_db),
        (Quantity.PHASE_MARGIN_DEG, pm),
    ):
        res = evaluate_loop_requirement(io(q, 1.0), a)
        assert res.passed and res.worst == "mimo_io"
        assert res.value == pytest.approx(want, rel=1e-12)  # same alpha, same formula
        bad = evaluate_loop_requirement(io(q, want + 1.0), a)
        assert not bad.passed and "<" in bad.why and "mimo_io" in bad.message
    with pytest.raises(AcsInputError, match="no input-output form"):
        evaluate_loop_requirement(io(Quantity.DELAY_MARGIN_S, 0.1), a)
    # hinge-sweep points are analysed at the plant input only: no io margin there
    swept = dataclasses.replace(a, io_disk=None, output=None)
    with pytest.raises(AcsInputError, match="both the plant input and output"):
        evaluate_loop_requirement(io(Quantity.PHASE_MARGIN_DEG, 1.0), a, over=[("90", swept)])


def test_margin_table_and_terminal_line_show_the_io_margin() -> None:
    from types import SimpleNamespace

    from acs.analysis import AnalysisSettings, analyse_loop
    from acs.report.tables import MARGIN_HEAD, disk_summary_line, fmt, margin_rows
    from tests.analysis.test_io_disk import _decoupled_loop

    a = analyse_loop(_decoupled_loop(), settings=AnalysisSettings(flexible=None))
    review = SimpleNamespace(analysis=a)
    rows = [dict(zip(MARGIN_HEAD, r, strict=True)) for r in margin_rows(review)]  # type: ignore[arg-type]
    io = [r for r in rows if r["point"] == "input+output"]
    assert len(io) == 1 and io[0]["disk α"] == fmt(a.io_disk.alpha)  # decoupled: no gap shown
    line = disk_summary_line(review)  # type: ignore[arg-type]
    assert line.startswith("multiloop disk margins: input α ")
    assert f"input+output α {fmt(a.io_disk.alpha, 3)}" in line
