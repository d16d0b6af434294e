"""Worst-case search against a rigid-body PD loop with a closed-form worst corner."""

from __future__ import annotations

import math

import numpy as np
import pytest

from acs.campaign.worst import box_corners, worst_case

KP, KD = 4.0, 40.0  # N m/rad, N m s/rad: omega_n ~ 0.1 rad/s on J ~ 400 kg m^2


def phase_margin(J: float, tau: float) -> float:
    """Closed form of L(s) = (KP + KD s) e^{-s tau} / (J s^2): the crossover solves
    J^2 w^4 = KD^2 w^2 + KP^2, PM = atan(KD w / KP) - w tau (rad)."""
    w2 = (KD**2 + math.sqrt(KD**4 + 4 * J**2 * KP**2)) / (2 * J**2)
    w = math.sqrt(w2)
    return math.atan(KD * w / KP) - w * tau


BOX = np.array([[300.0, 500.0], [0.01, 0.4]])


def test_the_closed_form_worst_is_a_corner():
    # PM falls with tau (-w) and with J (dPM/dw = KD KP/(KP^2 + KD^2 w^2) - tau > 0 on the
    # box and w falls with J): brute force on a fine grid agrees the minimum is (J_max, tau_max)
    Js, taus = np.linspace(*BOX[0], 201), np.linspace(*BOX[1], 201)
    grid = np.array([[phase_margin(j, t) for t in taus] for j in Js])
    i, k = np.unravel_index(np.argmin(grid), grid.shape)
    assert (i, k) == (200, 200)


@pytest.mark.parametrize("corners", [True, False])
def test_worst_case_finds_the_corner(corners):
    f = lambda x: phase_margin(x[0], x[1])  # noqa: E731
    exact = phase_margin(BOX[0, 1], BOX[1, 1])
    # from interior starts only (corners=False): the bounded local search must walk there
    starts = [np.array([350.0, 0.1]), np.array([420.0, 0.3])]
    w = worst_case(f, BOX, starts=starts, corners=corners, max_evaluations=400)
    # 1e-6 relative: the bar; Powell's xtol 1e-9 on the unit box is far tighter
    assert w.value == pytest.approx(exact, rel=1e-6)
    assert np.allclose(w.x, BOX[:, 1], rtol=1e-6)


def test_a_raising_point_is_the_worst():
    def f(x):
        if x[0] > 0.9 and x[1] > 0.9:
            raise RuntimeError("unstable")
        return float(x[0] + x[1])

    w = worst_case(f, np.array([[0.0, 1.0], [0.0, 1.0]]), corners=True)
    assert w.value == -math.inf and np.array_equal(w.x, [1.0, 1.0])


def test_box_corners_order():
    assert [tuple(c) for c in box_corners(np.array([[0, 1], [2, 3]]))] == [
        (0, 2), (0, 3), (1, 2), (1, 3)
    ]  # fmt: skip


def test_sensitivity_corner():
    from acs.campaign.worst import sensitivity_corner

    b = np.array([[0.0, 1.0], [10.0, 20.0], [-1.0, 1.0]])
    # q rises with p0 (to its low bound), falls with p1 (to its high bound), p2 weak (kept)
    x = sensitivity_corner(np.array([0.5, 15.0, 0.3]), b, [0.9, -0.5, 0.05])
    assert np.array_equal(x, [0.0, 20.0, 0.3])
    # on the closed-form PD loop the correlations of a few samples point at the worst corner
    rng = np.random.default_rng(0)
    X = BOX[:, 0] + (BOX[:, 1] - BOX[:, 0]) * rng.uniform(size=(30, 2))
    y = [phase_margin(*x) for x in X]
    from acs.campaign.statistics import spearman

    rho = [spearman(X[:, j], y) for j in range(2)]
    assert np.array_equal(sensitivity_corner(X[0], BOX, rho), BOX[:, 1])
