"""acs.forked: a forked child's value comes back with its exact bits, its exception is
re-raised, an unsendable value is computed serially, ACS_PARALLEL=0 never forks; acs.blas:
the thread count is 1 inside single_threaded and restored outside."""

from __future__ import annotations

import marshal
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from acs.analysis import LoopPoint
from acs.blas import single_threaded
from acs.errors import AcsInputError
from acs.forked import _decode, _encode, fork_call, parallel_available
from acs.review.review import StabilityCheck


def _value() -> dict:
    rng = np.random.default_rng(3)
    return {
        "pid": os.getpid(),
        "a": rng.standard_normal((4, 3)) + 1j * rng.standard_normal((4, 3)),
        "check": StabilityCheck(id="x", plant="p", passed=True, message="m"),
        "t": (1, 2.5, "s", None, Path("/tmp/x"), np.float64(0.1), LoopPoint.INPUT, [True]),
    }


def _same(a: object, b: object) -> None:
    assert type(a) is type(b)
    if isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape
        assert a.tobytes() == b.tobytes()  # exact bits
    elif isinstance(a, dict):
        assert a.keys() == b.keys()
        for k in a:
            _same(a[k], b[k])
    elif isinstance(a, tuple | list):
        assert len(a) == len(b)
        for x, y in zip(a, b, strict=True):
            _same(x, y)
    else:
        assert a == b


def test_codec_round_trip_is_exact() -> None:
    v = _value()
    _same(_decode(marshal.loads(marshal.dumps(_encode(v)))), v)


def test_child_value_is_the_serial_value() -> None:
    if not parallel_available():
        pytest.skip("no fork here")
    got = fork_call(_value).result()
    want = _value()
    assert got["pid"] != want["pid"]  # it did run in another process
    got["pid"] = want["pid"]
    _same(got, want)


def test_child_exception_is_raised_in_the_parent() -> None:
    def bad() -> None:
        raise AcsInputError("broken field", where="f.toml")

    with pytest.raises(AcsInputError, match="broken field") as info:
        fork_call(bad).result()
    assert info.value.where == "f.toml"


@dataclass
class _Foreign:  # not an acs class: may not cross
    x: int


def test_unsendable_value_is_computed_here() -> None:
    got = fork_call(lambda: (_Foreign(1), os.getpid())).result()
    assert got == (_Foreign(1), os.getpid())


def test_no_fork_when_disabled(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ACS_PARALLEL", "0")
    assert not parallel_available()
    assert fork_call(os.getpid).result() == os.getpid()


def test_single_threaded_sets_and_restores(monkeypatch) -> None:  # noqa: ANN001
    import threadpoolctl

    def counts() -> list[int]:
        return [
            i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"
        ]

    before = counts()
    assert before, "no BLAS library found by threadpoolctl"
    with single_threaded():
        assert counts() == [1] * len(before)
        with single_threaded():
            assert counts() == [1] * len(before)
        assert counts() == [1] * len(before)
    assert counts() == before
    monkeypatch.setenv("ACS_SINGLE_BLAS", "0")
    with single_threaded():
        assert counts() == before
