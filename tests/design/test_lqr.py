"""LQR: closed forms, python-control, Riccati residuals, bad weights, Bryson."""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest
import scipy.linalg as sla

from acs.design.errors import DesignError
from acs.design.riccati import bryson, check_weight, dlqr, is_stable, lqr
from acs.errors import AcsInputError, AcsNumericalError


@pytest.mark.parametrize(
    ("a", "b", "q", "r"), [(0.0, 1.0, 1.0, 1.0), (-2.0, 0.5, 3.0, 0.1), (1.5, 2.0, 0.2, 4.0)]
)
def test_scalar_continuous_closed_form(a: float, b: float, q: float, r: float) -> None:
    res = lqr([[a]], [[b]], [[q]], [[r]])
    S = r * (a + math.sqrt(a * a + b * b * q / r)) / (b * b)
    assert res.S[0, 0] == pytest.approx(S, rel=1e-12)
    assert res.K[0, 0] == pytest.approx(b * S / r, rel=1e-12)
    assert res.poles[0].real == pytest.approx(-math.sqrt(a * a + b * b * q / r), rel=1e-12)
    assert res.residual < 1e-14


@pytest.mark.parametrize(
    ("a", "b", "q", "r"), [(1.0, 1.0, 1.0, 1.0), (0.5, 0.2, 3.0, 0.1), (1.2, 2.0, 0.2, 4.0)]
)
def test_scalar_discrete_closed_form(a: float, b: float, q: float, r: float) -> None:
    res = dlqr([[a]], [[b]], [[q]], [[r]])
    c = r * (1 - a * a) - q * b * b
    S = (-c + math.sqrt(c * c + 4 * b * b * q * r)) / (2 * b * b)
    assert res.S[0, 0] == pytest.approx(S, rel=1e-12)
    assert res.K[0, 0] == pytest.approx(a * b * S / (r + b * b * S), rel=1e-12)
    assert abs(res.poles[0]) < 1 and res.residual < 1e-14


@pytest.mark.parametrize(("q1", "q2", "r"), [(1.0, 0.0, 1.0), (4.0, 1.0, 0.5), (1e4, 1e2, 1.0)])
def test_double_integrator_closed_form(q1: float, q2: float, r: float) -> None:
    res = lqr([[0, 1], [0, 0]], [[0], [1]], np.diag([q1, q2]), [[r]])
    k1 = math.sqrt(q1 / r)
    k2 = math.sqrt(q2 / r + 2 * k1)
    assert res.K == pytest.approx(np.array([[k1, k2]]), rel=1e-12)
    assert is_stable(res.poles, discrete=False)


def _random_system(seed: int, n: int, m: int) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n))
    B = rng.normal(size=(n, m))
    L = rng.normal(size=(n, n))
    Q = L @ L.T + 0.1 * np.eye(n)
    M = rng.normal(size=(m, m))
    R = M @ M.T + 0.5 * np.eye(m)
    N = 0.1 * rng.normal(size=(n, m))
    return A, B, Q, R, N


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_matches_python_control(seed: int) -> None:
    A, B, Q, R, N = _random_system(seed, 6, 2)
    res = lqr(A, B, Q, R, N=N)
    K, S, E = ct.lqr(A, B, Q, R, N)
    # Same Schur-method solver underneath; differences are rounding (1e-9 relative).
    assert res.K == pytest.approx(K, rel=1e-9, abs=1e-12)
    assert res.S == pytest.approx(S, rel=1e-9, abs=1e-12)
    assert is_stable(res.poles, discrete=False) and res.residual < 1e-12
    Ad = sla.expm(0.1 * A)
    resd = dlqr(Ad, 0.1 * B, Q, R, N=N)
    Kd, Sd, Ed = ct.dlqr(Ad, 0.1 * B, Q, R, N)
    assert resd.K == pytest.approx(Kd, rel=1e-8, abs=1e-12)
    assert resd.S == pytest.approx(Sd, rel=1e-8, abs=1e-12)
    assert is_stable(resd.poles, discrete=True) and resd.residual < 1e-12


def test_riccati_residual_independently(seed_plant) -> None:  # noqa: ANN001
    """DARE residual from scratch on the sampled seed plant (badly scaled, lightly damped)."""
    from acs.design.synthesis_model import TORQUE, sample

    sp = sample(seed_plant, dt=0.1)
    n = sp.n
    Q = np.diag(np.r_[np.full(3, 1e4), np.full(3, 1e6), np.full(n - 6, 1.0)])
    R = np.diag([25.0] * 3)
    res = dlqr(sp.Phi, sp.G0, Q, R)
    A, B, S = sp.Phi, sp.G0, res.S
    lhs = A.T @ S @ A - S - A.T @ S @ B @ np.linalg.solve(R + B.T @ S @ B, B.T @ S @ A) + Q
    assert np.linalg.norm(lhs) / np.linalg.norm(S) < 1e-10
    assert np.max(np.abs(res.poles)) < 1.0
    assert TORQUE == ("T_x", "T_y", "T_z")


@pytest.mark.parametrize(
    ("Q", "R", "match"),
    [
        (np.diag([1.0, -1.0]), [[1.0]], "Q must be positive semi-definite"),
        (np.eye(2), [[0.0]], "R must be positive definite"),
        (np.eye(2), [[-1.0]], "R must be positive definite"),
        ([[1.0, 2.0], [0.0, 1.0]], [[1.0]], "Q must be symmetric"),
        (np.eye(3), [[1.0]], "Q must be 2 x 2"),
        (np.eye(2), [[np.nan]], "R must be finite"),
    ],
)
def test_bad_weights(Q, R, match: str) -> None:  # noqa: ANN001
    with pytest.raises(DesignError, match=match):
        lqr([[0, 1], [0, 0]], [[0], [1]], Q, R)
    with pytest.raises(DesignError, match=match):
        dlqr([[1, 0.1], [0, 1]], [[0], [0.1]], Q, R)


def test_unstabilisable_is_a_numerical_failure() -> None:
    """No stabilising Riccati solution: a numerical failure (exit 1), not bad input (the
    weights were checked; tests/design/test_riccati_failure.py: what stays an input error)."""
    for solve, A in ((lqr, [[1.0, 0.0], [0.0, -1.0]]), (dlqr, [[1.1, 0.0], [0.0, 0.5]])):
        with pytest.raises(AcsNumericalError, match="stabilis") as exc:
            solve(A, [[0.0], [1.0]], np.eye(2), [[1.0]])
        assert not isinstance(exc.value, AcsInputError)


def test_bryson() -> None:
    Q, R = bryson([0.1, 2.0, math.inf], [0.5])
    assert np.diag(Q) == pytest.approx([100.0, 0.25, 0.0])
    assert R[0, 0] == pytest.approx(4.0)
    with pytest.raises(DesignError, match="Bryson maxima must be > 0"):
        bryson([0.0], [1.0])
    with pytest.raises(DesignError, match="inputs finite"):
        bryson([1.0], [math.inf])
    assert check_weight([1.0, 2.0], "Q", size=2, definite=True) == pytest.approx(np.diag([1, 2]))
