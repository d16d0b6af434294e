"""acs report writes its page, PDF, JSON and figures as one result set (issue 12, defect 7):
a report that fails half-way leaves the previous report whole and no partial file behind."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import pytest
from matplotlib.figure import Figure

import acs.report as report


def _fake(monkeypatch: pytest.MonkeyPatch, *, fail_pdf: bool) -> None:
    fig = Figure()
    fig.add_subplot().plot([0, 1], [0, 1])
    figs = [SimpleNamespace(name="bode", title="t", caption="c", figure=fig)]
    monkeypatch.setattr(report, "review_figures", lambda review: figs)
    monkeypatch.setattr(report, "render_html", lambda *a, **k: "<html>new</html>")
    monkeypatch.setattr(report, "design_summary", lambda d: {})
    monkeypatch.setattr(report, "text_lines", lambda s: [])
    monkeypatch.setattr(report, "review_document", lambda *a, **k: {"new": True})

    def pdf(path: Path, review, figures) -> Path:  # noqa: ANN001
        Path(path).write_bytes(b"%PDF-new")
        if fail_pdf:
            raise OSError("disk full")
        return Path(path)

    monkeypatch.setattr(report, "write_pdf", pdf)


def test_failed_report_leaves_the_previous_one_whole(tmp_path, monkeypatch) -> None:  # noqa: ANN001
    review = SimpleNamespace(design=None)
    _fake(monkeypatch, fail_pdf=False)
    files = report.write_report(review, tmp_path, version="x", inputs={})
    before = {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    assert set(before) == {files.html, files.pdf, files.json, *files.figures}
    _fake(monkeypatch, fail_pdf=True)
    monkeypatch.setattr(report, "render_html", lambda *a, **k: "<html>newer</html>")
    with pytest.raises(OSError, match="disk full"):
        report.write_report(review, tmp_path, version="x", inputs={})
    after = {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    assert after == before  # nothing replaced, no temporary file left


def test_first_failed_report_leaves_nothing(tmp_path, monkeypatch) -> None:  # noqa: ANN001
    _fake(monkeypatch, fail_pdf=True)
    out = tmp_path / "reports" / "x"
    with pytest.raises(OSError):
        report.write_report(SimpleNamespace(design=None), out, version="x", inputs={})
    assert not out.exists() or not any(p.is_file() for p in out.rglob("*"))
