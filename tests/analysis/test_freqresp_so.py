"""Second-order (Schur complement) frequency-response evaluator: python-control, an mpmath
oracle, the structure it detects and bad input."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from acs.analysis import SecondOrderResponse
from acs.analysis.freqresp import ATTITUDES, TORQUES, select_channels
from acs.analysis.freqresp_so import diagonal_plus_low_rank
from acs.errors import AcsInputError
from acs.model.linearise import Reference
from acs.model.nonlinear import Formulation
from acs.model.truncated_model import linear_model
from tests.analysis.test_freqresp import normwise, reference
from tests.model.conftest_models import seed_sat, two_wing_sat


@functools.cache
def model(name: str, formulation: Formulation, reference: Reference = Reference.INERTIAL):
    sc = {"seed": seed_sat, "two_wing": two_wing_sat}[name]()
    return linear_model(sc, formulation=formulation, reference=reference)[0]


@pytest.mark.parametrize(
    ("name", "formulation", "ref", "ranks"),
    [
        ("seed", Formulation.EXACT, Reference.INERTIAL, {"K": 0, "D": 0, "M": 3}),
        ("seed", Formulation.SMALL_MASS, Reference.INERTIAL, {"K": 0, "D": 0, "M": 0}),
        ("two_wing", Formulation.EXACT, Reference.LVLH, {"K": 3, "D": 0, "M": 1}),
    ],
)
def test_matches_control(name, formulation, ref, ranks):
    """Same values as control.frequency_response of the first-order model; the modal block is
    diagonal (small-mass) or diagonal + the rank-3 eliminated translation (exact)."""
    lin = model(name, formulation, ref)
    ev = SecondOrderResponse.from_linear_model(lin)
    assert ev.ranks == ranks and ev.dense_modes.size == 0
    w = np.logspace(-2, 4, 400)
    G = ev(w)
    assert G.shape == (400, 3, 3)
    assert normwise(G, reference(select_channels(lin.sys, TORQUES, ATTITUDES), w)) < 1e-10
    assert ev.input_labels == TORQUES and ev.output_labels == ATTITUDES


def test_pointing_and_hinge_outputs_match_control():
    """Outputs on modal and hinge coordinates (C_q != 0) and a hinge-torque input."""
    lin = model("seed", Formulation.EXACT)
    states = set(lin.sys.state_labels)
    pointing = tuple(o for o in lin.sys.output_labels if o not in states)
    assert pointing
    outs = pointing[:2] + ("theta_y",)
    outs += tuple(s for s in lin.sys.state_labels if s.endswith("_phi"))[:1]
    ins = ("T_y", next(i for i in lin.sys.input_labels if i.endswith("_M_e")))
    ev = SecondOrderResponse.from_linear_model(lin, inputs=ins, outputs=outs)
    w = np.logspace(-2, 3, 300)
    assert normwise(ev(w), reference(select_channels(lin.sys, ins, outs), w)) < 1e-10


def test_dense_coupling_refused_or_solved_densely():
    """LVLH with complete invariants: gyroscopic/centrifugal modal couplings are dense within an
    appendage. Refused by default (pointing to ModalResponse); allow_dense=True is exact."""
    lin = model("seed", Formulation.EXACT, Reference.LVLH)
    with pytest.raises(AcsInputError, match="ModalResponse"):
        SecondOrderResponse.from_linear_model(lin)
    ev = SecondOrderResponse.from_linear_model(lin, allow_dense=True)
    assert ev.dense_modes.size > 0
    w = np.logspace(-2, 4, 300)
    assert normwise(ev(w), reference(select_channels(lin.sys, TORQUES, ATTITUDES), w)) < 1e-10


def small_case() -> tuple[np.ndarray, ...]:
    """3 rigid + 8 modes, modal-mass coupling of rank 1 (exact-form like), a near-cancelling
    cross-coupling: J_yz tiny and the y and z rows coupling to nearly disjoint modes."""
    rng = np.random.default_rng(7)
    nq = 8
    J = np.array([[300.0, 0.02, -0.01], [0.02, 350.0, 2e-4], [-0.01, 2e-4, 250.0]])
    P = np.zeros((3, nq))
    P[0] = rng.normal(size=nq) * 2.0
    P[1, :4] = rng.normal(size=4) * 3.0
    P[2, 4:] = rng.normal(size=4) * 3.0
    P[2, 0] = 1e-3
    u = rng.normal(size=nq) * 0.05
    Om = np.geomspace(1.3, 240.0, nq)
    M = np.block([[J, P], [P.T, np.eye(nq) - np.outer(u, u)]])
    D = np.zeros_like(M)
    K = np.zeros_like(M)
    D[3:, 3:] = np.diag(2 * 0.005 * Om)
    K[3:, 3:] = np.diag(Om**2)
    B = np.zeros((3 + nq, 3))
    B[:3] = np.eye(3)
    C = B.T.copy()
    return M, D, K, B, C


def oracle(M, D, K, B, C, omega, dps=40):
    mpmath = pytest.importorskip("mpmath")
    mp = mpmath.mp
    mp.dps = dps
    out = np.empty((omega.size, C.shape[0], B.shape[1]), complex)
    n = M.shape[0]
    f = mp.mpf
    for k, w in enumerate(omega):
        jw, w2 = mp.mpc(0, float(w)), f(float(w)) ** 2
        S = mp.matrix(n, n)
        for i in range(n):
            for j in range(n):
                S[i, j] = f(float(K[i, j])) - w2 * f(float(M[i, j])) + jw * f(float(D[i, j]))
        for c in range(B.shape[1]):
            x = mp.lu_solve(S, mp.matrix([f(float(v)) for v in B[:, c]]))
            for r in range(C.shape[0]):
                out[k, r, c] = complex(mp.fsum(f(float(C[r, i])) * x[i] for i in range(n)))
    return out


def test_near_cancelling_entries_against_mpmath_oracle():
    M, D, K, B, C = small_case()
    ev = SecondOrderResponse(M, D, K, B, C, n_lead=3)
    assert ev.ranks == {"K": 0, "D": 0, "M": 1}
    Om = np.sqrt(np.diag(K)[3:])
    w = np.sort(np.concatenate([np.geomspace(1e-2, 1e3, 10), Om * 1.0001, Om * 0.97]))
    O = oracle(M, D, K, B, C, w)
    G = ev(w)
    ratio = np.abs(O[:, 1, 2]) / np.max(np.abs(O), axis=(1, 2))
    assert ratio.min() < 1e-5  # a genuinely near-cancelling cross-coupling
    rel = np.abs(G - O) / np.abs(O)
    assert rel.max() <= 1e-11, rel.max(axis=0)


def test_diagonal_plus_low_rank_split_is_exact():
    rng = np.random.default_rng(3)
    n = 40
    U0 = rng.normal(size=(n, 3)) * np.geomspace(1, 1e-3, n)[:, None]  # coherent: low modes
    A = np.diag(rng.uniform(0.5, 2, n)) + U0 @ U0.T
    delta, U, V, R = diagonal_plus_low_rank(A, tol=1e-13, max_rank=6)
    assert U.shape[1] == 3
    assert np.max(np.abs(np.diag(delta) + U @ V.T - A)) < 1e-13
    assert np.max(np.abs(R)) < 1e-13


def test_rigid_body_pole_at_zero_is_inf():
    M, D, K, B, C = small_case()
    G = SecondOrderResponse(M, D, K, B, C, n_lead=3)([0.0, 1.0])
    assert not np.any(np.isfinite(G[0])) and np.all(np.isfinite(G[1]))


def test_bad_input():
    M, D, K, B, C = small_case()
    with pytest.raises(AcsInputError, match="D: shape"):
        SecondOrderResponse(M, D[:-1], K, B, C, n_lead=3)
    with pytest.raises(AcsInputError, match="B_in: shape"):
        SecondOrderResponse(M, D, K, B[:-1], C, n_lead=3)
    with pytest.raises(AcsInputError, match="C_out: shape"):
        SecondOrderResponse(M, D, K, B, C[:, :-1], n_lead=3)
    with pytest.raises(AcsInputError, match="n_lead"):
        SecondOrderResponse(M, D, K, B, C, n_lead=12)
    with pytest.raises(AcsInputError, match="non-finite"):
        SecondOrderResponse(M, D, K * np.nan, B, C, n_lead=3)
    with pytest.raises(AcsInputError, match="labels"):
        SecondOrderResponse(M, D, K, B, C, n_lead=3, input_labels=("a",))
    Kc = K.copy()  # a dense modal stiffness coupling: no low-rank structure
    Kc[3:, 3:] += (
        0.01
        * np.random.default_rng(1).normal(size=(8, 8))
        * np.sqrt(np.outer(np.diag(K)[3:], np.diag(K)[3:]))
    )
    with pytest.raises(AcsInputError, match="not diagonal plus low rank.*ModalResponse"):
        SecondOrderResponse(M, D, Kc, B, C, n_lead=3, max_rank=2)
    ev = SecondOrderResponse(M, D, K, B, C, n_lead=3)
    with pytest.raises(AcsInputError, match="omega"):
        ev([1.0, np.inf])
    with pytest.raises(AcsInputError, match="omega"):
        ev("fast")


def test_bad_channels_and_static_correction_refused():
    lin = model("seed", Formulation.SMALL_MASS)
    with pytest.raises(AcsInputError, match="no output 'theta_q'"):
        SecondOrderResponse.from_linear_model(lin, outputs=("theta_q",))
    with pytest.raises(AcsInputError, match="rates"):
        SecondOrderResponse.from_linear_model(lin, outputs=("omega_x",))
