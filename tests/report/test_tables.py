"""Readable report cells (issue 13): no "|T| peak 7.7e-15 dB @ 6.4e-10 Hz", no negative
attenuation for a phase-stabilised mode, the multiloop modulus explained."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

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


def test_alias_through_dc_is_labelled_in_band_with_the_modes_own_share() -> None:
    """The 19.3 Hz mode of a 10 Hz loop, swept through 20 Hz by its dispersion: its "peak"
    is the rigid-body loop gain at its DC alias. The cell names it so and gives the mode's
    share; both numbers against python-control's ZOH of the rigid body and of the moved mode
    alone (tests.analysis.test_flexible_in_band), to the cell's 3 significant digits."""
    import re

    import control as ct
    import numpy as np

    from acs.analysis import ModeUncertainty, flexible_modes
    from tests.analysis.test_flexible_in_band import DT, C, J, evaluate, loop_and_parts

    loop, K = loop_and_parts(19.3)
    (m,) = flexible_modes(loop, uncertainty=ModeUncertainty(n_freq=9, n_zeta=2))
    (t,) = flexible_tables(SimpleNamespace(flexible={0.2: (m,)}))  # type: ignore[arg-type]
    (row,) = t.rows
    kind, cell = row[t.head.index("stabilised")], row[t.head.index("attenuation dB")]
    assert kind == "in band" and "loop without the mode" in cell and "> 0" not in cell
    assert "rigid-body 1/s²" in t.note and "In band" in t.note
    loop_db, hz, own_db = (float(x) for x in re.findall(r"[-+]?\d+\.?\d*(?:e[-+]?\d+)?", cell))
    pk = m.peak_case
    s = ct.tf("s")
    w = pk.peak_omega
    rigid = 20 * np.log10(abs(evaluate(K * ct.c2d(1 / (J * s**2), DT, "zoh"), w)))
    wn, zn = pk.natural_omega, pk.zeta
    own = 20 * np.log10(
        abs(evaluate(K * ct.c2d(C / (s**2 + 2 * zn * wn * s + wn**2), DT, "zoh"), w))
    )
    # 3 significant digits printed: half a unit of the last digit
    assert loop_db == pytest.approx(rigid, abs=0.5 * 10 ** (np.floor(np.log10(abs(rigid))) - 2))
    assert own_db == pytest.approx(own, abs=0.5 * 10 ** (np.floor(np.log10(abs(own))) - 2))
    assert hz == pytest.approx(w / (2 * math.pi), rel=0.05)  # 2 digits printed
