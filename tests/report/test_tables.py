"""Readable report cells (issue 13): no "|T| peak 7.7e-15 dB @ 6.4e-10 Hz", no negative
attenuation for a phase-stabilised mode, the multiloop modulus explained."""

from __future__ import annotations

import math
from types import SimpleNamespace

from acs.report.tables import MARGIN_NOTE, flexible_tables, peak_db_text


def test_low_frequency_unit_peak_is_said_so() -> None:
    # |T| -> 1 as omega -> 0 for a loop with integrators: 7.7e-15 dB is no peak
    text = peak_db_text(10 ** (7.7e-15 / 20), 6.4e-10 * 2 * math.pi)
    assert text.startswith("0 (no resonant peak")
    # a real peak: 20 log10(1.5) = 3.522 dB at 1 Hz
    assert peak_db_text(1.5, 2 * math.pi) == "3.522 @ 1"


def _mode(kind: str, att: float, peak: float):  # noqa: ANN202
    mode = SimpleNamespace(name="panel_q1", freq_hz=1.5, physical=True, aliased=False,
                           folded_hz=1.5, zeta=0.005)  # fmt: skip
    wc = SimpleNamespace(freq_scale=1.1, natural_omega=2 * math.pi * 1.65, zeta=0.0025,
                         channel="T_x")  # fmt: skip
    return SimpleNamespace(mode=mode, worst_case=wc, kind=SimpleNamespace(value=kind),
                           attenuation_db=att, worst_peak_db=peak,
                           worst_phase_margin_deg=42.0 if kind == "phase" else None)  # fmt: skip


def test_phase_stabilised_mode_has_no_negative_attenuation() -> None:
    review = SimpleNamespace(
        flexible={0.2: (_mode("gain", 8.0, -8.0), _mode("phase", -12.0, 12.0))}
    )
    (t,) = flexible_tables(review)  # type: ignore[arg-type]
    col = t.head.index("attenuation dB")
    gain, phase = (r[col] for r in t.rows)
    assert gain == "8"
    assert not phase.startswith("-") and "+12 dB" in phase
    assert "phase-stabilised mode has no attenuation" in t.note


def test_multiloop_modulus_is_explained() -> None:
    assert "1/σmax(S)" in MARGIN_NOTE
