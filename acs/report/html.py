"""The HTML page of a design report: one file, relative image links, no script, no server.

Also the rows of the tables shared with the PDF and the terminal summary
(:func:`requirement_rows`, :func:`margin_rows`).
"""

from __future__ import annotations

import html
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from acs.analysis.freqresp import PlantMode
from acs.analysis.sampling import unfold_poles
from acs.design.spec import Quantity
from acs.review.baseline import Comparison
from acs.review.requirements import UNITS
from acs.review.review import DesignReview

HZ = 1.0 / (2.0 * math.pi)

CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Helvetica,Arial,sans-serif;margin:2em auto;
max-width:1100px;color:#222;line-height:1.4;padding:0 1em}
h1{margin-bottom:.2em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.8em}
table{border-collapse:collapse;margin:.6em 0;font-size:.9em}
th,td{border:1px solid #ccc;padding:.25em .55em;text-align:right}
th{background:#f2f2f2}td.l,th.l{text-align:left}
.pass{color:#0a6b0a;font-weight:600}.fail{color:#b00020;font-weight:700}
.verdict{font-size:1.3em;padding:.3em .8em;display:inline-block;border-radius:4px}
.verdict.pass{background:#e4f4e4}.verdict.fail{background:#fbe4e6}
figure{margin:1.2em 0}figure img{max-width:100%;border:1px solid #ddd}
figcaption{font-size:.9em;color:#555}code,pre{font-size:.85em}
pre{background:#f7f7f7;padding:.6em;overflow-x:auto}.muted{color:#777}
"""


def fmt(v: float | None, digits: int = 4) -> str:
    if v is None:
        return "–"
    if isinstance(v, float) and math.isinf(v):
        return "∞" if v > 0 else "−∞"
    if isinstance(v, float) and math.isnan(v):
        return "–"
    return f"{v:.{digits}g}"


def _hz(omega: float | None) -> str:
    return fmt(None if omega is None else omega * HZ)


def _disk_gm(d) -> str:  # noqa: ANN001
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
                    f"{fmt(m.gain_margin_db)} @ {_hz(m.gain_margin_omega)}",
                    fmt(-m.gain_reduction_margin_db),
                    f"{fmt(m.phase_margin_deg)} @ {_hz(m.phase_margin_omega)}",
                    fmt(m.delay_margin),
                    fmt(m.modulus_margin),
                    fmt(c.disk.alpha),
                    f"±{_disk_gm(c.disk)} / ±{fmt(c.disk.phase_margin_deg)}",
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
                f"±{_disk_gm(d)} / ±{fmt(d.phase_margin_deg)}",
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
    gm_pm = f"±{_disk_gm(d)} / ±{fmt(d.phase_margin_deg)}"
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


def _table(head: Sequence[str], rows: Sequence[Sequence[str]], *, left: int = 1) -> str:
    def cell(tag: str, k: int, v: str) -> str:
        cls = ' class="l"' if k < left else ""
        if v in ("PASS", "FAIL"):
            cls = f' class="{"pass" if v == "PASS" else "fail"}"'
        return f"<{tag}{cls}>{html.escape(v)}</{tag}>"

    h = "".join(cell("th", k, v) for k, v in enumerate(head))
    body = "".join(
        "<tr>" + "".join(cell("td", k, str(v)) for k, v in enumerate(r)) + "</tr>" for r in rows
    )
    return f"<table><thead><tr>{h}</tr></thead><tbody>{body}</tbody></table>"


@dataclass(frozen=True, kw_only=True)
class Table:
    """One table of the report, shared by the HTML page and the PDF.

    Attributes
    ----------
    title : caption (the PDF's page heading; the HTML's heading is the section's).
    head : column names.  rows : cells.  note : a paragraph that explains the table.
    left : how many leading columns are left-aligned.
    """

    title: str
    head: Sequence[str]
    rows: Sequence[Sequence[str]]
    note: str = ""
    left: int = 1


def html_table(t: Table) -> str:
    """``t`` as HTML: its note as a paragraph, then the table."""
    note = f"<p>{html.escape(t.note)}</p>" if t.note else ""
    return note + _table(t.head, t.rows, left=t.left)


def _crossings(review: DesignReview) -> Table:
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


def _alias(mode: PlantMode) -> str:
    if not mode.physical:
        return "log(z)/dt image"
    if mode.aliased:
        return f"aliased, shows at {fmt(mode.folded_hz)} Hz"
    return ""


def _poles(review: DesignReview, n: int = 10) -> Table:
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


def _peak_db(peak: float, omega: float | None) -> str:
    """``|T|`` or ``|S|`` peak in dB at Hz; a peak of 0 dB at the low-frequency end (a loop
    with integrators: ``|T| -> 1`` as ``omega -> 0``, no resonant peak) is said so."""
    db = 20 * math.log10(peak)
    if abs(db) < 0.01:
        return "0 (no resonant peak: |T| → 1 at low frequency)"
    return f"{fmt(db)} @ {_hz(omega)}"


def _sensitivity(review: DesignReview) -> Table:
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
                    f"{fmt(20 * math.log10(c.sensitivity_peak))} @ {_hz(c.sensitivity_peak_omega)}",
                    _peak_db(c.complementary_peak, c.complementary_peak_omega),
                    _hz(c.bandwidth),
                ]
            )
    return Table(
        title="Sensitivity peaks and bandwidth",
        head=["point", "loop", "|S| peak dB @ Hz", "|T| peak dB @ Hz", "bandwidth Hz"],
        rows=rows,
        left=2,
    )


def _flexible(review: DesignReview) -> list[Table]:
    parts = []
    for disp, modes in review.flexible.items():
        rows = []
        for m in modes:
            w = m.worst_case
            rows.append(
                [
                    m.mode.name,
                    fmt(m.mode.freq_hz),
                    _alias(m.mode),
                    fmt(m.mode.zeta, 3),
                    m.kind.value,
                    fmt(m.attenuation_db)
                    if m.kind.value == "gain"
                    else f"– (peak {m.worst_peak_db:+.3g} dB > 0)",
                    fmt(m.worst_phase_margin_deg),
                    f"×{w.freq_scale:.3g} ({fmt(w.natural_omega * HZ)} Hz), ζ {w.zeta:.3g}, "
                    f"{w.channel}",
                ]
            )
        note = (
            f"Each mode over a dispersion of ±{100 * disp:g} % of the cantilever "
            f"frequencies (every mode moved together, by its stiffness share) and its damping "
            f"×0.5–1, loop-at-a-time at the plant input; the worst case is named with its "
            f"physical frequency. Frequencies are physical (continuous-time); a mode above the "
            f"Nyquist frequency is marked aliased with the frequency at which it shows in the "
            f"sampled loop. A phase-stabilised mode has no attenuation (its loop peak is "
            f"above 0 dB): its worst phase margin applies."
        )
        parts.append(
            Table(
                title=f"Flexible modes, ±{100 * disp:g} % dispersion",
                note=note,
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


def _settling(v: float | None, band: float | None) -> str:
    return "not settled" if v is None and band else fmt(v)


def _flights(review: DesignReview) -> Table:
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
                _settling(m.settling_time, m.settle_band),
                _settling(m.tracking_settling_time, m.settle_band),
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


def _sweep_table(review: DesignReview, sweep, where, title: str = "") -> Table:  # noqa: ANN001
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


def _dispersion(review: DesignReview) -> Table:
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


def _comparison(c: Comparison | None, baseline: str | None) -> str:
    if c is None:
        where = f" ({html.escape(baseline)})" if baseline else ""
        return f"<p class='muted'>No baseline compared{where}.</p>"
    rows = [
        [ch.kind, ch.key, fmt(ch.old, 6), fmt(ch.new, 6), fmt(ch.tolerance, 3)] for ch in c.changes
    ]
    verdict = "PASS" if c.passed else "FAIL"
    head = (
        f"<p>Baseline {html.escape(baseline or '')}: {c.compared} quantities compared, "
        f"<span class='{verdict.lower()}'>{len(c.regressions)} regressed</span>.</p>"
    )
    return head + (
        _table(["change", "quantity", "baseline", "now", "tolerance"], rows, left=2) if rows else ""
    )


def _angle(at) -> str:  # noqa: ANN001
    return f"{math.degrees(at[0]):.0f}°"


def _scales(at) -> str:  # noqa: ANN001
    return f"×{at[0]:g}, ×{at[1]:g}"


def _full_model(review: DesignReview) -> Table:
    s = review.full.summary() if review.full is not None else {}
    return Table(
        title="Full linear model (spillover)",
        head=["quantity", "value"],
        rows=[[k, fmt(v)] for k, v in s.items() if k.startswith(("input.", "flexible."))],
    )


def report_tables(review: DesignReview) -> list[Table]:
    """Every table of the HTML page after the requirements (which the PDF draws with their
    verdict colours), in page order: what the PDF carries too."""
    out: list[Table] = []
    if review.analysis.stability.stable:
        out.append(
            Table(
                title="Margins on the design plant",
                head=MARGIN_HEAD,
                rows=margin_rows(review),
                note=MARGIN_NOTE,
                left=2,
            )
        )
        out += [_sensitivity(review), _poles(review), _crossings(review)]
        out += _flexible(review)
    if review.full is not None and review.full.summary():
        out.append(_full_model(review))
    if review.sweep is not None:
        out.append(
            _sweep_table(
                review, review.sweep, _angle, "Margins versus the hinge angle: worst cases"
            )
        )
    if review.dispersion is not None:
        out.append(_dispersion(review))
        out.append(
            _sweep_table(review, review.dispersion, _scales, "Modal dispersion sweep: worst cases")
        )
    if review.flights:
        out.append(_flights(review))
    return out


def render_html(
    review: DesignReview,
    figures: Sequence[tuple[str, str, str]],
    *,
    version: str,
    inputs: Mapping[str, str],
    controller_text: Sequence[str],
    comparison: Comparison | None = None,
    baseline: str | None = None,
    generated: str = "",
) -> str:
    """The page. ``figures``: (relative image path, title, caption)."""
    spec = review.spec
    d = review.design
    ok = review.passed
    e = html.escape
    verdict = "ALL REQUIREMENTS MET" if ok else "REQUIREMENTS NOT MET"
    kept = ", ".join(
        f"{t.appendage}: {len(t.kept)} of {len(t.kept) + len(t.dropped)} modes"
        for t in d.truncation
    )
    stamp = " — " + e(generated) if generated else ""
    out = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>acs report: {e(spec.name)}</title><style>{CSS}</style></head><body>",
        f"<h1>{e(spec.name)}</h1><p>{e(spec.description)}</p>",
        f"<p class='verdict {'pass' if ok else 'fail'}'>{verdict}</p>",
        "<table>",
        f"<tr><th class='l'>controller</th><td class='l'>{e(spec.family.value)}</td></tr>",
        f"<tr><th class='l'>model</th><td class='l'>{e(str(spec.model_path.name))}</td></tr>",
        f"<tr><th class='l'>sampling</th><td class='l'>{1 / d.dt:g} Hz, delay "
        f"{1e3 * spec.sampling.delay:g} ms</td></tr>",
        f"<tr><th class='l'>design plant</th><td class='l'>{d.plant.n} states ({kept})</td></tr>",
        f"<tr><th class='l'>acs</th><td class='l'>{e(version)}{stamp}</td></tr>",
        "</table>",
        "<h2>Requirements</h2>",
        _table(REQ_HEAD, requirement_rows(review), left=3),
        "<ul>" + "".join(f"<li>{e(r.message)}</li>" for r in review.requirements) + "</ul>",
        "<h2>Baseline</h2>",
        _comparison(comparison, baseline),
        "<h2>Stability</h2>",
        "<ul>" + "".join(f"<li>{e(c.message)}</li>" for c in review.checks) + "</ul>",
    ]
    if review.analysis.stability.stable:
        out += [
            "<h2>Margins (design plant)</h2>",
            f"<p>{MARGIN_NOTE}</p>",
            _table(MARGIN_HEAD, margin_rows(review), left=2),
            "<h3>Sensitivity peaks and bandwidth</h3>",
            html_table(_sensitivity(review)),
            "<h3>Closed-loop poles</h3>",
            html_table(_poles(review)),
            "<h3>Every crossing at the plant input</h3>",
            html_table(_crossings(review)),
            "<h2>Flexible modes</h2>",
            "".join(html_table(t) for t in _flexible(review)),
        ]
    else:
        out.append(f"<p class='fail'>{e(review.analysis.message)}</p>")
    if review.full is not None:
        s = review.full.summary()
        out += [
            "<h2>Full linear model (spillover)</h2>",
            f"<p>{e(review.checks[-1].message)}.</p>",
            html_table(_full_model(review)) if s else "",
        ]
    if review.sweep is not None:
        out += [
            f"<h2>Margins versus the hinge angle ({e(', '.join(review.sweep_hinges))})</h2>",
            f"<p>{len(review.sweep.points)} angles, every hinge at the same angle, plant "
            f"relinearised, controller fixed; {len(review.sweep.unstable)} unstable. The "
            "requirements hold at the design's operating point; where a worst case here "
            "falls below a loop requirement's limit it is marked.</p>",
            html_table(_sweep_table(review, review.sweep, _angle)),
        ]
    if review.dispersion is not None:
        out += [
            "<h2>Modal dispersion sweep</h2>",
            html_table(_dispersion(review)),
            html_table(_sweep_table(review, review.dispersion, _scales)),
        ]
    if review.flights:
        out += ["<h2>Nonlinear flights</h2>", html_table(_flights(review))]
    out.append("<h2>Figures</h2>")
    for path, title, caption in figures:
        out.append(
            f"<figure><img src='{e(path)}' alt='{e(title)}'><figcaption><b>{e(title)}.</b> "
            f"{e(caption)}</figcaption></figure>"
        )
    out += [
        "<h2>Controller</h2>",
        "<pre>" + e("\n".join(controller_text)) + "</pre>",
        "<h2>Inputs</h2>",
        _table(["file", "SHA-256"], [[k, v] for k, v in inputs.items()], left=2),
        "<p class='muted'>Computed in "
        + ", ".join(f"{k} {v:.1f} s" for k, v in review.timings.items())
        + ".</p>",
        "</body></html>",
    ]
    return "\n".join(out)


__all__ = [
    "MARGIN_HEAD",
    "MARGIN_NOTE",
    "Table",
    "html_table",
    "report_tables",
    "REQ_HEAD",
    "disk_summary",
    "disk_summary_line",
    "fmt",
    "io_margin_row",
    "margin_rows",
    "render_html",
    "requirement_rows",
]
