"""The default plant frequency response (:func:`acs.analysis.plant_response`): the second-order
solve wherever it applies, checked against a direct dense solve ``C (jwI - A)^-1 B`` of the
first-order model at the same points, with its accuracy bound."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from acs.analysis import ModalResponse, SecondOrderResponse, frequency_response, plant_response
from acs.analysis.freqresp import ATTITUDES, TORQUES, select_channels
from acs.model.fe import BeamSpec, generate
from acs.model.linearise import Method
from acs.model.spec import Appendage, AppendageKind, Bus, Spacecraft
from acs.model.truncated_model import linear_model

EPS = np.finfo(float).eps


@functools.cache
def boom_plant(n_modes: int):
    """500 kg bus + 10 m FE boom (acs's generator), as tests/benchmarks/bench_freqresp.py."""
    spec = BeamSpec(
        length=10.0,
        n_elements=120,
        mass_per_length=2.0,
        EI_y=2.0e4,
        EI_z=3.0e4,
        GJ=1.0e4,
        EA=1.0e8,
        polar_inertia_per_length=1.0e-3,
        tip_mass=5.0,
        n_modes=n_modes,
        zeta=0.005,
    )
    boom = Appendage(
        name="boom",
        kind=AppendageKind.CLAMPED,
        point=[0.5, 0.1, 0.2],
        C_b0=np.eye(3),
        modes=generate(spec),
    )
    bus = Bus(mass=500.0, J=np.array([[300.0, 2.0, -3.0], [2.0, 350.0, 1.0], [-3.0, 1.0, 250.0]]))
    sc = Spacecraft(name=f"boom{n_modes}", bus=bus, appendages=(boom,))
    return linear_model(sc, method=Method.ANALYTIC)[0]


def dense_solve(lin, omega):
    """``C (j w I - A)^-1 B`` of the 3x3 T -> theta first-order model, one LU per frequency,
    and the 1-norm condition number of ``j w I - A`` at each frequency."""
    sub = select_channels(lin.sys, TORQUES, ATTITUDES)
    A, B, C = (np.asarray(x, dtype=float) for x in (sub.A, sub.B, sub.C))
    S = 1j * omega[:, None, None] * np.eye(A.shape[0]) - A
    G = C @ np.linalg.solve(S, np.broadcast_to(B, (omega.size, *B.shape)))
    return G, np.array([np.linalg.cond(s, 1) for s in S])


def grid(lin):
    """Log grid past the top mode plus points 1e-4 beside the ten lowest modes (resonances)."""
    so = lin.second_order
    om = np.sqrt(np.diag(so.K)[3:] / np.diag(so.M)[3:])
    return np.sort(np.concatenate([np.logspace(-2, 5, 200), om[:10] * 1.0001, om[:10] * 0.9999]))


def test_default_matches_dense_solve_within_its_bound():
    """Agreement with the dense solve: normwise within 1e-10 (issue 16's target) and within
    ``eps cond_1(j w I - A)`` at every frequency -- the forward-error bound of the dense solve
    itself (a backward-stable LU), so a larger difference would be an error of the default
    evaluator. Entries above 1e-6 of each frequency's largest: 1e-10 too (the modal sum of
    ModalResponse misses this on near-cancelling cross-couplings, docs/analysis.md).
    Measured: 1.1e-13 normwise, 6.8e-13 entrywise, at most 6e-5 of the bound."""
    lin = boom_plant(40)
    ev = plant_response(lin)
    # exact form: M_qq = M_q - B_q^T B_q / m, rank <= 3 (the split finds 2 here and solves
    # the two modes it leaves unexplained densely; K_qq, D_qq diagonal at inertial hold)
    assert isinstance(ev, SecondOrderResponse)
    assert ev.ranks["K"] == ev.ranks["D"] == 0 and 1 <= ev.ranks["M"] <= 3
    w = grid(lin)
    G, kappa = dense_solve(lin, w)
    got = ev.frequency_response(w)
    err = np.max(np.abs(got - G), axis=(1, 2)) / np.max(np.abs(G), axis=(1, 2))
    assert err.max() <= 1e-10
    assert np.all(err <= EPS * kappa)
    big = np.abs(G) > 1e-6 * np.max(np.abs(G), axis=(1, 2))[:, None, None]
    assert np.max(np.abs(got - G)[big] / np.abs(G)[big]) <= 1e-10
    np.testing.assert_array_equal(
        frequency_response(lin, w, inputs=TORQUES, outputs=ATTITUDES), got
    )


def test_grouped_mode_sums_equal_the_factored_form():
    """The one-product evaluation (every coupling a monomial in j w, inertial hold) against the
    per-frequency factored form on the same evaluator: the same terms summed in another
    order, so round-off apart (1e-12 normwise; measured 7e-14)."""
    lin = boom_plant(40)
    ev = SecondOrderResponse.from_linear_model(lin, allow_dense=True)
    assert ev._products is not None
    w = grid(lin)
    fast = ev.frequency_response(w)
    ev._products = None
    slow = ev.frequency_response(w)
    scale = np.max(np.abs(slow), axis=(1, 2))[:, None, None]
    assert np.max(np.abs(fast - slow) / scale) <= 1e-12


def test_rate_outputs_fall_back_to_modal_response():
    """Outputs that are rates cannot be a second-order solve: ModalResponse, same values as the
    dense solve (normwise 1e-9, its documented check tolerance)."""
    lin = boom_plant(20)
    ev = plant_response(lin, outputs=("omega_x", "omega_y", "omega_z"))
    assert isinstance(ev, ModalResponse)
    sub = select_channels(lin.sys, TORQUES, ("omega_x", "omega_y", "omega_z"))
    A, B, C = (np.asarray(x, dtype=float) for x in (sub.A, sub.B, sub.C))
    w = np.logspace(-1, 4, 50)
    S = 1j * w[:, None, None] * np.eye(A.shape[0]) - A
    ref = C @ np.linalg.solve(S, np.broadcast_to(B, (w.size, *B.shape)))
    got = ev.frequency_response(w)
    assert np.max(np.max(np.abs(got - ref), axis=(1, 2)) / np.max(np.abs(ref), axis=(1, 2))) < 1e-9


def test_unknown_channel_is_named():
    with pytest.raises(Exception, match="no output 'theta_q'"):
        plant_response(boom_plant(20), outputs=("theta_q",))


def test_split_of_a_large_block_uses_the_sketch_and_stays_exact():
    """n = 240: the off-diagonal blocks (120 x 120) go through the range sketch. Oracle: the
    matrix is built as diag + rank 3, so the split must give rank 3 and reproduce it to
    round-off (1e-13 of the unit diagonal); the sketched singular values match a full SVD
    (1e-12 relative). A dense (full-rank) coupling still reads as not low rank."""
    from acs.analysis.freqresp_so import _low_rank_svd, diagonal_plus_low_rank

    rng = np.random.default_rng(11)
    n = 240
    U0 = rng.normal(size=(n, 3)) * np.geomspace(1, 1e-3, n)[:, None]
    A = np.diag(rng.uniform(0.5, 2, n)) + U0 @ U0.T
    delta, U, V, R = diagonal_plus_low_rank(A, tol=1e-13, max_rank=12)
    assert U.shape[1] == 3
    assert np.max(np.abs(np.diag(delta) + U @ V.T - A)) < 1e-13 and np.max(np.abs(R)) < 1e-13
    B = A[0::2, 1::2]
    s_full = np.linalg.svd(B, compute_uv=False)[:3]
    np.testing.assert_allclose(_low_rank_svd(B, 20)[1][:3], s_full, rtol=1e-12)
    dense = A + 1e-3 * rng.normal(size=(n, n))
    assert diagonal_plus_low_rank(dense, tol=1e-13, max_rank=12)[1].shape[1] == 0
