"""The report pages (issue 13 acceptance): the seed design's report and an unstable design's.

* the PDF carries every table of the HTML page: each ``<caption>`` of ``index.html`` is in
  the text of the PDF (pdftotext) and of its pages rendered by pdftoppm; the table pages are
  A4, every word on the page and set in at least 7 pt;
* the unstable design's Figures section holds a pole map, root locus and Nyquist diagram;
* every figure obeys the figure rules (title, units, legend, no overlapping texts);
* both pages screenshot in headless Chromium: every image loads (``naturalWidth > 0``), no
  section is empty, the screenshot is not blank.

The browser and poppler checks skip, saying so, only when chromium / poppler-utils are not
installed (CI installs both: ``.ci/run``). Two reviews (reduced sweeps, the seed's two
flights): slow.
"""

from __future__ import annotations

import html
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from acs.cli.reviewing import load_spec, review_spec
from acs.io.design_file import load_design
from acs.report import write_report
from acs.report.figures import review_figures
from acs.report.tables import report_tables
from acs.review.review import ReviewSettings
from tests.cli.test_review_cli import write
from tests.plotting.figure_rules import check_readable

pytestmark = pytest.mark.slow  # two reviews, one with flights, and their reports

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
POPPLER = {k: shutil.which(k) for k in ("pdftotext", "pdftoppm", "pdfinfo")}
NO_POPPLER = [k for k, v in POPPLER.items() if v is None]
# Three hinge angles and one dispersion point: every section of the page, a fraction of
# the default sweeps' time.
SETTINGS = ReviewSettings(
    full_model=False, hinge_sweep_deg=(-90.0, 0.0, 90.0), dispersion_sweep=((0.8, 1.0),)
)
A4_PT = (841.89, 595.28)  # landscape
# pdftotext's word box is ~1.9 x the font size for matplotlib's DejaVu Sans (measured on the
# seed's report: 15 pt title -> 30.3 pt box, 9 pt note -> 17.0, 8.5 pt cells -> 16.1): a box
# of 13 pt is 7 pt type, the smallest the table pages may use (acs.report.pdf.MIN_FONT).
MIN_BOX_PT = 13.0


@pytest.fixture(scope="module")
def seed(tmp_path_factory):  # noqa: ANN001, ANN201
    """The seed design's report, its two scenarios flown (the flights table and figures)."""
    tmp = tmp_path_factory.mktemp("seed")
    spec = load_spec(ROOT / "designs" / "seed_pd_notch.toml", need_requirements=True)
    review, inputs = review_spec(spec, settings=SETTINGS)
    assert len(review.flights) == 2 and review.analysis.stability.stable
    return review, write_report(review, tmp / "out", version="test", inputs=inputs)


@pytest.fixture(scope="module")
def wild(tmp_path_factory):  # noqa: ANN001, ANN201
    tmp = tmp_path_factory.mktemp("wild")
    spec = load_design(write(tmp, bw=0.3, name="wild"))  # far too fast for 10 Hz and the delay
    review, inputs = review_spec(spec, fly=False, settings=SETTINGS)
    return review, write_report(review, tmp / "out", version="test", inputs=inputs)


def captions(page: Path) -> list[str]:
    """The table titles of an HTML report page."""
    return [html.unescape(c) for c in re.findall(r"<caption>(.*?)</caption>", page.read_text())]


def words(text: str) -> str:
    return " ".join(text.split())


def test_html_tables_are_the_reports_tables(seed, wild) -> None:  # noqa: ANN001
    """The page's captions are exactly report_tables' titles (what the PDF draws), and the
    seed's include the tables the PDF once lacked (flexible modes, crossings, flights)."""
    for review, files in (seed, wild):
        assert captions(files.html) == [t.title for t in report_tables(review)]
    titles = captions(seed[1].html)
    for t in (
        "Flexible modes, ±20 % dispersion",
        "Every crossing at the plant input",
        "Nonlinear flights",
        "Margins versus the hinge angle: worst cases",
        "Modal dispersion sweep",
    ):
        assert t in titles, titles


def _pdf_text_on_pages(monkeypatch, review, tmp: Path) -> list[str]:  # noqa: ANN001
    """Every text drawn on the PDF's table pages (their Figure objects, recorded)."""
    from matplotlib.backends.backend_pdf import PdfPages
    from matplotlib.table import Table
    from matplotlib.text import Text

    from acs.report.pdf import write_pdf

    seen: list[str] = []
    real = PdfPages.savefig

    def record(self, figure=None, **kw):  # noqa: ANN001, ANN003, ANN202
        seen.extend(t.get_text() for t in figure.findobj(Text))
        for tab in figure.findobj(Table):  # cells are not children in findobj's walk
            seen.extend(c.get_text().get_text() for c in tab.get_celld().values())
        return real(self, figure, **kw)

    monkeypatch.setattr(PdfPages, "savefig", record)
    write_pdf(tmp / "r.pdf", review, [])
    return seen


def test_pdf_draws_every_table_and_cell(seed, monkeypatch, tmp_path) -> None:  # noqa: ANN001
    """Without poppler too: the PDF's pages draw every caption of the page and the first
    rows' cells of every table (wrapped cells joined)."""
    review, files = seed
    texts = _pdf_text_on_pages(monkeypatch, review, tmp_path)
    flat = words(" ".join(texts))
    for t in [f"{review.spec.name}: requirements", *captions(files.html)]:
        assert t in texts, t
    for t in report_tables(review):
        for row in t.rows[:3]:
            for c in row:
                assert words(str(c)) in flat, c


@pytest.mark.skipif(bool(NO_POPPLER), reason=f"poppler-utils not installed: {NO_POPPLER}")
@pytest.mark.parametrize("which", ["seed", "wild"])
def test_pdf_pages_render_with_every_table_title(which, request, tmp_path) -> None:  # noqa: ANN001
    _, files = request.getfixturevalue(which)
    info = _run("pdfinfo", str(files.pdf))
    n_pages = int(re.search(r"Pages:\s+(\d+)", info).group(1))
    subprocess.run(
        [POPPLER["pdftoppm"], "-r", "40", "-png", str(files.pdf), str(tmp_path / "p")],
        check=True,
        timeout=300,
    )
    pngs = sorted(tmp_path.glob("p*.png"))
    assert len(pngs) == n_pages
    import matplotlib.image as mpimg

    for p in pngs:  # every page drew something (not a blank sheet)
        assert np.asarray(mpimg.imread(p)).std() > 0.01, p.name
    text = words(_run("pdftotext", str(files.pdf), "-"))
    titles = captions(files.html)
    assert titles or which == "wild"  # an unstable loop has no margin tables
    for t in titles:
        assert words(t) in text, t
    sizes = re.findall(
        r"Page\s+\d+ size:\s+([\d.]+) x ([\d.]+)",
        _run("pdfinfo", "-f", "1", "-l", str(n_pages), str(files.pdf)),
    )
    a4 = [k + 1 for k, (w, h) in enumerate(sizes) if abs(float(w) - A4_PT[0]) < 1.0]
    assert len(sizes) == n_pages and len(a4) >= len(titles) + 1  # + the requirements page
    assert a4 == list(range(1, len(a4) + 1))  # the tables first, then the figures
    for k in a4:  # the table pages readable at A4: every word on the page, none tiny
        bbox = _run("pdftotext", "-bbox", "-f", str(k), "-l", str(k), str(files.pdf), "-")
        boxes = re.findall(
            r'<word xMin="([\d.-]+)" yMin="([\d.-]+)" xMax="([\d.-]+)" yMax="([\d.-]+)">([^<]*)',
            bbox,
        )
        assert boxes, f"page {k} has no text"
        for *xy, word in boxes:
            x0, y0, x1, y1 = map(float, xy)
            assert 0 <= x0 and x1 <= A4_PT[0] and 0 <= y0 and y1 <= A4_PT[1], (k, word, x0, x1)
            assert y1 - y0 >= MIN_BOX_PT, (k, word, y1 - y0)


def _run(tool: str, *args: str) -> str:
    return subprocess.run(
        [POPPLER.get(tool) or tool, *args], capture_output=True, text=True, check=True, timeout=120
    ).stdout


def test_unstable_report_has_pole_map_and_nyquist(wild) -> None:  # noqa: ANN001
    review, files = wild
    assert not review.analysis.stability.stable
    names = [f.name for f in review_figures(review)]
    assert {"poles", "root_locus", "nyquist_unstable"} <= set(names)
    page = files.html.read_text()
    figures = page.split("<h2>Figures</h2>")[1].split("<h2>")[0]
    assert figures.count("<img ") >= 3
    for p in files.figures:
        assert p.stat().st_size > 10_000


def test_report_figures_follow_the_rules(seed, wild) -> None:  # noqa: ANN001
    """The figures test_bundled_figures does not see (it flies nothing and its designs are
    stable): the seed's flights (the slew with its stepinfo) and the unstable design's."""
    from acs.plotting.flight import plot_flight  # what review_figures draws for a flight

    flights = seed[0].flights
    assert {f.scenario for f in flights} == {"slew_30deg", "hold_disturbance"}
    for f in flights:
        check_readable(plot_flight(f.result))
    wild_figs = review_figures(wild[0])
    assert {f.name for f in wild_figs} >= {"poles", "root_locus", "nyquist_unstable"}
    for f in wild_figs:
        check_readable(f.figure)


CHECK_JS = """<script>
window.addEventListener('load', () => {
  const imgs = [...document.images];
  const ok = imgs.filter(i => i.complete && i.naturalWidth > 0).length;
  let empty = 0;
  for (const h of document.querySelectorAll('h2')) {  // a section: h2 to the next h2
    let text = 0, n = h.nextElementSibling;
    for (; n && n.tagName !== 'H2'; n = n.nextElementSibling)
      text += n.textContent.trim().length + n.querySelectorAll('img').length;
    if (!text) empty++;
  }
  document.body.setAttribute('data-images', ok + '/' + imgs.length + '/' + empty);
});
</script></body>"""


@pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed (apt install chromium)")
@pytest.mark.parametrize("which", ["seed", "wild"])
def test_report_screenshots_in_headless_chromium(which, request, tmp_path) -> None:  # noqa: ANN001
    _, files = request.getfixturevalue(which)
    probe = files.html.parent / "probe.html"  # the page with the check appended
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
    import matplotlib.image as mpimg

    assert np.asarray(mpimg.imread(shot)).std() > 0.05  # text and tables, not a blank page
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
    assert total == len(files.figures) >= 3
    assert loaded == total and empty == 0, (loaded, total, empty)
