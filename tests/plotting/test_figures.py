"""Figure acceptance (issue 13) on the small test loops: every plot kind has a title, unit
labels and a legend, no overlapping texts, Hz by default (rad/s on request) over the stated
frequency range, the magnitude clipped; the new plots draw what their data say."""

from __future__ import annotations

import numpy as np
import pytest

from acs.analysis import AnalysisSettings, LoopPoint, analyse_loop, step_response
from acs.analysis.locus import open_loop_response, pole_map, root_locus
from acs.analysis.sweep import margin_sweep
from acs.analysis.time import step_info, unit_step
from acs.errors import AcsInputError
from acs.plotting.frequency import (
    RequirementBand,
    nyquist_figure,
    plot_bode,
    plot_disk_margins,
    plot_nichols,
    plot_nyquist,
    plot_sensitivity,
    plot_singular_values,
)
from acs.plotting.poles import plot_pole_map, plot_root_locus
from acs.plotting.time import plot_margin_sweep, plot_unit_step
from tests.analysis.loops import lightly_damped, rigid_pd
from tests.analysis.test_disk import spinning_satellite
from tests.plotting.figure_rules import check_frequency_axis, check_magnitude_axis, check_readable

HZ = 1 / (2 * np.pi)


@pytest.fixture(scope="module")
def flex():
    loop, *_ = lightly_damped()
    return loop, analyse_loop(loop, settings=AnalysisSettings(flexible=None))


@pytest.fixture(scope="module")
def mimo():
    loop = spinning_satellite(np.eye(2))
    return loop, analyse_loop(loop, settings=AnalysisSettings(flexible=None))


FREQ = [plot_bode, plot_sensitivity, plot_singular_values, plot_disk_margins]


@pytest.mark.parametrize("plot", FREQ, ids=lambda p: p.__name__)
@pytest.mark.parametrize("which", ["flex", "mimo"])
def test_frequency_plots_follow_the_rules(plot, which, request):
    _, a = request.getfixturevalue(which)
    for at in LoopPoint:
        fig = plot(a, at=at)
        check_readable(fig)
        check_frequency_axis(fig, a, a.at(at), scale=HZ)
        assert fig.axes[-1].get_xlabel() == "frequency (Hz)"
        if plot is not plot_disk_margins:
            check_magnitude_axis(fig.axes[0])
    fig = plot(a, unit="rad/s")
    check_frequency_axis(fig, a, a.input, scale=1.0)
    assert fig.axes[-1].get_xlabel() == "frequency (rad/s)"
    with pytest.raises(AcsInputError, match="'Hz' or 'rad/s'"):
        plot(a, unit="rpm")


@pytest.mark.parametrize("which", ["flex", "mimo"])
def test_nichols_and_nyquist_are_readable(which, request):
    _, a = request.getfixturevalue(which)
    check_readable(plot_nichols(a))
    fig = plot_nyquist(a)
    check_readable(fig)
    (ax,) = fig.axes
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "mirror (ω < 0)" in labels and any("modulus margin" in t for t in labels)
    # the mirror and the modulus circles are drawn in different styles
    mirror = next(ln for ln in ax.lines if ln.get_label() == "mirror (ω < 0)")
    circle = next(p for p in ax.patches if "modulus margin" in p.get_label())
    assert mirror.get_linestyle() != circle.get_linestyle()


def test_bode_marks_margins_as_matlab_and_shades_requirements(flex):
    _, a = flex
    ch = a.input.channels[0]
    band = RequirementBand(omega_lo=25.0, omega_hi=35.0, level_db=-6.0, label="gain-stab")
    fig = plot_bode(a, requirements=[band])
    am, ap = fig.axes
    legend = [t.get_text() for t in am.get_legend().get_texts()]
    assert any(f"PM {ch.classical.phase_margin_deg:.3g}°" in t for t in legend)
    assert "gain-stab" in legend
    # the PM line: a vertical segment from -180 deg to the phase at the binding crossing
    segs = [s for c in ap.collections for s in c.get_segments()]
    wc = ch.classical.phase_margin_omega * HZ
    assert any(
        np.allclose(s[:, 0], wc)
        and np.isclose(abs(s[1, 1] - s[0, 1]), abs(ch.classical.phase_margin_deg))
        for s in segs
    )
    check_readable(fig)


def test_requirement_band_outside_the_clip_still_shows(flex):
    _, a = flex
    fig = plot_bode(a, requirements=[RequirementBand(omega_lo=20, omega_hi=40, level_db=-70.0)])
    assert fig.axes[0].get_ylim()[0] <= -70.0


def test_labels_are_thinned_not_overlapping(flex):
    """Forty mode labels crowded into one decade: declutter hides what does not fit."""
    from dataclasses import replace

    from acs.analysis.freqresp import PlantMode

    _, a = flex
    many = tuple(
        PlantMode(index=k, name=f"m{k}", omega=w, zeta=0.01)
        for k, w in enumerate(np.geomspace(3.0, 30.0, 40))
    )
    fig = plot_bode(replace(a, plant_modes=many))
    check_readable(fig)
    texts = [t for t in fig.axes[0].texts if t.get_text().startswith("m")]
    assert texts and not all(t.get_visible() for t in texts)


def test_step_info_matches_python_control():
    """Oracle: control.step_info on a second-order step (zeta 0.4), and the closed-form
    overshoot exp(-pi zeta / sqrt(1 - zeta^2))."""
    import control as ct

    zeta, wn = 0.4, 2.0
    sys = ct.tf([wn**2], [1, 2 * zeta * wn, wn**2])
    t = np.linspace(0, 20, 20001)
    _, y = ct.step_response(sys, T=t)
    ref = ct.step_info(sys, T=t)
    si = step_info(t, y)
    # the step is sampled at 1 ms: rise and settling within two samples of control's
    assert si.rise_time == pytest.approx(ref["RiseTime"], abs=2e-3)
    assert si.settling_time == pytest.approx(ref["SettlingTime"], abs=2e-3)
    closed = 100 * np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2))
    assert si.overshoot_percent == pytest.approx(closed, rel=1e-4)  # peak sampled at 1 ms
    assert si.peak_time == pytest.approx(np.pi / (wn * np.sqrt(1 - zeta**2)), abs=1e-3)
    never = step_info(t, 0.5 * y)
    assert never.rise_time is None and never.settling_time is None


def test_unit_step_plot_and_normalisation():
    lin = step_response(rigid_pd(), reference="theta_x", duration=30.0)
    err = lin.y - 1.0  # attitude error to the unit reference, starting at -1
    from acs.analysis.time import time_response

    e = time_response(lin.t, err, names=lin.names, label="linear")
    u = unit_step(e, e.y[0])
    np.testing.assert_allclose(u.signal("theta_x"), lin.signal("theta_x"), atol=1e-12)
    fig = plot_unit_step([u], title="unit step")
    check_readable(fig)
    assert "rise" in fig.axes[0].get_legend().get_texts()[1].get_text()


def test_root_locus_loses_stability_at_the_gain_margin():
    """Oracle: for a SISO loop, the controller gain at which the closed loop goes unstable
    is 10^(GM/20) of the classical margin (exp(-s tau) exact there; the poles use Pade 8)."""
    loop = rigid_pd(delay=0.3)
    a = analyse_loop(loop, settings=AnalysisSettings(flexible=None))
    gm = 10 ** (a.input.channels[0].classical.gain_margin_db / 20)
    g = np.geomspace(0.5, 20.0, 200)
    ratio = g[1] / g[0]
    rl = root_locus(loop, g)
    lo, hi = rl.stable_range
    # the last stable grid gain is within one grid step below GM (Pade 8 at the crossing:
    # < 0.1 % phase error, the 1e-3 allowance)
    assert gm / ratio / 1.001 <= hi <= gm * 1.001
    check_readable(plot_root_locus(rl))


def test_pole_map_names_modes_and_flags_unstable(flex):
    loop, _ = flex
    pm = pole_map(loop)
    np.testing.assert_allclose(np.sort_complex(pm.s), np.sort_complex(loop.closed_loop_poles()))
    assert pm.stable.all()
    check_readable(plot_pole_map(pm))
    bad = rigid_pd(kp=-1.0)
    pb = pole_map(bad)
    assert not pb.stable.all()
    fig = plot_pole_map(pb)
    check_readable(fig)
    assert any(ln.get_label() == "unstable pole" for ln in fig.axes[0].lines)


def test_unstable_loop_nyquist_from_its_open_loop_response():
    """Unstable loop (kp < 0): the analysis has no margins, the open-loop response still
    draws; det(I + L) - 1 of a SISO loop is L itself."""
    loop = rigid_pd(kp=-1.0)
    r = open_loop_response(loop)
    np.testing.assert_allclose(r.det_minus_one, r.channel_L[:, 0], rtol=1e-12, atol=1e-12)
    fig = nyquist_figure([("T_x", r.channel_L[:, 0])], title="unstable")
    check_readable(fig)


def test_margin_sweep_absolute_axes_requirement_lines():
    sw = margin_sweep(
        lambda kp: rigid_pd(kp=kp * (1 + 1e-7)), [1.0, 1.0 + 1e-9, 1.0 + 2e-9], parameters=("kp",)
    )
    q = "input.phase_margin_deg"
    fig = plot_margin_sweep(sw, quantities=(q,), requirements={q: 30.0}, xlabel="kp (N m/rad)")
    check_readable(fig)
    (ax,) = fig.axes
    fmt = ax.yaxis.get_major_formatter()
    assert fmt.get_offset() == ""  # no offset notation
    lo, hi = ax.get_ylim()
    assert lo <= 30.0 <= hi  # the requirement in view
    assert ax.get_ylabel() == "phase margin (deg)"
