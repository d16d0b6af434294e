"""Modal truncation rules and reports (docs/dynamics.md §5)."""

from __future__ import annotations

import numpy as np
import pytest

from acs.errors import AcsInputError
from acs.model.invariants import invariants
from acs.model.linearise import Reference
from acs.model.truncated_model import Truncation, linear_model, truncate
from acs.model.truncation import RuleKind, TruncationRule, select_modes
from tests.model.conftest_models import seed_sat


def _inv(name: str):
    return invariants(seed_sat().appendage(name).modes)


def test_count_rule_keeps_lowest():
    rep = select_modes("antenna", _inv("antenna"), TruncationRule(kind=RuleKind.COUNT, value=4))
    assert rep.kept == (0, 1, 2, 3)
    assert rep.dropped == tuple(range(4, 12))
    assert rep.highest_kept_hz < rep.lowest_dropped_hz


def test_frequency_rule_is_inclusive_cutoff():
    inv = _inv("panel")
    f = inv.Omega / (2 * np.pi)
    cut = float(f[3])
    rep = select_modes("panel", inv, TruncationRule(kind=RuleKind.FREQUENCY, value=cut))
    assert rep.highest_kept_hz == pytest.approx(cut)
    assert len(rep.kept) == 4


def test_mass_fraction_rule_reaches_target_with_fewest_modes():
    inv = _inv("antenna")
    rep = select_modes("antenna", inv, TruncationRule(kind=RuleKind.MASS_FRACTION, value=0.9))
    m_t, m_r = inv.effective_mass()
    active = m_t.sum(axis=1) > 1e-12
    assert np.all(rep.fraction_t[active] >= 0.9)
    # One mode fewer does not reach it in some direction.
    fewer = np.array(rep.kept[:-1])
    ft = m_t[:, fewer].sum(axis=1) / inv.mass
    fr = m_r[:, fewer].sum(axis=1) / np.diag(inv.I0)
    act_r = m_r.sum(axis=1) > 1e-12
    assert np.any(ft[active] < 0.9) or np.any(fr[act_r] < 0.9)
    # Kept + residual effective mass add up to the full sum (bookkeeping identity).
    np.testing.assert_allclose(
        rep.fraction_t * inv.mass + rep.residual_mass_t, m_t.sum(axis=1), rtol=1e-12, atol=1e-12
    )


def test_unreachable_mass_fraction_keeps_all_and_says_so():
    inv = _inv("antenna")
    rep = select_modes("antenna", inv, TruncationRule(kind=RuleKind.MASS_FRACTION, value=1.0))
    assert len(rep.kept) == inv.n_modes
    assert "not reached" in rep.note


@pytest.mark.parametrize(
    "text", ["modes=-1", "modes=2.5", "freq_hz=0", "mass=1.5", "foo=3", "modes", "mass=abc"]
)
def test_bad_rules_are_input_errors(text):
    with pytest.raises(AcsInputError):
        TruncationRule.parse(text)


def test_unknown_appendage_in_truncation():
    with pytest.raises(AcsInputError, match="no appendage 'boom'"):
        truncate(seed_sat(), Truncation(per_appendage={"boom": TruncationRule.parse("modes=2")}))


def test_truncated_linear_model_has_the_kept_states():
    lin, reports = linear_model(
        seed_sat(),
        truncation=Truncation(
            default=TruncationRule.parse("modes=3"),
            per_appendage={"panel": TruncationRule.parse("modes=2")},
        ),
    )
    names = lin.sys.state_labels
    assert [n for n in names if n.startswith("antenna_q") and not n.endswith("_dot")] == [
        "antenna_q1",
        "antenna_q2",
        "antenna_q3",
    ]
    assert lin.sys.nstates == 6 + 2 + 2 * (3 + 2)
    assert [len(r.kept) for r in reports] == [3, 2]


def test_static_correction_improves_low_frequency_pointing():
    """The quasi-static correction of dropped modes brings the boresight response of the
    truncated model closer to the full model below the first dropped mode. Measured at
    0.2 x the lowest dropped frequency: the error must shrink by at least 5x (the residual
    is the neglected inertia of the dropped modes, O((w/w_d)^2) = 4 %)."""
    import control as ct

    sc = seed_sat()
    full, _ = linear_model(sc, reference=Reference.INERTIAL)
    rule = Truncation(default=TruncationRule.parse("modes=3"))
    trunc, reps = linear_model(sc, truncation=rule)
    corr, _ = linear_model(sc, truncation=rule, static_correction=True)
    w = 0.2 * 2 * np.pi * min(r.lowest_dropped_hz for r in reps)
    out = ["antenna_boresight_x", "antenna_boresight_y", "antenna_boresight_z"]

    def resp(lin):
        sub = lin.sys[out, ["T_x", "T_y", "T_z"]]
        return np.asarray(ct.frequency_response(sub, [w]).complex)[..., 0]

    ref = resp(full)
    e_trunc = np.abs(resp(trunc) - ref).max()
    e_corr = np.abs(resp(corr) - ref).max()
    assert e_corr < e_trunc / 5
