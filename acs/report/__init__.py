"""Design reports: ``index.html`` (relative PNG images, opens with no server), ``report.pdf``
and ``margins.json`` from a :class:`acs.review.review.DesignReview`. An edge module: it draws
(matplotlib) and writes files; the numbers come from :mod:`acs.review`."""

from __future__ import annotations

from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

from acs.design.summary import design_summary, text_lines
from acs.forked import fork_call
from acs.io.atomic import ResultSet
from acs.io.review_file import write_json
from acs.report.campaign_section import CampaignSection
from acs.report.figures import ReportFigure, review_figures
from acs.report.html import render_html
from acs.report.pdf import write_pdf
from acs.review.baseline import Comparison
from acs.review.document import review_document
from acs.review.review import DesignReview

FIG_DIR = "fig"
DPI = 110


@dataclass(frozen=True)
class ReportFiles:
    html: Path
    pdf: Path
    json: Path
    figures: tuple[Path, ...]


def write_report(
    review: DesignReview,
    out_dir: Path,
    *,
    version: str,
    inputs: dict[str, str],
    comparison: Comparison | None = None,
    baseline: str | None = None,
    campaign: CampaignSection | None = None,
) -> ReportFiles:
    """Write the report of ``review`` into ``out_dir`` (created; files of a previous report
    of the same name are replaced). The page, the PDF, the JSON and the figures appear
    together or not at all (:class:`acs.io.atomic.ResultSet`): an interrupted or failed
    report leaves the previous one whole."""
    out_dir = Path(out_dir)
    figs = review_figures(review) + (campaign.figures if campaign else [])
    with ResultSet() as rs:
        # the PDF (the figures drawn again, as vectors, and the table pages) on the other
        # core (acs.forked: the child has the figures already), the PNGs here
        pdf_path = out_dir / "report.pdf"
        pdf_tmp = rs.path(pdf_path)
        pdf = fork_call(lambda: write_pdf(pdf_tmp, review, figs))
        try:
            paths = _write_pages(
                rs, review, figs, out_dir, version, inputs, comparison, baseline, campaign
            )
            pdf.result()
        finally:
            pdf.cancel()
        doc = review_document(review, version=version, inputs=inputs, comparison=comparison)
        if campaign is not None:
            doc["campaign"] = campaign.document
        json_path = out_dir / "margins.json"
        write_json(rs.path(json_path), doc)
    return ReportFiles(
        html=out_dir / "index.html", pdf=pdf_path, json=json_path, figures=tuple(paths)
    )


def _write_pages(  # noqa: PLR0913
    rs: ResultSet,
    review: DesignReview,
    figs: list[ReportFigure],
    out_dir: Path,
    version: str,
    inputs: dict[str, str],
    comparison: Comparison | None,
    baseline: str | None,
    campaign: CampaignSection | None,
) -> list[Path]:
    """The PNG figures and ``index.html`` into the result set; returns the figure paths."""
    paths = []
    for f in figs:
        p = out_dir / FIG_DIR / f"{f.name}.png"
        f.figure.savefig(rs.path(p), dpi=DPI)
        paths.append(p)
    generated = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    page = render_html(
        review,
        [(f"{FIG_DIR}/{f.name}.png", f.title, f.caption) for f in figs],
        version=version,
        inputs=inputs,
        controller_text=text_lines(design_summary(review.design)),
        comparison=comparison,
        baseline=baseline,
        generated=generated,
    )
    if campaign is not None:  # its section last (its figures are among the figures)
        page = page.replace("</body>", campaign.html + "</body>", 1)
    html_path = out_dir / "index.html"
    rs.path(html_path).write_text(page, encoding="utf-8")
    return paths


__all__ = ["ReportFiles", "write_report"]
