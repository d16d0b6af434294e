"""Compilation that pays (acs.sim.compile): process-group kill on timeout, size-aware skip,
failures reported as warnings and remembered in the cache.

The slow compiler is a shell script on ``$CC`` that records each invocation, starts a child
(as ``gcc`` starts ``cc1``) and sleeps: the test proves the child dies with the driver when
the time limit is hit, and that the failure is not paid again on the next call.
"""

from __future__ import annotations

import os
import shutil
import stat
import time
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from acs.errors import AcsInputError
from acs.sim.compile import CompileLimits, CompileWarning, compile_function

SLOW_CC = """#!/bin/sh
echo run >> "{log}"
sleep 300 &
echo $! > "{child}"
sleep 300
"""

FAILING_CC = """#!/bin/sh
echo run >> "{log}"
echo "f.c:1:1: error: this compiler always fails" >&2
exit 1
"""


def _function(name: str = "acs_test_f") -> ca.Function:
    x = ca.SX.sym("x", 3)
    return ca.Function(name, [x], [ca.sin(x) * x[0] + ca.dot(x, x)])


def _script(tmp_path: Path, body: str) -> Path:
    cc = tmp_path / "fake-cc"
    cc.write_text(body.format(log=tmp_path / "cc.log", child=tmp_path / "child.pid"))
    cc.chmod(cc.stat().st_mode | stat.S_IXUSR)
    return cc


def _runs(tmp_path: Path) -> int:
    log = tmp_path / "cc.log"
    return len(log.read_text().splitlines()) if log.exists() else 0


def _dead(pid: int, *, within_s: float = 10.0) -> bool:
    """The process is gone or a zombie (its parent died; init may not reap at once)."""
    t_end = time.monotonic() + within_s
    while True:
        try:
            with open(f"/proc/{pid}/stat") as fh:
                state = fh.read().rsplit(")", 1)[1].split()[0]
        except FileNotFoundError:
            return True
        if state in ("Z", "X"):
            return True
        if time.monotonic() > t_end:
            return False
        time.sleep(0.05)


@pytest.fixture
def env(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("ACS_CACHE_DIR", str(tmp_path / "cache"))
    for k in ("ACS_NO_COMPILE", "ACS_COMPILE_RETRY", "ACS_COMPILE_MAX_MB", "ACS_COMPILE_TIMEOUT_S"):
        monkeypatch.delenv(k, raising=False)
    return tmp_path


def _evaluates_like_original(g: ca.Function) -> None:
    x0 = np.array([0.3, -1.2, 2.0])
    ref = np.sin(x0) * x0[0] + x0 @ x0  # closed form of _function
    np.testing.assert_allclose(np.array(g(x0)).ravel(), ref, rtol=1e-15, atol=0)


@pytest.mark.skipif(os.name != "posix", reason="process groups are POSIX")
def test_timeout_kills_the_compiler_group_and_is_remembered(
    env: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("CC", str(_script(env, SLOW_CC)))
    monkeypatch.setenv("ACS_COMPILE_TIMEOUT_S", "1")
    f = _function()
    t0 = time.monotonic()
    with pytest.warns(CompileWarning, match="timed out after 1 s"):
        g, compiled = compile_function(f)
    assert time.monotonic() - t0 < 30.0  # not the script's 300 s (generous: loaded machine)
    assert not compiled and g is f
    child = int((env / "child.pid").read_text())
    assert _dead(child), f"the compiler's child {child} survived the timeout"
    assert _runs(env) == 1
    markers = list((env / "cache").glob("acs_test_f_*.failed.json"))
    assert len(markers) == 1
    # the next run does not pay the compiler again, and still evaluates correctly
    with pytest.warns(CompileWarning, match="failed before"):
        g2, compiled2 = compile_function(f)
    assert not compiled2 and _runs(env) == 1
    _evaluates_like_original(g2)
    # a larger time limit is a reason to try again
    monkeypatch.setenv("ACS_COMPILE_TIMEOUT_S", "1.5")
    with pytest.warns(CompileWarning, match="timed out after 1.5 s"):
        compile_function(f)
    assert _runs(env) == 2
    assert _dead(int((env / "child.pid").read_text()))


def test_compiler_error_is_a_warning_remembered_until_retry(
    env: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("CC", str(_script(env, FAILING_CC)))
    f = _function()
    with pytest.warns(CompileWarning, match="always fails"):
        g, compiled = compile_function(f)
    assert not compiled and _runs(env) == 1
    with pytest.warns(CompileWarning, match="failed before"):
        compile_function(f)
    assert _runs(env) == 1
    monkeypatch.setenv("ACS_COMPILE_RETRY", "1")
    with pytest.warns(CompileWarning, match="always fails"):
        compile_function(f)
    assert _runs(env) == 2
    # another function (another source) is not affected by this one's record
    monkeypatch.delenv("ACS_COMPILE_RETRY")
    with pytest.warns(CompileWarning, match="always fails"):
        compile_function(_function("acs_test_other"))
    assert _runs(env) == 3


def test_huge_source_is_not_compiled(env: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("CC", str(_script(env, FAILING_CC)))
    monkeypatch.setenv("ACS_COMPILE_MAX_MB", "1e-6")  # 1 byte: every source is "huge"
    f = _function()
    with pytest.warns(CompileWarning, match="exceeds ACS_COMPILE_MAX_MB"):
        g, compiled = compile_function(f)
    assert not compiled and g is f
    assert _runs(env) == 0  # the compiler was never started


@pytest.mark.parametrize("var", ["ACS_COMPILE_MAX_MB", "ACS_COMPILE_TIMEOUT_S"])
@pytest.mark.parametrize("value", ["abc", "-1", "nan", "0"])
def test_bad_limit_names_the_variable(
    monkeypatch: pytest.MonkeyPatch, var: str, value: str
) -> None:
    monkeypatch.setenv(var, value)
    with pytest.raises(AcsInputError, match=f"{var} must be a number > 0, got '{value}'"):
        CompileLimits.for_source(1000)


def test_time_limit_grows_with_the_source(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("ACS_COMPILE_TIMEOUT_S", raising=False)
    small = CompileLimits.for_source(10_000).timeout_s
    big = CompileLimits.for_source(5_000_000).timeout_s
    huge = CompileLimits.for_source(10**9).timeout_s
    assert small < big < huge == 600.0


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_real_compiler_still_compiles_and_caches(
    env: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("CC", "gcc")
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", CompileWarning)
        g, compiled = compile_function(_function())
    assert compiled
    _evaluates_like_original(g)
    assert list((env / "cache").glob("acs_test_f_*.so"))
    assert not list((env / "cache").glob("*.failed.json"))
