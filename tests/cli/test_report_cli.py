"""acs report on every bundled design: HTML + PDF + JSON, every requirement in the JSON with
its verdict, the input hashes and the acs version; the HTML rendered once in a real headless
browser (Debian chromium, when installed): the page renders and every image loads.

The reports are written once for the module (the slow part: about 15-25 s per design)."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from acs import __version__
from acs.cli.main import main
from acs.io.design_file import load_design

ROOT = Path(__file__).resolve().parents[2]
DESIGNS = sorted((ROOT / "designs").glob("*.toml"))
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.fixture(scope="module")
def reports(tmp_path_factory) -> tuple[Path, list[dict]]:  # noqa: ANN001
    out = tmp_path_factory.mktemp("reports")
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(
            ["report", *map(str, DESIGNS), "--out", str(out), "--json", "--progress", "never"]
        )
    assert rc == 0, buf.getvalue()
    return out, json.loads(buf.getvalue())


def test_every_design_has_html_pdf_json(reports) -> None:  # noqa: ANN001
    out, summaries = reports
    assert [s["design"] for s in summaries] == [load_design(p).name for p in DESIGNS]
    for s in summaries:
        d = out / s["design"]
        assert (d / "index.html").stat().st_size > 10_000
        assert (d / "report.pdf").read_bytes()[:5] == b"%PDF-"
        pages = len(re.findall(rb"/Type\s*/Page\b", (d / "report.pdf").read_bytes()))
        assert pages >= 8  # requirements, margins, and one page per figure
        assert s["passed"] is True
        print(f"{s['design']}: report in {s['elapsed_s']:.1f} s")  # target < 30 s (not gated)


@pytest.mark.parametrize("path", DESIGNS, ids=[p.stem for p in DESIGNS])
def test_json_has_every_requirement(reports, path: Path) -> None:  # noqa: ANN001
    out, _ = reports
    spec = load_design(path)
    doc = json.loads((out / spec.name / "margins.json").read_text())
    assert doc["schema"] == "acs.review/1" and doc["acs_version"] == __version__
    got = {r["id"]: r for r in doc["requirements"]}
    assert set(got) == {r.id for r in spec.requirements}
    for r in spec.requirements:
        g = got[r.id]
        assert g["passed"] is True and g["quantity"] == r.quantity.key and g["limit"] == r.limit
        assert isinstance(g["value"], float | int) or g["value"] == "inf"
    assert {c["id"] for c in doc["checks"]} == {"stable-design-plant", "stable-full-model"}
    hashes = doc["inputs"]
    assert any(k.endswith(f"{path.stem}.toml") for k in hashes)
    assert any(k.endswith(spec.model_path.name) for k in hashes)
    assert all(re.fullmatch(r"[0-9a-f]{64}", v) for v in hashes.values())
    assert doc["margins"]["input.T_x.phase_margin_deg"] > 0
    assert doc["baseline"]["changes"] is not None  # compared against designs/*.baseline.json
    assert not [c for c in doc["baseline"]["changes"] if c["kind"] == "regressed"]
    html = (out / spec.name / "index.html").read_text()
    for r in spec.requirements:
        assert f">{r.id}<" in html


CHECK_JS = """<script>
window.addEventListener('load', () => {
  const imgs = [...document.images];
  const ok = imgs.filter(i => i.complete && i.naturalWidth > 100).length;
  document.body.setAttribute('data-images', ok + '/' + imgs.length);
});
</script></body>"""


@pytest.mark.skipif(CHROMIUM is None, reason="Debian chromium not installed (apt install chromium)")
def test_html_renders_in_headless_chromium(reports, tmp_path) -> None:  # noqa: ANN001
    out, _ = reports
    d = out / "seed_pd_notch"
    probe = d / "probe.html"  # a copy with a script counting the images that loaded
    probe.write_text((d / "index.html").read_text().replace("</body>", CHECK_JS))
    flags = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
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
    assert shot.is_file() and shot.stat().st_size > 50_000  # a rendered page, not blank
    dom = subprocess.run(
        [CHROMIUM, *flags, "--virtual-time-budget=10000", "--dump-dom", probe.as_uri()],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    ).stdout
    m = re.search(r'data-images="(\d+)/(\d+)"', dom)
    assert m, dom[:500]
    loaded, total = int(m.group(1)), int(m.group(2))
    assert total >= 10 and loaded == total


def test_unstable_design_report_says_unstable_and_gives_no_margins(tmp_path, capsys) -> None:  # noqa: ANN001
    from tests.cli.test_review_cli import write

    d = write(tmp_path, bw=0.3, name="wild")  # PD far too fast for the 10 Hz loop and delay
    out = tmp_path / "out"
    assert main(["report", str(d), "--out", str(out), "--no-fly", "--progress", "never"]) == 1
    doc = json.loads((out / "margins.json").read_text())
    assert doc["passed"] is False and doc["margins"] == {}
    assert doc["analysis"]["input"] is None and doc["analysis"]["output"] is None
    assert all(r["value"] is None and not r["passed"] for r in doc["requirements"])
    html = (out / "index.html").read_text()
    assert "closed loop unstable" in html and "Margins (design plant)" not in html
    assert "REQUIREMENTS NOT MET" in html
