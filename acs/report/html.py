"""The HTML page of a design report: one file, relative image links, no script, no server.

The tables it shows are built in :mod:`acs.report.tables` (shared with the PDF)."""

from __future__ import annotations

import html
from collections.abc import Mapping, Sequence

from acs.report.tables import (
    MARGIN_HEAD,
    MARGIN_NOTE,
    REQ_HEAD,
    Table,
    angle_text,
    crossings_table,
    dispersion_table,
    flexible_tables,
    flights_table,
    fmt,
    full_model_table,
    margin_rows,
    poles_table,
    requirement_rows,
    scales_text,
    sensitivity_table,
    sweep_table,
)
from acs.review.baseline import Comparison
from acs.review.review import DesignReview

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


def html_table(t: Table) -> str:
    """``t`` as HTML: its note as a paragraph, then the table."""
    note = f"<p>{html.escape(t.note)}</p>" if t.note else ""
    return note + _table(t.head, t.rows, left=t.left)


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
            html_table(sensitivity_table(review)),
            "<h3>Closed-loop poles</h3>",
            html_table(poles_table(review)),
            "<h3>Every crossing at the plant input</h3>",
            html_table(crossings_table(review)),
            "<h2>Flexible modes</h2>",
            "".join(html_table(t) for t in flexible_tables(review)),
        ]
    else:
        out.append(f"<p class='fail'>{e(review.analysis.message)}</p>")
    if review.full is not None:
        s = review.full.summary()
        out += [
            "<h2>Full linear model (spillover)</h2>",
            f"<p>{e(review.checks[-1].message)}.</p>",
            html_table(full_model_table(review)) if s else "",
        ]
    if review.sweep is not None:
        out += [
            f"<h2>Margins versus the hinge angle ({e(', '.join(review.sweep_hinges))})</h2>",
            f"<p>{len(review.sweep.points)} angles, every hinge at the same angle, plant "
            f"relinearised, controller fixed; {len(review.sweep.unstable)} unstable. The "
            "requirements hold at the design's operating point; where a worst case here "
            "falls below a loop requirement's limit it is marked.</p>",
            html_table(sweep_table(review, review.sweep, angle_text)),
        ]
    if review.dispersion is not None:
        out += [
            "<h2>Modal dispersion sweep</h2>",
            html_table(dispersion_table(review)),
            html_table(sweep_table(review, review.dispersion, scales_text)),
        ]
    if review.flights:
        out += ["<h2>Nonlinear flights</h2>", html_table(flights_table(review))]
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


__all__ = ["CSS", "html_table", "render_html"]
