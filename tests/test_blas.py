"""acs.blas: one thread in every loaded BLAS inside the block, casadi's own OpenBLAS too."""

from __future__ import annotations

import casadi as ca
import numpy as np
import threadpoolctl

from acs.blas import single_threaded


def _blas() -> dict[str, int]:
    return {
        i["filepath"]: i["num_threads"]
        for i in threadpoolctl.threadpool_info()
        if i["user_api"] == "blas"
    }


def test_casadi_openblas_is_limited_too() -> None:
    """casadi loads ``libcasadi-tp-openblas`` for its LAPACK solvers; its thread spun beside
    every open-loop simulation (3.2 CPU-s for 1.6 s of wall time, measured) because
    threadpoolctl did not know its file name."""
    A = ca.MX.sym("A", 3, 3)
    b = ca.MX.sym("b", 3)
    f = ca.Function("f", [A, b], [ca.solve(A, b, "lapacklu")])
    x = np.asarray(f(np.eye(3) * 2.0, np.ones(3))).ravel()
    np.testing.assert_array_equal(x, 0.5)  # the plugin ran (exact: 1 / 2)
    before = _blas()
    assert any("casadi" in p for p in before), before
    with single_threaded():
        inside = _blas()
    assert inside.keys() == before.keys() and set(inside.values()) == {1}
    assert _blas() == before
