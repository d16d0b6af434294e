"""``acs report A B --compare``: the overlay plots follow the figure rules, the margin table
has every design's value, one design is refused."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from acs.analysis import AnalysisSettings, analyse_loop, step_response
from acs.cli.main import main
from acs.errors import AcsInputError
from acs.plotting.compare import plot_bode_overlay, plot_step_overlay
from acs.report.compare import comparison_rows
from tests.analysis.loops import rigid_pd
from tests.cli.test_review_cli import write
from tests.plotting.figure_rules import check_readable


def _analysis(kp: float, name: str):  # noqa: ANN202
    loop = rigid_pd(kp=kp, delay=0.1)
    loop.name = name
    return analyse_loop(loop, settings=AnalysisSettings(flexible=None))


def test_bode_and_step_overlays_are_readable() -> None:
    a, b = _analysis(1.0, "soft"), _analysis(3.0, "stiff")
    fig = plot_bode_overlay([a, b])
    check_readable(fig)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any(t.startswith("soft") for t in labels) and any(t.startswith("stiff") for t in labels)
    lo, hi = fig.axes[0].get_xlim()
    xs = [c.omega for x in (a, b) for c in x.input.channels[0].classical.gain_crossings]
    assert lo <= 0.1 * min(xs) / (2 * np.pi) * (1 + 1e-9)  # every design's range is covered
    s1 = step_response(rigid_pd(kp=1.0), reference="theta_x", duration=20.0)
    s2 = step_response(rigid_pd(kp=3.0), reference="theta_x", duration=20.0)
    check_readable(plot_step_overlay([("soft", s1), ("stiff", s2)], title="steps"))
    with pytest.raises(AcsInputError, match="at least two"):
        plot_bode_overlay([a])


def test_comparison_rows_have_every_key_of_every_design() -> None:
    r1 = SimpleNamespace(margins=lambda: {"input.T_x.phase_margin_deg": 50.0})
    r2 = SimpleNamespace(
        margins=lambda: {"input.T_x.phase_margin_deg": 40.0, "io.mimo.disk_margin": 0.5}
    )
    rows = comparison_rows([r1, r2])  # type: ignore[list-item]
    assert rows == [["input.T_x.phase_margin_deg", "50", "40"], ["io.mimo.disk_margin", "–", "0.5"]]


def test_compare_needs_two_designs(tmp_path, capsys) -> None:  # noqa: ANN001
    d = write(tmp_path)
    assert main(["report", str(d), "--compare", "--out", str(tmp_path / "o")]) == 2
    assert "--compare needs at least two designs" in capsys.readouterr().err


class _FakeReview:
    """What write_comparison reads of a DesignReview (an unstable design: no overlays)."""

    def __init__(self, name: str, margins: dict, *, fail: bool = False) -> None:
        from types import SimpleNamespace

        self.spec = SimpleNamespace(name=name)
        self.analysis = SimpleNamespace(stability=SimpleNamespace(stable=False), output=None)
        self.step = None
        self.passed = False
        self._margins, self._fail = margins, fail

    def margins(self) -> dict:
        if self._fail:
            raise RuntimeError("interrupted while tabulating")
        return self._margins


def test_comparison_page_is_written_whole_or_not_at_all(tmp_path) -> None:  # noqa: ANN001
    from acs.report.compare import write_comparison

    out = tmp_path / "compare"
    a, b = _FakeReview("a", {"gm": 6.0}), _FakeReview("b", {"gm": 7.5, "pm": 40.0})
    page = write_comparison([a, b], out)
    text = page.read_text(encoding="utf-8")
    assert page == out / "index.html" and "<h1>a vs b</h1>" in text and "7.5" in text
    assert sorted(p.name for p in out.rglob("*")) == ["index.html"]  # no temporary left
    # a failure while the page is built leaves the previous page untouched and no temporary
    with pytest.raises(RuntimeError):
        write_comparison([a, _FakeReview("c", {}, fail=True)], out)
    assert page.read_text(encoding="utf-8") == text
    assert sorted(p.name for p in out.rglob("*")) == ["index.html"]
