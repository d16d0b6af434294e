"""The PDF of a design report (matplotlib only): a summary page with the requirement and
margin tables, then one page per figure."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure

from acs.report.figures import ReportFigure
from acs.report.html import MARGIN_HEAD, REQ_HEAD, margin_rows, requirement_rows
from acs.review.review import DesignReview


def _table_page(title: str, lines: Sequence[str], head: Sequence[str], rows, colour=True) -> Figure:  # noqa: ANN001
    fig = Figure(figsize=(11.69, 8.27))  # A4 landscape
    fig.text(0.04, 0.95, title, fontsize=15, weight="bold", va="top")
    y = 0.90
    for line in lines:
        fig.text(0.04, y, line, fontsize=9, va="top")
        y -= 0.03
    if rows:
        ax = fig.add_axes((0.04, 0.04, 0.92, y - 0.06))
        ax.axis("off")
        t = ax.table(cellText=rows, colLabels=list(head), loc="upper center", cellLoc="center")
        t.auto_set_font_size(False)
        t.set_fontsize(7.5)
        t.auto_set_column_width(list(range(len(head))))
        if colour:
            for (i, _j), cell in t.get_celld().items():
                txt = cell.get_text().get_text()
                if i > 0 and txt in ("PASS", "FAIL"):
                    cell.set_facecolor("#e4f4e4" if txt == "PASS" else "#fbe4e6")
    return fig


def write_pdf(path: Path, review: DesignReview, figures: Sequence[ReportFigure]) -> Path:
    spec = review.spec
    verdict = "ALL REQUIREMENTS MET" if review.passed else "REQUIREMENTS NOT MET"
    lines = [spec.description, f"controller {spec.family.value}; verdict: {verdict}"]
    lines += [c.message for c in review.checks]
    with PdfPages(path, metadata={"Title": f"acs report: {spec.name}", "Creator": "acs"}) as pdf:
        pdf.savefig(
            _table_page(f"{spec.name}: requirements", lines, REQ_HEAD, requirement_rows(review))
        )
        if review.analysis.stability.stable:
            pdf.savefig(
                _table_page(
                    f"{spec.name}: margins on the design plant",
                    ["loop-at-a-time, sampled and delayed as designed"],
                    MARGIN_HEAD,
                    margin_rows(review),
                    colour=False,
                )
            )
        for f in figures:
            f.figure.suptitle(f.title, fontsize=10)
            pdf.savefig(f.figure)
    return path


__all__ = ["write_pdf"]
