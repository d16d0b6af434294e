"""The HTML page of a design report: one file, relative image links, no script, no server.

The tables it shows are built in :mod:`acs.report.tables` (shared with the PDF)."""

from __future__ import annotations

import html
from collections.abc import Mapping, Sequence

from acs.report.tables import (
    REQ_HEAD,
    Table,
    fmt,
    report_tables,
    requirement_rows,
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
caption{text-align:left;font-weight:600;padding:.2em 0}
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
    """``t`` as HTML: its note as a paragraph, then the table with its title as caption."""
    note = f"<p>{html.escape(t.note)}</p>" if t.note else ""
    table = _table(t.head, t.rows, left=t.left)
    caption = f"<caption>{html.escape(t.title)}</caption>"
    return note + table.replace("<table>", "<table>" + caption, 1)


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


def _header(review: DesignReview, version: str, generated: str) -> list[str]:
    """Title, verdict and the design's identity card."""
    spec, d, e = review.spec, review.design, html.escape
    ok = review.passed
    verdict = "ALL REQUIREMENTS MET" if ok else "REQUIREMENTS NOT MET"
    kept = ", ".join(
        f"{t.appendage}: {len(t.kept)} of {len(t.kept) + len(t.dropped)} modes"
        for t in d.truncation
    )
    stamp = " — " + e(generated) if generated else ""

    def row(k: str, v: str) -> str:
        return f"<tr><th class='l'>{k}</th><td class='l'>{v}</td></tr>"

    return [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>acs report: {e(spec.name)}</title><style>{CSS}</style></head><body>",
        f"<h1>{e(spec.name)}</h1><p>{e(spec.description)}</p>",
        f"<p class='verdict {'pass' if ok else 'fail'}'>{verdict}</p>",
        "<table>",
        row("controller", e(spec.family.value)),
        row("model", e(str(spec.model_path.name))),
        row("sampling", f"{1 / d.dt:g} Hz, delay {1e3 * spec.sampling.delay:g} ms"),
        row("design plant", f"{d.plant.n} states ({kept})"),
        row("acs", f"{e(version)}{stamp}"),
        "</table>",
    ]


def _verdicts(
    review: DesignReview, comparison: Comparison | None, baseline: str | None
) -> list[str]:
    """Requirements, baseline comparison, stability checks (and why an unstable loop has no
    margins)."""
    e = html.escape
    out = [
        "<h2>Requirements</h2>",
        _table(REQ_HEAD, requirement_rows(review), left=3),
        "<ul>" + "".join(f"<li>{e(r.message)}</li>" for r in review.requirements) + "</ul>",
        "<h2>Baseline</h2>",
        _comparison(comparison, baseline),
        "<h2>Stability</h2>",
        "<ul>" + "".join(f"<li>{e(c.message)}</li>" for c in review.checks) + "</ul>",
    ]
    if not review.analysis.stability.stable:
        out.append(f"<p class='fail'>{e(review.analysis.message)}</p>")
    return out


def _table_sections(review: DesignReview) -> list[str]:
    """Every table of :func:`acs.report.tables.report_tables` (the PDF's), under its section."""
    out: list[str] = []
    section = None
    for t in report_tables(review):
        if t.section != section:
            section = t.section
            out.append(f"<h2>{html.escape(section)}</h2>")
        out.append(html_table(t))
    return out


def _figures(figures: Sequence[tuple[str, str, str]]) -> list[str]:
    e = html.escape
    out = ["<h2>Figures</h2>"]
    for path, title, caption in figures:
        out.append(
            f"<figure><img src='{e(path)}' alt='{e(title)}'><figcaption><b>{e(title)}.</b> "
            f"{e(caption)}</figcaption></figure>"
        )
    return out


def _provenance(
    review: DesignReview, controller_text: Sequence[str], inputs: Mapping[str, str]
) -> list[str]:
    """The controller as designed, the inputs' hashes, the time each step took."""
    return [
        "<h2>Controller</h2>",
        "<pre>" + html.escape("\n".join(controller_text)) + "</pre>",
        "<h2>Inputs</h2>",
        _table(["file", "SHA-256"], [[k, v] for k, v in inputs.items()], left=2),
        "<p class='muted'>Computed in "
        + ", ".join(f"{k} {v:.1f} s" for k, v in review.timings.items())
        + ".</p>",
    ]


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
    out = _header(review, version, generated)
    out += _verdicts(review, comparison, baseline)
    out += _table_sections(review)
    out += _figures(figures)
    out += _provenance(review, controller_text, inputs)
    out.append("</body></html>")
    return "\n".join(out)


__all__ = ["CSS", "html_table", "render_html"]
