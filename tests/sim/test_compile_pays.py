"""Compile only when it pays (acs.sim.compile.decide_compile / compile_if_it_pays) and the
scale paths of acs.sim.plant_dynamics / acs.sim.integrator.

The rule is tested with a fake cost model and a fake compiler (a shell script on ``$CC``
that records its calls): no gcc. That a run not compiled gives the states of a compiled
one is tested with the real compiler when there is one (skipped otherwise).
"""

from __future__ import annotations

import stat
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from acs.sim.compile import CompileCost, compile_if_it_pays, decide_compile

RECORDING_CC = """#!/bin/sh
echo run >> "{log}"
exit 1
"""


def _fake_cc(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    cc = tmp_path / "fake-cc"
    log = tmp_path / "cc.log"
    cc.write_text(RECORDING_CC.format(log=log))
    cc.chmod(cc.stat().st_mode | stat.S_IXUSR)
    monkeypatch.setenv("CC", str(cc))
    monkeypatch.setenv("ACS_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("ACS_NO_COMPILE", raising=False)
    monkeypatch.delenv("ACS_COMPILE", raising=False)
    return log


def _function() -> ca.Function:
    x = ca.SX.sym("x", 3)
    return ca.Function("acs_test_pays", [x], [ca.sin(x) * x[0] + ca.dot(x, x)])


COST = CompileCost(s_per_mb2=10.0, base_s=1.0, speedup=4.0)


def test_rule_threshold_is_the_saving():
    # 1 MB -> 11 s to compile; saving = n * 1 ms * (1 - 1/4) = 0.75 ms per evaluation, so
    # the break-even is 11 / 0.75e-3 = 14 667 evaluations (closed form of the rule)
    args = {"name": "f", "source_bytes": 1e6, "vm_eval_s": 1e-3, "cost": COST}
    below = decide_compile(evaluations=14_000, **args)
    above = decide_compile(evaluations=15_000, **args)
    assert not below.compiled and above.compiled
    assert below.compile_s == pytest.approx(11.0)
    assert above.vm_s == pytest.approx(15.0) and above.compiled_s == pytest.approx(3.75)
    assert ">=" in below.reason and "<" in above.reason
    assert "not compiled" in below.message() and "compiled" in above.message()


def test_rule_scales_with_source_size():
    # the same run pays for a small source, not for a three times larger one (MB^2 model)
    args = {"name": "f", "evaluations": 1e5, "vm_eval_s": 1e-3, "cost": COST}
    assert decide_compile(source_bytes=2e6, **args).compiled  # 41 s < 75 s
    assert not decide_compile(source_bytes=3e6, **args).compiled  # 91 s >= 75 s


def test_short_run_is_not_compiled_and_says_why(tmp_path, monkeypatch):
    log = _fake_cc(tmp_path, monkeypatch)
    f = _function()
    g, ok, d = compile_if_it_pays(f, opt="-O1", evaluations=10, probe=([0.1, 0.2, 0.3],), cost=COST)
    assert g is f and not ok and not d.compiled
    assert not log.exists()  # the compiler was never started
    assert d.as_dict()["compiled"] is False and "predicted compile" in d.as_dict()["reason"]


def test_long_run_calls_the_compiler(tmp_path, monkeypatch):
    log = _fake_cc(tmp_path, monkeypatch)
    f = _function()
    # 1e12 evaluations: any measured VM time pays; the fake compiler fails, which the
    # decision reports (and compile.py remembers, tests/sim/test_compile.py)
    with pytest.warns(UserWarning):
        g, ok, d = compile_if_it_pays(
            f, opt="-O1", evaluations=1e12, probe=([0.1, 0.2, 0.3],), cost=COST
        )
    assert log.read_text().count("run") == 1
    assert g is f and not ok and not d.compiled and "not compiled after all" in d.reason


def test_always_and_no_compile(tmp_path, monkeypatch):
    log = _fake_cc(tmp_path, monkeypatch)
    monkeypatch.setenv("ACS_NO_COMPILE", "1")
    _, ok, d = compile_if_it_pays(_function(), opt="-O1", evaluations=1e12, probe=([0.0] * 3,))
    assert not ok and "ACS_NO_COMPILE" in d.reason and not log.exists()
    monkeypatch.delenv("ACS_NO_COMPILE")
    monkeypatch.setenv("ACS_COMPILE", "always")
    with pytest.warns(UserWarning):
        compile_if_it_pays(_function(), opt="-O1", evaluations=1, probe=([0.0] * 3,), cost=COST)
    assert log.read_text().count("run") == 1  # a one-evaluation run still compiled


def test_cached_library_is_used_without_a_decision(tmp_path, monkeypatch):
    import shutil

    if shutil.which("gcc") is None and shutil.which("cc") is None:
        pytest.skip("no C compiler")
    monkeypatch.setenv("ACS_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setenv("ACS_COMPILE", "always")
    f = _function()
    _, ok, _ = compile_if_it_pays(f, opt="-O1", evaluations=1, probe=([0.1, 0.2, 0.3],))
    assert ok
    monkeypatch.delenv("ACS_COMPILE")
    g, ok, d = compile_if_it_pays(f, opt="-O1", evaluations=1, probe=([0.1, 0.2, 0.3],))
    assert ok and d.compiled and "compiled earlier" in d.reason
    x = [0.1, 0.2, 0.3]
    # compiled C and casadi's VM: same IEEE operations (no fast-math) -> equal to round-off
    np.testing.assert_allclose(np.array(g(x)), np.array(f(x)), rtol=1e-15, atol=0)


def test_compiler_time_limit_is_the_saving(tmp_path, monkeypatch):
    import acs.sim.compile as comp

    _fake_cc(tmp_path, monkeypatch)
    seen = {}

    def fake_compile(f, src, key, *, cc, opt, max_timeout_s):  # noqa: ANN001
        seen["limit"] = max_timeout_s
        return f, False

    monkeypatch.setattr(comp, "_compile_source", fake_compile)
    monkeypatch.setattr(comp, "vm_eval_seconds", lambda f, args: 1e-3)
    # 1e6 evaluations of 1 ms: VM 1000 s, compiled 250 s, saving 750 s; the compiler may
    # take twice the saving (wall time on a loaded machine), no more
    compile_if_it_pays(_function(), opt="-O1", evaluations=1e6, probe=([0.0] * 3,), cost=COST)
    assert seen["limit"] == pytest.approx(1500.0)
