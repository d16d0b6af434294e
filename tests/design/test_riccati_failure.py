"""A Riccati equation without a stabilising solution is a numerical failure (exit 1), not
bad input (exit 2): the weights were checked, the plant is what it is (issue 11.6). The
solver-level split is in tests/design/test_lqr.py; here, what stays an input error."""

from __future__ import annotations

import numpy as np
import pytest

from acs.design.errors import DesignError
from acs.design.riccati import lqr

# An unstable mode the input cannot reach: (A, B) is not stabilisable.
A = np.diag([1.0, -1.0])
Q, R = np.eye(2), np.eye(1)


def test_bad_weights_stay_input_errors() -> None:
    with pytest.raises(DesignError, match="R must be positive definite"):
        lqr(A, np.array([[0.0], [1.0]]), Q, -np.eye(1))


def test_stabilisable_case_still_solves() -> None:
    # the same plant with the unstable mode reachable: the closed loop is stable
    res = lqr(A, np.array([[1.0], [1.0]]), Q, R)
    assert np.all(res.poles.real < 0)
