"""The Python entry points (acs.api) and the lazy public names of the packages.

The API path must give the numbers the command-line review gives: the oracle is the bundled
design's stored baseline (written by ``acs check --update-baseline`` through the CLI path).
"""

from __future__ import annotations

import importlib
import json
import pkgutil
import subprocess
import sys
import types
from pathlib import Path

import pytest

import acs

ROOT = Path(__file__).resolve().parents[1]
DESIGN = ROOT / "designs" / "seed_pd_notch.toml"


@pytest.fixture(scope="module")
def seed():  # noqa: ANN201
    d = acs.load_design(DESIGN)
    return d, acs.analyse(d)


def test_api_margins_equal_the_baseline_of_the_cli_review(seed) -> None:  # noqa: ANN001
    """Same loop, same grid, same code path as ``acs check``: equal to 1e-9 (the baseline
    stores full doubles; the only difference allowed is summation order, none is expected)."""
    d, a = seed
    base = json.loads((ROOT / "designs" / "seed_pd_notch.baseline.json").read_text())["values"]
    for ch in a.input.channels:
        key = f"input.{ch.channel}.phase_margin_deg"
        assert ch.classical.phase_margin_deg == pytest.approx(base[key], rel=1e-9), key
        key = f"input.{ch.channel}.gain_margin_db"
        assert ch.classical.gain_margin_db == pytest.approx(base[key], rel=1e-9), key
    assert d.controller is d.controller  # designed once
    assert d.loop().dt == pytest.approx(d.spec.sampling.dt)


def test_reprs_are_short_and_name_the_headline_numbers(seed) -> None:  # noqa: ANN001
    d, a = seed
    text = repr(a)
    assert text.startswith("LoopAnalysis 'seed_pd_notch': stable")
    assert len(text.splitlines()) <= 15
    assert "input.phase_margin_deg" in text and "deg" in text
    assert "array(" not in text and "poles" not in text
    assert f"{a.summary()['input.phase_margin_deg']:.4g} deg" in text
    html = a._repr_html_()
    assert html.startswith("<table>") and "input.gain_margin_db" in html
    ch = repr(a.input.channels[0])
    assert "phase margin" in ch and "Hz" in ch
    mode = repr(a.flexible[0])
    assert a.flexible[0].mode.name in mode and "stabilised" in mode
    assert repr(d).startswith("Design 'seed_pd_notch' (pd_notch, 10 Hz")
    doc = a.to_dict()
    assert doc["name"] == "seed_pd_notch" and doc["stability"]["stable"] is True


def test_acs_plot_delegates_to_acs_plotting(seed) -> None:  # noqa: ANN001
    from matplotlib.figure import Figure

    _, a = seed
    assert isinstance(acs.plot(a, "nichols"), Figure)
    with pytest.raises(acs.errors.AcsInputError, match="no plot kind 'bodee'"):
        acs.plot(a, "bodee")


def _packages() -> list[types.ModuleType]:
    out = [acs]
    for info in pkgutil.walk_packages(acs.__path__, "acs."):
        if info.ispkg:
            out.append(importlib.import_module(info.name))
    return out


def test_no_public_name_is_shadowed_by_a_submodule() -> None:
    """Every name in a package's ``__all__`` is the object it names, not a submodule that
    happens to share it, even after every submodule has been imported (importing a
    submodule binds it on its package: ``acs.design.design`` used to turn the function
    ``design`` into a module)."""
    for info in pkgutil.walk_packages(acs.__path__, "acs."):
        if not info.name.startswith("acs.cli") and "pytest_plugin" not in info.name:
            importlib.import_module(info.name)
    bad = []
    for pkg in _packages():
        for name in getattr(pkg, "__all__", ()):
            obj = getattr(pkg, name)
            if isinstance(obj, types.ModuleType):
                bad.append(f"{pkg.__name__}.{name}")
    assert not bad, f"public names shadowed by submodules: {bad}"


def test_fresh_interpreter_api_path() -> None:
    """``import acs`` stays cheap (no casadi, control or matplotlib) and the documented path
    works in a fresh interpreter."""
    code = (
        "import sys, acs\n"
        "heavy = [m for m in ('casadi', 'control', 'matplotlib') if m in sys.modules]\n"
        "assert not heavy, heavy\n"
        f"m = acs.load_model({str(ROOT / 'models' / 'seed_sat.toml')!r})\n"
        "print(type(m).__name__, m.name)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert out.strip() == "Spacecraft seed_sat"


@pytest.mark.slow  # a whole review without flights: ~2 min
def test_design_review_repr_is_the_verdict_per_requirement(seed) -> None:  # noqa: ANN001
    d, _ = seed
    r = d.review(fly=False)
    text = repr(r)
    lines = text.splitlines()
    assert lines[0].startswith("DesignReview 'seed_pd_notch': ")
    assert len(lines) == 1 + len(r.requirements) + len(r.checks)
    assert all(line.startswith(("  [PASS]", "  [FAIL]")) for line in lines[1:])
    assert "array(" not in text and "StateSpace" not in text
