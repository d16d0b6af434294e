"""The tables of a design report as data (:class:`Table`: title, head, rows, note), shared by
the HTML page (:mod:`acs.report.html`), the PDF (:mod:`acs.report.pdf`) and the terminal
summary (:func:`requirement_rows`, :func:`margin_rows`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from acs.analysis.freqresp import PlantMode
from acs.analysis.sampling import unfold_poles
from acs.design.spec import Quantity
from acs.review.requirements import UNITS
from acs.review.review import DesignReview

HZ = 1.0 / (2.0 * math.pi)


def fmt(v: float | None, digits: int = 4) -> str:
    if v is None:
        return "–"
    if isinstance(v, float) and math.isinf(v):
        return "∞" if v > 0 else "−∞"
    if isinstance(v, float) and math.isnan(v):
        return "–"
    return f"{v:.{digits}g}"


def hz_text(omega: float | None) -> str:
    return fmt(None if omega is None else omega * HZ)


def disk_gm_text(d) -> str:  # noqa: ANN001
    return fmt(min(-d.gain_margin_db[0], d.gain_margin_db[1]))


def requirement_rows(review: DesignReview) -> list[list[str]]:
    """id, quantity, where, required, value, worst, verdict, why.

    Value, worst item and verdict are the binding item's
    (:class:`acs.review.requirements.RequirementResult`); the value carries its unit (a
    phase-stabilised mode's PM is in deg under a dB requirement, with its own limit shown
    beside the requirement's); ``why`` is filled for every failing row.
    """
    rows = []
    for r in review.requirements:
        op = "≥" if r.sense == "min" else "≤"
        where = r.context.removeprefix("scenario:")
        own = UNITS[Quantity.from_key(r.quantity)]
        required = f"{op} {r.limit:g} {own}".strip()
        if r.binding_limit is not None:
            required += f" (this item {op} {r.binding_limit:g} {r.unit})".replace(" )", ")")
        value = fmt(r.value) if r.value is None else f"{fmt(r.value)} {r.unit}".strip()
        rows.append(
            [
                r.id,
                r.quantity,
                where,
                required,
                value,
                r.worst,
                "PASS" if r.passed else "FAIL",
                r.why if not r.passed or r.binding_limit is not None else "",
            ]
        )
    for c in review.checks:
        rows.append(
            [
                c.id,
                "closed_loop_stable",
                c.plant,
                "stable",
                "",
                "",
                "PASS" if c.passed else "FAIL",
                "" if c.passed else c.message,
            ]
        )
    return rows


def margin_rows(review: DesignReview) -> list[list[str]]:
    """Per loop point and channel: GM up/down, PM, delay margin, modulus, disk, |S| peak;
    per point the multiloop disk margin, and the input-output one (``input+output``)."""
    rows = []
    a = review.analysis
    for pa in (a.input, a.output):
        if pa is None:
            continue
        for c in pa.channels:
            m = c.classical
            rows.append(
                [
                    pa.at.value,
                    c.channel,
                    f"{fmt(m.gain_margin_db)} @ {hz_text(m.gain_margin_omega)}",
                    fmt(-m.gain_reduction_margin_db),
                    f"{fmt(m.phase_margin_deg)} @ {hz_text(m.phase_margin_omega)}",
                    fmt(m.delay_margin),
                    fmt(m.modulus_margin),
                    fmt(c.disk.alpha),
                    f"±{disk_gm_text(c.disk)} / ±{fmt(c.disk.phase_margin_deg)}",
                    str(len(m.gain_crossings)),
                ]
            )
        d = pa.multiloop_disk
        rows.append(
            [
                pa.at.value,
                "multiloop",
                "",
                "",
                "",
                "",
                fmt(1.0 / pa.sensitivity_peak),
                fmt(d.alpha),
                f"±{disk_gm_text(d)} / ±{fmt(d.phase_margin_deg)}",
                "",
            ]
        )
    if a.io_disk is not None:  # every plant input and output perturbed at once
        rows.append(io_margin_row(a.io_disk))
    return rows


def disk_summary(review: DesignReview) -> dict[str, tuple[float, float, float]]:
    """Multiloop disk margins of the design plant: ``point -> (alpha, disk GM dB, PM deg)``
    for ``input``, ``output`` and ``input+output`` (those computed)."""
    a = review.analysis
    disks = [(pa.at.value, pa.multiloop_disk) for pa in (a.input, a.output) if pa is not None]
    if a.io_disk is not None:
        disks.append(("input+output", a.io_disk))
    return {
        k: (d.alpha, min(-d.gain_margin_db[0], d.gain_margin_db[1]), d.phase_margin_deg)
        for k, d in disks
    }


def disk_summary_line(review: DesignReview) -> str:
    """One line for the terminal: every multiloop disk margin with its GM/PM ("" if none)."""
    parts = [
        f"{k} α {fmt(al, 3)} (±{fmt(gm, 3)} dB, ±{fmt(pm, 3)} deg)"
        for k, (al, gm, pm) in disk_summary(review).items()
    ]
    return "multiloop disk margins: " + ", ".join(parts) if parts else ""


def io_margin_row(d) -> list[str]:  # noqa: ANN001
    """The margin-table row of the input-output disk margin (``[alpha, alpha_max]`` when the
    ``mu`` bound may be conservative)."""
    alpha = fmt(d.alpha)
    if d.alpha_max is not None and d.alpha_max > d.alpha * (1.0 + 1e-6):
        alpha += f" (≤ {fmt(d.alpha_max)})"
    gm_pm = f"±{disk_gm_text(d)} / ±{fmt(d.phase_margin_deg)}"
    return ["input+output", "multiloop", "", "", "", "", "", alpha, gm_pm, ""]


MARGIN_HEAD = [
    "point",
    "loop",
    "GM dB @ Hz",
    "GM↓ dB",
    "PM deg @ Hz",
    "delay margin s",
    "modulus",
    "disk α",
    "disk GM dB / PM deg",
    "0 dB crossings",
]


MARGIN_NOTE = (
    "Loop-at-a-time (the other loops closed), sampled and delayed as designed; crossings "
    "refined by root finding. GM↓: tolerated gain reduction. Multiloop: simultaneous "
    "independent disk perturbations of every channel at that point; its modulus is "
    "1/σmax(S), the smallest distance of the MIMO return difference I + L from singular "
    "(every loop's modulus margin at once); input+output: every plant input and output "
    "perturbed at once."
)


REQ_HEAD = ["id", "quantity", "loops / scenario", "required", "value", "worst", "verdict", "why"]


@dataclass(frozen=True, kw_only=True)
class Table:
    """One table of the report, shared by the HTML page and the PDF.

    Attributes
    ----------
    title : caption (the PDF's page heading, the HTML table's caption).
    head : column names.  rows : cells.  note : a paragraph that explains the table.
    left : how many leading columns are left-aligned.
    section : the report section it belongs to (the HTML page's heading over it).
    """

    title: str
    head: Sequence[str]
    rows: Sequence[Sequence[str]]
    note: str = ""
    left: int = 1
    section: str = ""


def crossings_table(review: DesignReview) -> Table:
    a = review.analysis
    head = ["loop", "Hz", "PM deg / GM", "delay s", "kind"]
    if a.input is None:
        return Table(title="Every crossing at the plant input", head=head, rows=[])
    rows = []
    for c in a.input.channels:
        for g in c.classical.gain_crossings:
            rows.append(
                [
                    c.channel,
                    fmt(g.omega * HZ),
                    fmt(g.phase_margin_deg),
                    fmt(g.delay_margin),
                    "rising" if g.rising else "falling",
                ]
            )
        for p in c.classical.phase_crossings:
            rows.append(
                [c.channel, fmt(p.omega * HZ), f"GM {fmt(p.margin_db)} dB", "", "phase crossing"]
            )
    return Table(
        title="Every crossing at the plant input",
        head=["loop", "Hz", "PM deg / GM", "delay s", "kind"],
        rows=rows,
    )


def alias_text(mode: PlantMode) -> str:
    if not mode.physical:
        return "log(z)/dt image"
    if mode.aliased:
        return f"aliased, shows at {fmt(mode.folded_hz)} Hz"
    return ""


def poles_table(review: DesignReview, n: int = 10) -> Table:
    """The least damped closed-loop poles; a discrete pole near a plant mode's sampled image
    keeps that mode's physical frequency (:func:`acs.analysis.sampling.unfold_poles`)."""
    a = review.analysis
    p = np.asarray(a.stability.poles, complex)
    head = ["natural frequency Hz", "damping ratio", "|z|", "plant mode"]
    if not p.size:
        return Table(title="Closed-loop poles", head=head, rows=[])
    p = p[p.imag >= -1e-12]
    loop = review.loop
    names: dict[int, str] = {m.index: m.name for m in a.plant_modes if m.physical}
    if a.dt and loop.Pc is not None:
        s, idx = unfold_poles(p, a.dt, loop.Pc.poles)
    else:
        s, idx = (np.log(p.astype(complex)) / a.dt if a.dt else p), np.full(p.size, -1)
    wn = np.abs(s)
    zeta = np.where(wn > 0, -s.real / np.where(wn > 0, wn, 1.0), 1.0)
    nyq = np.pi / a.dt if a.dt else np.inf
    rows = []
    for k in np.argsort(zeta)[:n]:
        mode = names.get(int(idx[k]), "") if idx[k] >= 0 else ""
        if mode and abs(s[k].imag) > nyq:
            mode += " (aliased)"
        rows.append([fmt(wn[k] * HZ), fmt(zeta[k], 3), fmt(abs(p[k]), 8) if a.dt else "", mode])
    return Table(
        title="Closed-loop poles (least damped)",
        head=head,
        rows=rows,
        left=0,
        note=f"The {len(rows)} least damped closed-loop poles (of {len(a.stability.poles)}); "
        "a pole near a plant mode's sampled image is given at that mode's physical frequency "
        "(above Nyquist: aliased):",
    )


def peak_db_text(peak: float, omega: float | None) -> str:
    """``|T|`` or ``|S|`` peak in dB at Hz; a peak of 0 dB at the low-frequency end (a loop
    with integrators: ``|T| -> 1`` as ``omega -> 0``, no resonant peak) is said so."""
    db = 20 * math.log10(peak)
    if abs(db) < 0.01:
        return "0 (no resonant peak: |T| → 1 at low frequency)"
    return f"{fmt(db)} @ {hz_text(omega)}"


def sensitivity_table(review: DesignReview) -> Table:
    a = review.analysis
    rows = []
    for pa in (a.input, a.output):
        if pa is None:
            continue
        for c in pa.channels:
            rows.append(
                [
                    pa.at.value,
                    c.channel,
                    f"{fmt(20 * math.log10(c.sensitivity_peak))} @ "
                    f"{hz_text(c.sensitivity_peak_omega)}",
                    peak_db_text(c.complementary_peak, c.complementary_peak_omega),
                    hz_text(c.bandwidth),
                ]
            )
    return Table(
        title="Sensitivity peaks and bandwidth",
        head=["point", "loop", "|S| peak dB @ Hz", "|T| peak dB @ Hz", "bandwidth Hz"],
        rows=rows,
        left=2,
    )


def in_band(m) -> bool:  # noqa: ANN001
    """A phase-stabilised mode whose worst peak lies inside the bandwidth
    (:attr:`acs.analysis.flexible.ModeStabilisation.in_band`)."""
    return m.kind.value == "phase" and bool(getattr(m, "in_band", False))


def stabilisation_cells(m) -> tuple[str, str]:  # noqa: ANN001
    """The "stabilised" and "attenuation dB" cells of a mode: a gain-stabilised mode's
    attenuation; a phase-stabilised one's loop peak (> 0 dB: no attenuation); an in-band one
    (its worst case shows where the loop without it is above 0 dB, e.g. an alias swept
    through DC) the loop gain there named as the loop's, and the mode's own share."""
    if m.kind.value == "gain":
        return "gain", fmt(m.attenuation_db)
    if not in_band(m):
        return m.kind.value, f"– (peak {m.worst_peak_db:+.3g} dB > 0)"
    pk = m.peak_case
    return (
        "in band",
        f"– (|l| {pk.peak_db:+.3g} dB at {fmt(pk.peak_omega * HZ, 2)} Hz is the loop without "
        f"the mode; the mode's own share {_share_db(pk.modal_db)})",
    )


def _share_db(db: float) -> str:
    """The mode's share in dB; below -200 dB (1e-10: nothing of it shows) said so."""
    return "< −200 dB" if db < -200.0 else f"{db:+.3g} dB"


FLEXIBLE_NOTE = (
    "Each mode over a dispersion of ±{pct:g} % of the cantilever frequencies (every mode "
    "moved together, by its stiffness share) and its damping ×0.5–1, loop-at-a-time at the "
    "plant input; the worst case is named with its physical frequency. Frequencies are "
    "physical (continuous-time); a mode above the Nyquist frequency is marked aliased with "
    "the frequency at which it shows in the sampled loop. A phase-stabilised mode has no "
    "attenuation (its loop peak is above 0 dB): its worst phase margin applies. In band: the "
    "mode's worst case shows inside the bandwidth, where the loop without the mode is above "
    "0 dB (an alias swept through DC at a multiple of the sampling rate, where the loop gain "
    "is the rigid-body 1/s² term): that loop gain is no resonance of the mode, whose own share "
    "is given; the rigid-body margins apply."
)


def flexible_tables(review: DesignReview) -> list[Table]:
    parts = []
    for disp, modes in review.flexible.items():
        rows = []
        for m in modes:
            w = m.worst_case
            kind, attenuation = stabilisation_cells(m)
            rows.append(
                [
                    m.mode.name,
                    fmt(m.mode.freq_hz),
                    alias_text(m.mode),
                    fmt(m.mode.zeta, 3),
                    kind,
                    attenuation,
                    fmt(m.worst_phase_margin_deg),
                    f"×{w.freq_scale:.3g} ({fmt(w.natural_omega * HZ)} Hz), ζ {w.zeta:.3g}, "
                    f"{w.channel}",
                ]
            )
        parts.append(
            Table(
                title=f"Flexible modes, ±{100 * disp:g} % dispersion",
                note=FLEXIBLE_NOTE.format(pct=100 * disp),
                head=[
                    "mode",
                    "Hz",
                    "sampled loop",
                    "ζ",
                    "stabilised",
                    "attenuation dB",
                    "worst PM deg",
                    "worst case",
                ],
                rows=rows,
            )
        )
    return parts


def settling_text(v: float | None, band: float | None) -> str:
    return "not settled" if v is None and band else fmt(v)


def flights_table(review: DesignReview) -> Table:
    """Flight metrics (acs.verify.metrics): settling from the manoeuvre start on the error
    to the final target, tracking settling from the reference end, stepinfo quantities."""
    rows = []
    for f in review.flights:
        if f.result is None:
            rows.append([f.scenario, "FAILED: " + f.failure] + [""] * 9)
            continue
        m = f.result.metrics
        deg = 180.0 / math.pi
        rows.append(
            [
                f.scenario,
                settling_text(m.settling_time, m.settle_band),
                settling_text(m.tracking_settling_time, m.settle_band),
                fmt(None if m.overshoot is None else 100 * m.overshoot),
                fmt(m.rise_time),
                fmt(m.peak_time),
                fmt(m.bus.ape * deg),
                fmt(m.bus.rpe * deg),
                fmt(max(m.torque_peak)),
                fmt(m.wheel_momentum_peak),
                fmt(m.torque_saturation_time + m.momentum_saturation_time),
            ]
        )
    return Table(
        title="Nonlinear flights",
        rows=rows,
        head=[
            "scenario",
            "settling s (from start)",
            "tracking settling s (from end)",
            "overshoot %",
            "rise 10-90 % s",
            "peak time s",
            "APE deg",
            "RPE deg",
            "torque peak N m",
            "wheel H peak N m s",
            "saturation s",
        ],
    )


#: Sweep summary keys compared with loop requirements (worst loop at the plant input).


SWEEP_LIMITS = {
    "input.gain_margin_db": "gain_margin_db",
    "input.gain_reduction_margin_db": "gain_margin_db",
    "input.phase_margin_deg": "phase_margin_deg",
    "input.modulus_margin": "modulus_margin",
    "input.delay_margin_s": "delay_margin_s",
}


def sweep_table(review: DesignReview, sweep, where, title: str = "") -> Table:  # noqa: ANN001
    """Worst case of every quantity over a sweep, against the loop requirements' limits."""
    limits: dict[str, float] = {}
    for r in review.spec.requirements:
        if r.quantity.context == "loop" and "mimo" not in r.loops:
            limits[r.quantity.key] = max(r.limit, limits.get(r.quantity.key, -math.inf))
    rows = []
    for w in sweep.worst:
        q = SWEEP_LIMITS.get(w.quantity)
        lim = limits.get(q) if q else None
        verdict = "" if lim is None else ("PASS" if w.value >= lim else "FAIL")
        rows.append(
            [w.quantity, fmt(w.value), where(w.at), "" if lim is None else f"≥ {lim:g}", verdict]
        )
    return Table(
        title=title or "Worst cases of the sweep",
        head=["quantity (worst case)", "value", "at", "requirement", "verdict"],
        rows=rows,
    )


def dispersion_table(review: DesignReview) -> Table:
    sw = review.dispersion
    assert sw is not None
    keys = ("input.gain_margin_db", "input.phase_margin_deg", "input.multiloop_disk_margin")
    rows = []
    for pt in sw.points:
        f, z = pt.values
        vals = [fmt(pt.summary.get(k)) for k in keys] if pt.stable else ["unstable"] * 3
        rows.append([f"×{f:g}", f"×{z:g}", *vals])
    worst = {w.quantity: w for w in sw.worst}
    rows.append(
        [
            "worst",
            "",
            *[
                f"{fmt(worst[k].value)} at ×{worst[k].at[0]:g}, ×{worst[k].at[1]:g}"
                if k in worst
                else "–"
                for k in keys
            ],
        ]
    )
    return Table(
        title="Modal dispersion sweep",
        note="Every appendage's cantilever frequencies and damping scaled together, the plant "
        "relinearised and the controller fixed; loop at the plant input.",
        head=["frequency", "damping", "GM dB", "PM deg", "multiloop disk α"],
        rows=rows,
        left=2,
    )


def angle_text(at) -> str:  # noqa: ANN001
    return f"{math.degrees(at[0]):.0f}°"


def scales_text(at) -> str:  # noqa: ANN001
    return f"×{at[0]:g}, ×{at[1]:g}"


def full_model_table(review: DesignReview) -> Table:
    s = review.full.summary() if review.full is not None else {}
    return Table(
        title="Full linear model (spillover)",
        head=["quantity", "value"],
        rows=[[k, fmt(v)] for k, v in s.items() if k.startswith(("input.", "flexible."))],
    )


def _in(section: str, tables: Sequence[Table]) -> list[Table]:
    return [replace(t, section=section) for t in tables]


def sweep_note(review: DesignReview) -> str:
    sw = review.sweep
    assert sw is not None
    return (
        f"{len(sw.points)} angles, every hinge at the same angle, plant relinearised, "
        f"controller fixed; {len(sw.unstable)} unstable. The requirements hold at the "
        "design's operating point; where a worst case here falls below a loop requirement's "
        "limit it is marked."
    )


def report_tables(review: DesignReview) -> list[Table]:
    """Every table of the report after the requirements (which the PDF draws with their
    verdict colours), in page order, each in its section: what the HTML page and the PDF
    both show."""
    out: list[Table] = []
    if review.analysis.stability.stable:
        margins = Table(
            title="Margins on the design plant",
            head=MARGIN_HEAD,
            rows=margin_rows(review),
            note=MARGIN_NOTE,
            left=2,
        )
        loop = [margins, sensitivity_table(review), poles_table(review), crossings_table(review)]
        out += _in("Margins (design plant)", loop)
        out += _in("Flexible modes", flexible_tables(review))
    if review.full is not None:
        full = replace(full_model_table(review), note=f"{review.checks[-1].message}.")
        out += _in("Full linear model (spillover)", [full])
    if review.sweep is not None:
        t = sweep_table(
            review, review.sweep, angle_text, "Margins versus the hinge angle: worst cases"
        )
        where = ", ".join(review.sweep_hinges)
        out += _in(
            f"Margins versus the hinge angle ({where})", [replace(t, note=sweep_note(review))]
        )
    if review.dispersion is not None:
        worst = sweep_table(
            review, review.dispersion, scales_text, "Modal dispersion sweep: worst cases"
        )
        out += _in("Modal dispersion sweep", [dispersion_table(review), worst])
    if review.flights:
        out += _in("Nonlinear flights", [flights_table(review)])
    return out


__all__ = [
    "HZ",
    "MARGIN_HEAD",
    "MARGIN_NOTE",
    "REQ_HEAD",
    "SWEEP_LIMITS",
    "Table",
    "disk_summary",
    "disk_summary_line",
    "FLEXIBLE_NOTE",
    "flexible_tables",
    "in_band",
    "flights_table",
    "fmt",
    "io_margin_row",
    "margin_rows",
    "peak_db_text",
    "report_tables",
    "requirement_rows",
    "stabilisation_cells",
]
