"""Distributions, samplers and physical perturbations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats
from scipy.spatial.transform import Rotation

from acs.campaign.distributions import (
    Choice,
    LogUniform,
    Normal,
    Sampler,
    Uniform,
    sample_rng,
    to_values,
    unit_design,
)
from acs.campaign.perturb import actuator_matrix, physical_inertia, sensor_matrices
from acs.errors import AcsInputError


def test_sample_rng_is_the_spawned_child():
    # the k-th child of SeedSequence.spawn, without spawning k siblings (oracle: spawn)
    kids = np.random.SeedSequence(42).spawn(10)
    for k in (0, 3, 9):
        a = np.random.default_rng(kids[k]).random(5)
        assert np.array_equal(a, sample_rng(42, k).random(5))


def test_monte_carlo_rows_do_not_depend_on_the_sample_count():
    a = unit_design(Sampler.MONTE_CARLO, 50, 3, seed=7)
    b = unit_design(Sampler.MONTE_CARLO, 10, 3, seed=7)
    c = unit_design(Sampler.MONTE_CARLO, 50, 3, seed=7, indices=range(20, 30))
    assert np.array_equal(a[:10], b) and np.array_equal(a[20:30], c)


def test_sobol_prefix_and_lhs_stratification():
    s64 = unit_design(Sampler.SOBOL, 64, 2, seed=1)
    s40 = unit_design(Sampler.SOBOL, 40, 2, seed=1)
    assert np.array_equal(s64[:40], s40)
    # Latin hypercube: exactly one point in each of the n strata of every column
    n = 37
    lhs = unit_design(Sampler.LATIN_HYPERCUBE, n, 4, seed=3)
    for j in range(4):
        assert np.array_equal(np.sort(np.floor(lhs[:, j] * n)), np.arange(n))


def test_corners_enumerate_the_box():
    d = (Uniform(low=1.0, high=2.0), Normal(mean=0.0, std=1.0), Choice(values=(3.0, 1.0, 2.0)))
    u = unit_design(Sampler.CORNERS, 0, 3, seed=0)
    v = to_values(d, u, corners=True)
    assert v.shape == (8, 3)
    assert {tuple(r) for r in v} == {
        (a, b, c) for a in (1.0, 2.0) for b in (-3.0, 3.0) for c in (1.0, 3.0)
    }


@pytest.mark.parametrize(
    ("dist", "ref"),
    [
        (Uniform(low=-2.0, high=5.0), stats.uniform(loc=-2.0, scale=7.0)),
        (Normal(mean=1.0, std=0.5), stats.norm(loc=1.0, scale=0.5)),
        (
            Normal(mean=1.0, std=0.5, low=0.6, high=2.0),
            stats.truncnorm(-0.8, 2.0, loc=1.0, scale=0.5),
        ),
        (LogUniform(low=0.5, high=2.0), stats.loguniform(0.5, 2.0)),
    ],
)
def test_ppf_against_scipy(dist, ref):
    # oracle: scipy.stats' own inverse CDFs; 1e-12 relative (double-precision quantiles,
    # the truncated normal through a different route)
    u = np.linspace(0.001, 0.999, 57)
    assert np.allclose(dist.ppf(u), ref.ppf(u), rtol=1e-12, atol=1e-12)


def test_choice_is_uniform_over_values():
    c = Choice(values=(1.0, 2.0, 5.0))
    x = c.ppf(np.random.default_rng(0).random(30000))
    counts = np.array([(x == v).sum() for v in (1.0, 2.0, 5.0)])
    # chi-square goodness of fit at 1e-3: fails one run in a thousand by chance at most,
    # with a fixed seed it is deterministic
    assert stats.chisquare(counts).pvalue > 1e-3


def test_bad_distribution_parameters():
    with pytest.raises(AcsInputError, match="low must be <= high"):
        Uniform(low=2.0, high=1.0)
    with pytest.raises(AcsInputError, match="std must be > 0"):
        Normal(mean=0.0, std=0.0)
    with pytest.raises(AcsInputError, match="0 < low"):
        LogUniform(low=0.0, high=1.0)


def test_1e5_sampled_inertias_are_physical():
    # wide perturbations (factors 0.2..5, any rotation) of a strongly non-spherical bus:
    # every one symmetric, positive definite and obeying the triangle inequality (oracle:
    # the eigenvalues of each tensor, independent of the second-moment construction)
    rng = np.random.default_rng(123)
    J0 = np.array([[300.0, -12.0, 5.0], [-12.0, 260.0, 8.0], [5.0, 8.0, 520.0]])
    n = 100_000
    scale = np.exp(rng.uniform(np.log(0.2), np.log(5.0), n))
    c = np.exp(rng.uniform(np.log(0.2), np.log(5.0), (n, 3)))
    R = Rotation.from_rotvec(rng.normal(size=(n, 3)) * 2.0).as_matrix()
    J = physical_inertia(J0, scale=scale, second_moment_scale=c, rotation=R)
    assert J.shape == (n, 3, 3)
    assert np.array_equal(J, np.swapaxes(J, 1, 2))
    e = np.linalg.eigvalsh(J)  # ascending
    assert np.all(e[:, 0] > 0.0)
    # triangle inequality J1 + J2 >= J3; 1e-12 relative slack for the eigen-solver's rounding
    assert np.all(e[:, 0] + e[:, 1] >= e[:, 2] * (1.0 - 1e-12))
    # the batch is the scalar function applied sample by sample
    for k in (0, 777, n - 1):
        one = physical_inertia(J0, scale=scale[k], second_moment_scale=c[k], rotation=R[k])
        assert np.allclose(one, J[k], rtol=1e-15, atol=1e-12)


def test_inertia_perturbation_identities():
    J0 = np.diag([100.0, 200.0, 250.0])
    # identity factors: J unchanged (to rounding)
    assert np.allclose(physical_inertia(J0), J0, rtol=1e-15, atol=1e-12)
    # a factor on the whole tensor
    assert np.allclose(physical_inertia(J0, scale=1.05), 1.05 * J0, rtol=1e-14)
    # second-moment factors: Sigma = diag(175, 75, 25); c_x = 1.1 moves J_yy and J_zz by
    # 0.1 * 175 (hand computation), J_xx unchanged
    J = physical_inertia(J0, second_moment_scale=[1.1, 1.0, 1.0])
    assert np.allclose(np.diag(J), [100.0, 217.5, 267.5], rtol=1e-14)
    # a rotation: R J R^T
    a = 0.3
    R = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    assert np.allclose(physical_inertia(J0, rotation=R), R @ J0 @ R.T, rtol=1e-13, atol=1e-12)


def test_actuator_and_sensor_matrices():
    v = {"actuator.torque_scale": 0.9, "actuator.torque_scale.y": 1.1}
    assert np.allclose(actuator_matrix(v), np.diag([0.9, 0.99, 0.9]), rtol=1e-15)
    v = {"sensor.misalignment_deg.z": 1.0, "sensor.rate_scale": 1.02}
    St, Sw = sensor_matrices(v)
    a = math.radians(1.0)
    Rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    assert np.allclose(St, Rz.T, atol=1e-15) and np.allclose(Sw, 1.02 * Rz.T, atol=1e-15)
