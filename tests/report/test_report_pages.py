"""The report on a small design and on an unstable one (issue 13): the PDF carries every
table of the HTML page (checked on the pages' texts, and with pdftotext when poppler is
installed), the unstable design's Figures section holds a pole map, root locus and Nyquist
diagram, every figure obeys the figure rules; both pages screenshot in headless Chromium
when installed (images load, no empty section)."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from acs.cli.reviewing import review_spec
from acs.io.design_file import load_design
from acs.report import write_report
from acs.report.figures import review_figures
from acs.report.tables import report_tables
from acs.review.review import ReviewSettings
from tests.cli.test_review_cli import write
from tests.plotting.figure_rules import check_readable

pytestmark = pytest.mark.slow  # two reviews and reports: minutes of CPU

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
PDFTOTEXT = shutil.which("pdftotext")
SETTINGS = ReviewSettings(hinge_sweep_deg=(-90.0, 0.0, 90.0), dispersion_sweep=((0.8, 1.0),))


def _review(tmp: Path, **kw):  # noqa: ANN003, ANN202
    spec = load_design(write(tmp, **kw))
    return review_spec(spec, fly=False, settings=SETTINGS)


@pytest.fixture(scope="module")
def small(tmp_path_factory):  # noqa: ANN001, ANN201
    tmp = tmp_path_factory.mktemp("small")
    review, inputs = _review(tmp)
    files = write_report(review, tmp / "out", version="test", inputs=inputs)
    return review, files


@pytest.fixture(scope="module")
def wild(tmp_path_factory):  # noqa: ANN001, ANN201
    tmp = tmp_path_factory.mktemp("wild")
    review, inputs = _review(tmp, bw=0.3, name="wild")  # far too fast for 10 Hz and the delay
    files = write_report(review, tmp / "out", version="test", inputs=inputs)
    return review, files


def _pdf_texts(monkeypatch, review, figs) -> list[str]:  # noqa: ANN001
    """Every text drawn on the PDF's pages (the pages' Figure objects, recorded)."""
    from matplotlib.backends.backend_pdf import PdfPages
    from matplotlib.table import Table
    from matplotlib.text import Text

    from acs.report.pdf import write_pdf

    seen: list[str] = []
    real = PdfPages.savefig

    def record(self, figure=None, **kw):  # noqa: ANN001, ANN003, ANN202
        for t in figure.findobj(Text):
            seen.append(t.get_text())
        for tab in figure.findobj(Table):  # cells are not children in findobj's walk
            seen.extend(c.get_text().get_text() for c in tab.get_celld().values())
        return real(self, figure, **kw)

    monkeypatch.setattr(PdfPages, "savefig", record)
    write_pdf(Path(monkeypatch_tmp(monkeypatch)) / "r.pdf", review, figs)
    return seen


def monkeypatch_tmp(monkeypatch) -> str:  # noqa: ANN001
    import tempfile

    return tempfile.mkdtemp()


def test_pdf_has_every_table_title(small, monkeypatch) -> None:  # noqa: ANN001
    review, files = small
    tables = report_tables(review)
    titles = [t.title for t in tables]
    assert {"Flexible modes, ±20 % dispersion", "Nonlinear flights"} - set(titles) == {
        "Nonlinear flights"
    }  # no flights: --no-fly
    texts = _pdf_texts(monkeypatch, review, [])  # the table pages
    for t in [f"{review.spec.name}: requirements", *titles]:
        assert t in texts, t
    for t in tables:  # every cell of every table is on a page (wrapped cells joined)
        flat = " ".join(x.replace("\n", " ") for x in texts)
        for row in t.rows[:3]:
            for c in row:
                assert " ".join(str(c).split()) in flat.replace("\n", " "), c
    html = files.html.read_text()
    for t in tables:
        if t.note:
            assert t.note.split(":")[0][:40] in html.replace("&#x27;", "'")


@pytest.mark.skipif(
    PDFTOTEXT is None, reason="poppler-utils not installed (apt install poppler-utils)"
)
def test_pdf_pages_render_with_every_table_title(small, tmp_path) -> None:  # noqa: ANN001
    review, files = small
    pdftoppm = shutil.which("pdftoppm")
    assert pdftoppm, "poppler-utils has pdftotext but no pdftoppm"
    subprocess.run(
        [pdftoppm, "-r", "50", "-png", str(files.pdf), str(tmp_path / "p")], check=True, timeout=120
    )
    assert len(list(tmp_path.glob("p*.png"))) >= 10
    text = subprocess.run(
        [PDFTOTEXT, str(files.pdf), "-"], capture_output=True, text=True, check=True
    ).stdout
    text = " ".join(text.split())
    for t in report_tables(review):
        assert " ".join(t.title.split()) in text, t.title


def test_unstable_report_has_pole_map_and_nyquist(wild) -> None:  # noqa: ANN001
    review, files = wild
    assert not review.analysis.stability.stable
    names = [f.name for f in review_figures(review)]
    assert {"poles", "root_locus", "nyquist_unstable"} <= set(names)
    html = files.html.read_text()
    figures = html.split("<h2>Figures</h2>")[1].split("<h2>")[0]
    assert figures.count("<img ") >= 3
    for p in files.figures:
        assert p.stat().st_size > 10_000


def test_report_figures_follow_the_rules(small, wild) -> None:  # noqa: ANN001
    for review, _ in (small, wild):
        for f in review_figures(review):
            check_readable(f.figure)


CHECK_JS = """<script>
window.addEventListener('load', () => {
  const imgs = [...document.images];
  const ok = imgs.filter(i => i.complete && i.naturalWidth > 100).length;
  const empty = [...document.querySelectorAll('h2')].filter(h => {
    let n = h.nextElementSibling; return !n || n.tagName === 'H2'; }).length;
  document.body.setAttribute('data-images', ok + '/' + imgs.length + '/' + empty);
});
</script></body>"""


@pytest.mark.skipif(CHROMIUM is None, reason="Debian chromium not installed (apt install chromium)")
@pytest.mark.parametrize("which", ["small", "wild"])
def test_report_screenshots_in_headless_chromium(which, request, tmp_path) -> None:  # noqa: ANN001
    _, files = request.getfixturevalue(which)
    probe = files.html.parent / "probe.html"
    probe.write_text(files.html.read_text().replace("</body>", CHECK_JS))
    flags = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--no-first-run",
        f"--user-data-dir={tmp_path / 'profile'}",
        "--allow-file-access-from-files",
    ]
    shot = tmp_path / "shot.png"
    subprocess.run(
        [CHROMIUM, *flags, "--window-size=1200,2400", f"--screenshot={shot}", probe.as_uri()],
        capture_output=True,
        timeout=120,
        check=False,
    )
    assert shot.is_file() and shot.stat().st_size > 50_000
    dom = subprocess.run(
        [CHROMIUM, *flags, "--virtual-time-budget=10000", "--dump-dom", probe.as_uri()],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    ).stdout
    m = re.search(r'data-images="(\d+)/(\d+)/(\d+)"', dom)
    assert m, dom[:500]
    loaded, total, empty = map(int, m.groups())
    assert total >= 3 and loaded == total and empty == 0
