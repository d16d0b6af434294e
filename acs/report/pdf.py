"""The PDF of a design report (matplotlib only), A4 landscape: a summary page with the
requirement table, then every table of the HTML page (:func:`acs.report.tables.
report_tables`; long tables continue over pages, long cells wrapped), then one page per
figure."""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure

from acs.report.figures import ReportFigure
from acs.report.tables import REQ_HEAD, Table, report_tables, requirement_rows
from acs.review.review import DesignReview

A4 = (11.69, 8.27)  # landscape, inches
LINES_PER_PAGE = 24
FONT = 8.5
MIN_FONT = 7.0  #: pt: the smallest cell font (a wide table shrinks to fit the page)
#: Characters per line of a wrapped cell, by how many columns the table has.
WRAP = {2: 90, 3: 60, 4: 48, 5: 40, 6: 34, 7: 30, 8: 26}


def _wrap(v: str, ncol: int) -> str:
    width = WRAP.get(ncol, 22)
    if len(str(v)) <= width:
        return str(v)
    return "\n".join(textwrap.wrap(str(v), width, break_on_hyphens=False))


def _chunks(rows: list[list[str]]) -> list[list[list[str]]]:
    """Rows in page-sized chunks: at most LINES_PER_PAGE text lines of cells per page."""
    chunks: list[list[list[str]]] = [[]]
    used = 0
    for r in rows:
        n = max(c.count("\n") + 1 for c in r)
        if chunks[-1] and used + n > LINES_PER_PAGE:
            chunks.append([])
            used = 0
        chunks[-1].append(r)
        used += n
    return chunks


def _heading(fig: Figure, title: str, text: Sequence[str]) -> float:
    """Title and paragraphs at the top of a page; returns where the table may start."""
    fig.text(0.04, 0.95, title, fontsize=15, weight="bold", va="top")
    y = 0.90
    for line in text:
        for sub in textwrap.wrap(line, 160) or [""]:
            fig.text(0.04, y, sub, fontsize=9, va="top")
            y -= 0.028
    return y


def _draw_table(fig: Figure, chunk: list[list[str]], head: list[str], top: float) -> None:
    """The cells under ``top``, header shaded, verdicts coloured, the font shrunk (to
    MIN_FONT at worst) until the table fits the page's width."""
    ax = fig.add_axes((0.03, 0.03, 0.94, top - 0.05))
    ax.axis("off")
    tab = ax.table(cellText=chunk, colLabels=head, loc="upper center", cellLoc="center")
    tab.auto_set_font_size(False)
    for (i, _j), cell in tab.get_celld().items():
        txt = cell.get_text().get_text()
        n = txt.count("\n") + 1
        cell.set_height(0.035 * n * (0.92 / max(top - 0.05, 0.3)))
        if i == 0:
            cell.set_facecolor("#f2f2f2")
            cell.get_text().set_fontweight("bold")
        elif txt in ("PASS", "FAIL"):
            cell.set_facecolor("#e4f4e4" if txt == "PASS" else "#fbe4e6")
    renderer = FigureCanvasAgg(fig).get_renderer()
    size = FONT
    while True:
        tab.set_fontsize(size)
        tab.auto_set_column_width(list(range(len(head))))
        ratio = ax.get_window_extent(renderer).width / tab.get_window_extent(renderer).width
        if ratio >= 1.0 or size <= MIN_FONT:
            break
        size = max(MIN_FONT, size * ratio)


def _pages(t: Table, lines: Sequence[str] = ()) -> list[Figure]:
    """``t`` over as many A4 pages as it needs (title and note on each, "continued")."""
    rows = [[_wrap(c, len(t.head)) for c in r] for r in t.rows] or [
        ["(none)"] + [""] * (len(t.head) - 1)
    ]
    chunks = _chunks(rows)
    head = [_wrap(h, len(t.head)) for h in t.head]
    figs = []
    for k, chunk in enumerate(chunks):
        fig = Figure(figsize=A4)
        title = t.title + (f" (continued, {k + 1}/{len(chunks)})" if k else "")
        top = _heading(fig, title, [*lines, *([t.note] if t.note else [])])
        _draw_table(fig, chunk, head, top)
        figs.append(fig)
    return figs


def write_pdf(path: Path, review: DesignReview, figures: Sequence[ReportFigure]) -> Path:
    spec = review.spec
    verdict = "ALL REQUIREMENTS MET" if review.passed else "REQUIREMENTS NOT MET"
    lines = [spec.description, f"controller {spec.family.value}; verdict: {verdict}"]
    lines += [c.message for c in review.checks]
    if not review.analysis.stability.stable:
        lines.append(review.analysis.message)
    req = Table(title=f"{spec.name}: requirements", head=REQ_HEAD, rows=requirement_rows(review))
    with PdfPages(path, metadata={"Title": f"acs report: {spec.name}", "Creator": "acs"}) as pdf:
        for fig in _pages(req, lines):
            pdf.savefig(fig)
        for t in report_tables(review):
            for fig in _pages(t):
                pdf.savefig(fig)
        for f in figures:
            f.figure.suptitle(f.title, fontsize=10)
            pdf.savefig(f.figure)
    return path


__all__ = ["write_pdf"]
