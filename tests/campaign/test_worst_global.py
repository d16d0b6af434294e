"""The worst-case search's global phase (differential evolution) against a closed-form
narrow interior minimum that corners and local searches miss; its result the same
in-process, through a map that evaluates in another order and on a real 2-worker
LocalCluster; periodic parameters."""

from __future__ import annotations

import math

import cloudpickle
import numpy as np
import pytest
from scipy import optimize

from acs.campaign.engine import Engine, Task, run_points
from acs.campaign.worst import GlobalSearch, box_corners, periodic_parameters, worst_case
from tests.campaign import synthetic

cloudpickle.register_pickle_by_value(synthetic)

D = 4
BOX = np.array([[0.0, 1.0]] * D)
C = np.array(synthetic.CENTRE)
S, K = synthetic.WIDTH, synthetic.SLOPE


def _minimum():
    """Semi-closed form: inside the dip the worst has x2 = x3 = 0 (scale 3), and
    grad dip = 0 at u = C - t (K, K) with t = S^2 exp(t^2 |(K, K)|^2 / 2 S^2) (the Gaussian's
    gradient balancing the trend's), one scalar root (brentq, to 1e-15)."""
    kk = 2 * K**2
    t = optimize.brentq(lambda t: t - S**2 * math.exp(t * t * kk / (2 * S**2)), 0, 10 * S**2,
                        xtol=1e-15)  # fmt: skip
    u = C - t * np.array([K, K])
    return np.array([*u, 0.0, 0.0]), 3.0 * synthetic.dip(u)


X_STAR, F_STAR = _minimum()

# "Monte Carlo samples" that miss the dip (none within 4 widths of it), as the campaign's
# worst samples would be
_rng = np.random.default_rng(3)
STARTS = [s for s in _rng.uniform(size=(50, D)) if np.linalg.norm(s[:2] - C) > 4 * S][:3]


def f(x):
    return synthetic.well(list(x))


def test_the_minimum():
    # brute force around it (a grid of step S/10 in the plane, x2 = x3 = 0): nothing lower,
    # and the best grid point within the grid's resolution; outside the dip the function is
    # >= 0.2 (trend, scale >= 1), the corners' best
    g = np.linspace(-S, S, 21)
    vals = [f([X_STAR[0] + a, X_STAR[1] + b, 0.0, 0.0]) for a in g for b in g]
    assert min(vals) >= F_STAR - 1e-12 and min(vals) < F_STAR + 1e-3
    assert F_STAR < -2.0
    assert min(f(c) for c in box_corners(BOX)) == pytest.approx(0.2, abs=1e-12)


def test_corners_and_local_search_miss_the_well():
    w = worst_case(f, BOX, starts=STARTS, max_evaluations=400)
    assert w.value >= 0.0  # stuck on the trend (its corner, 0.2): the dip is not found


def test_the_global_phase_finds_the_well():
    g = GlobalSearch(evaluations=600, seed=11)
    w = worst_case(f, BOX, starts=STARTS, max_evaluations=400, global_search=g)
    # the polish from the global phase's best converges in the dip (smooth): Powell's xtol
    # 1e-9 on the unit box, so the point to 1e-5 and the value (quadratic near its
    # minimum, curvature ~ 1/S^2) to 1e-8
    assert w.value == pytest.approx(F_STAR, abs=1e-8)
    assert np.allclose(w.x, X_STAR, atol=1e-5)
    assert w.global_evaluations == 600
    assert w.origin == "local from global"


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_the_global_phase_finds_the_well_for_other_seeds(seed):
    # not one lucky seed: the dip (~1 % of the box) is found from every one of these
    g = GlobalSearch(evaluations=600, seed=seed)
    w = worst_case(f, BOX, starts=STARTS, max_evaluations=400, global_search=g)
    assert w.value == pytest.approx(F_STAR, abs=1e-8)


def _reversed_map(xs):
    """Evaluates the batch last point first, returns the values in the batch's order."""
    out = {}
    for k in reversed(range(len(xs))):
        out[k] = f(xs[k])
    return [out[k] for k in range(len(xs))]


def test_the_same_result_in_process_in_another_order_and_on_two_workers():
    g = GlobalSearch(evaluations=200, population=20, seed=(7, 3))
    kw = {"starts": STARTS, "max_evaluations": 100, "global_search": g}
    here = worst_case(f, BOX, **kw)
    other = worst_case(f, BOX, evaluate_many=_reversed_map, **kw)
    task = Task(make=synthetic.make_well, names=tuple(f"x{j}" for j in range(D)))
    batches = []

    def on_cluster(xs):
        batches.append(len(xs))
        return [r["values"]["q"] for r in run_points(engine, task, xs)]

    # a real dask.distributed.LocalCluster of 2 worker processes
    with Engine(workers=2) as engine:
        there = worst_case(f, BOX, evaluate_many=on_cluster, **kw)
    # the generations went to the cluster as whole populations (the first one seeded)
    assert batches[0] == 20 and sum(batches) == 200 and len(batches) == 10
    for w in (other, there):
        assert np.array_equal(w.x, here.x) and w.value == here.value
        assert (w.origin, w.evaluations) == (here.origin, here.evaluations)


def test_an_unstable_point_stops_the_global_phase():
    def g(x):
        return -math.inf if np.linalg.norm(np.asarray(x[:2]) - C) < 2 * S else f(x)

    w = worst_case(g, BOX, starts=STARTS, global_search=GlobalSearch(evaluations=800, seed=11))
    assert w.value == -math.inf and np.linalg.norm(w.x[:2] - C) < 2 * S
    assert w.global_evaluations < 800  # it stopped at the generation that found it


def test_periodic_parameters():
    names = ("hinges.angle_deg", "hinge.wing.angle_deg", "delay_s", "x_deg")
    b = np.array([[-180.0, 180.0], [0.0, 90.0], [0.0, 360.0], [10.0, 370.0]])
    assert periodic_parameters(names, b) == [True, False, False, True]
    # a periodic parameter's two bounds are one point: its corners are not doubled
    cs = box_corners(b[:2], [True, False])
    assert [tuple(c) for c in cs] == [(-180.0, 0.0), (-180.0, 90.0)]


def test_the_local_search_wraps_a_periodic_parameter():
    # f(theta) = -cos(theta - 170 deg) over [-180, 180]: its minimum at 170 deg, reached
    # from -175 deg across the seam (5 + 15 = 20 deg away) when the angle wraps
    def h(x):
        return -math.cos(math.radians(x[0] - 170.0)) + 0.0 * x[1]

    box = np.array([[-180.0, 180.0], [0.0, 1.0]])
    w = worst_case(
        h, box, starts=[np.array([-175.0, 0.5])], corners=False, periodic=[True, False],
        max_evaluations=200,
    )  # fmt: skip
    # xtol 1e-9 on the unit box: 1e-6 deg is loose
    assert w.x[0] == pytest.approx(170.0, abs=1e-3)
    assert w.value == pytest.approx(-1.0, abs=1e-9)
