"""Software in the loop: the compiled C controller flies every scenario like the Python one."""

from __future__ import annotations

import math
import tomllib

import pytest

from acs.export.sil import c_controller, find_compiler
from tests.export.conftest import DESIGNS, LINEAR, bundled
from tests.export.recording import fly

needs_cc = pytest.mark.skipif(find_compiler() is None, reason="no C compiler (cc/gcc)")


def _flat(d: object, path: str = "") -> dict[str, float]:
    out: dict[str, float] = {}
    if isinstance(d, dict):
        for k, v in d.items():
            out.update(_flat(v, f"{path}.{k}"))
    elif isinstance(d, (list, tuple)):
        for i, v in enumerate(d):
            out.update(_flat(v, f"{path}[{i}]"))
    elif isinstance(d, (int, float)) and not isinstance(d, bool):
        out[path] = float(d)
    return out


def _scenarios(names: tuple[str, ...]) -> list[tuple[str, int]]:
    """``(design, scenario index)`` from the files (no design at collection time)."""
    out = []
    for n in names:
        doc = tomllib.loads((DESIGNS / f"{n}.toml").read_text(encoding="utf-8"))
        out += [(n, i) for i in range(len(doc["verification"]["scenarios"]))]
    return out


@needs_cc
@pytest.mark.slow
@pytest.mark.parametrize(("name", "scenario"), _scenarios(LINEAR))
def test_sil_metrics_equal_python(name: str, scenario: int) -> None:
    _, _, cd, _ = bundled(name)
    py = fly(name, cd.new_controller(), scenario)
    c = fly(name, c_controller(cd.new_controller()), scenario)
    assert c.controller == f"{py.controller}_c"
    mp, mc = _flat(py.summary()["metrics"]), _flat(c.summary()["metrics"])
    assert mp.keys() == mc.keys() and len(mp) > 20
    # 1e-9 relative (the acceptance figure; measured <= 3e-11): the Python flight runs the
    # fused loop, the C one the per-sample loop (acs.verify.fused: same results to rounding)
    for k in mp:
        assert math.isclose(mc[k], mp[k], rel_tol=1e-9, abs_tol=1e-300), (k, mc[k], mp[k])
    assert py.passed == c.passed
