"""``acs report A.toml B.toml --compare``: one page overlaying the designs — their flat
margins side by side (:meth:`acs.review.review.DesignReview.margins`) and overlaid Bode diagrams
and unit steps. An edge module: draws and writes files, all of them together or none
(:class:`acs.io.atomic.ResultSet`, as the report itself)."""

from __future__ import annotations

import html
from collections.abc import Sequence
from pathlib import Path

from acs.analysis import LoopPoint
from acs.analysis.time import unit_step
from acs.io.atomic import ResultSet
from acs.plotting.compare import plot_bode_overlay, plot_step_overlay
from acs.report.html import CSS, _table
from acs.report.tables import fmt
from acs.review.review import DesignReview

DPI = 110


def comparison_rows(reviews: Sequence[DesignReview]) -> list[list[str]]:
    """One row per margin key any design has: each design's value ("–" if it has none)."""
    ms = [r.margins() for r in reviews]
    keys = list(dict.fromkeys(k for m in ms for k in m))
    return [[k, *(fmt(m.get(k)) for m in ms)] for k in keys]


def write_comparison(reviews: Sequence[DesignReview], out_dir: Path) -> Path:
    """Write ``index.html`` and its figures comparing ``reviews`` into ``out_dir``: every
    file appears at once when all are written, none after a failure or an interrupt."""
    out_dir = Path(out_dir)
    with ResultSet() as rs:
        figs = _figures(reviews, out_dir, rs)
        path = out_dir / "index.html"
        rs.path(path).write_text(_page(reviews, figs), encoding="utf-8")
    return path


def _figures(
    reviews: Sequence[DesignReview], out_dir: Path, rs: ResultSet
) -> list[tuple[str, str]]:
    """The overlay figures (``(relative path, caption)``), drawn into ``rs``."""
    figs: list[tuple[str, str]] = []
    stable = [r for r in reviews if r.analysis.stability.stable]
    if len(stable) >= 2:
        for at in (LoopPoint.INPUT, LoopPoint.OUTPUT):
            if all(r.analysis.output is not None for r in stable) or at is LoopPoint.INPUT:
                p = f"fig/bode_{at.value}.png"
                fig = plot_bode_overlay([r.analysis for r in stable], at=at)
                fig.savefig(rs.path(out_dir / p), dpi=DPI, format="png")
                figs.append((p, f"Open loop at the plant {at.value}, overlaid"))
    steps = [
        (r.spec.name, unit_step(r.step.responses[-1], r.step.responses[0].y[0]))
        for r in reviews
        if r.step is not None
    ]
    if len(steps) >= 2:
        p = "fig/unit_step.png"
        fig = plot_step_overlay(steps, title="unit attitude step (nonlinear, all modes)")
        fig.savefig(rs.path(out_dir / p), dpi=DPI, format="png")
        figs.append((p, "Unit attitude step, overlaid"))
    return figs


def _page(reviews: Sequence[DesignReview], figs: list[tuple[str, str]]) -> str:
    """The comparison page's HTML."""
    names = [r.spec.name for r in reviews]
    e = html.escape
    verdicts = [["verdict", *("PASS" if r.passed else "FAIL" for r in reviews)]]
    page = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>acs comparison: {e(' vs '.join(names))}</title><style>{CSS}</style></head><body>",
        f"<h1>{e(' vs '.join(names))}</h1>",
        "<h2>Margins</h2>",
        "<p>Flat margins of each design-plant loop, every one larger-is-better.</p>",
        _table(["quantity", *names], verdicts + comparison_rows(reviews)),
        "<h2>Figures</h2>",
        *(
            f"<figure><img src='{e(p)}' alt='{e(t)}'><figcaption><b>{e(t)}.</b></figcaption>"
            "</figure>"
            for p, t in figs
        ),
        "</body></html>",
    ]
    return "\n".join(page)


__all__ = ["comparison_rows", "write_comparison"]
