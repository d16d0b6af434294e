"""The modal form of a state-space system: balancing, Schur decomposition, block
diagonalisation (reordered Schur form and Sylvester decoupling) and the condition numbers
that tell :class:`acs.analysis.freqresp.ModalResponse` whether its modal evaluation can be
trusted. Pure numerics (numpy, scipy, LAPACK)."""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray
from scipy.linalg import lapack

from acs.analysis.freqresp_exact import s_image

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]


def schur_eigenvalues(T: np.ndarray) -> np.ndarray:
    """Eigenvalues of a real quasi-triangular (real Schur) matrix, in diagonal order."""
    n = T.shape[0]
    out = np.empty(n, complex)
    i = 0
    while i < n:
        if i + 1 < n and T[i + 1, i] != 0.0:
            out[i : i + 2] = np.linalg.eigvals(T[i : i + 2, i : i + 2])
            i += 2
        else:
            out[i] = T[i, i]
            i += 1
    return out


def balance_system(
    A: np.ndarray, B: np.ndarray, C: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Diagonal similarity by powers of 2 (exact) balancing the system matrix
    ``[[A, B], [C, 0]]``, not ``A`` alone (as SLICOT ``TB01ID``), for the accurate evaluator:
    ``A`` balanced alone can leave ``B`` and ``C`` scaled by ``1e10`` against each other
    (``control.ss(tf)`` with slycot), and then the ``eps ||A||`` error of any solve swamps the
    ``1e-10``-sized couplings that carry the rigid-body response. (The eigen-decomposition
    keeps ``A`` balanced alone: system balancing raised the eigenvalue condition numbers of 4
    modes of the 200-mode benchmark plant above ``cond_max``.) ``B`` and ``C`` are first
    scaled by powers of 2 to the size of ``A`` so that they steer, not dominate, the scaling.
    Returns ``A_bal, B_bal, C_bal, scale`` (``A_bal = S^-1 A S``, ``S = diag(scale)``)."""
    n, nu, ny = A.shape[0], B.shape[1], C.shape[0]
    na = max(float(np.linalg.norm(A, 1)), np.finfo(float).tiny)
    fb = 2.0 ** np.round(np.log2(max(float(np.linalg.norm(B, 1)), na * 1e-300) / na))
    fc = 2.0 ** np.round(np.log2(max(float(np.linalg.norm(C, np.inf)), na * 1e-300) / na))
    S = np.zeros((n + nu + ny, n + nu + ny))
    S[:n, :n] = A
    S[:n, n : n + nu] = B / fb
    S[n + nu :, :n] = C / fc
    _, (sc, _) = sla.matrix_balance(S, permute=False, separate=True)
    scale = sc[:n]
    return A * (scale[None, :] / scale[:, None]), B / scale[:, None], C * scale[None, :], scale


def block_diagonalise(
    A: np.ndarray, cond_max: float, dt: float, tol_s: float
) -> tuple[np.ndarray, np.ndarray, int, np.ndarray, np.ndarray, np.ndarray]:
    """Real Schur form ``A = Z T Z^T`` reordered so that the ``k`` numerically multiple
    eigenvalues (condition number ``1/|y^H x|`` above ``cond_max`` and a neighbour within ``10
    kappa eps ||A||_1``) and the rigid ones (``|s| <= tol_s``,
    ``s = log(z)/dt`` if discrete) lead, and the eigen-decomposition ``T22 = V diag(lam) V^-1``
    of the rest. Returns ``T, Z, k, lam, V, kappa`` (``kappa``: condition numbers of ``lam``)."""
    n = A.shape[0]
    T, Z = sla.schur(A, output="real")
    w, vl, vr = sla.eig(T, left=True, right=True)
    kappa = 1.0 / np.maximum(np.abs(np.einsum("ij,ij->j", vl.conj(), vr)), 1e-300)
    rigid = np.abs(s_image(w, dt)) <= tol_s
    # Ill-conditioned AND not separable from a neighbour within its own error bound (a
    # numerically multiple eigenvalue: Jordan blocks, delay chains at z = 0). An isolated
    # ill-conditioned one (a slow mode of a companion form) stays a listed mode; the
    # self-check then decides whether the modal sum is accurate enough.
    gap = np.abs(w[:, None] - w[None, :])
    np.fill_diagonal(gap, np.inf)
    err = 10.0 * kappa * np.finfo(float).eps * max(float(np.linalg.norm(A, 1)), 1e-300)
    multiple = (kappa > cond_max) & (gap.min(axis=1, initial=np.inf) <= err)
    bad = np.flatnonzero(multiple | rigid)
    if not bad.size:
        return T, Z, 0, w.astype(complex), vr.astype(complex), kappa
    # Flag the Schur diagonal positions nearest to the ill-conditioned eigenvalues.
    diag = schur_eigenvalues(T)
    select = np.zeros(n, np.int32)
    avail = set(range(n))
    for b in bad:
        j = min(avail, key=lambda i: abs(diag[i] - w[b]))
        avail.discard(j)
        select[j] = 1
    # A 2x2 block is one pair: select both of its positions or neither.
    i = 0
    while i < n - 1:
        if T[i + 1, i] != 0.0:
            select[i] = select[i + 1] = max(select[i], select[i + 1])
            i += 2
        else:
            i += 1
    T, Z, _, _, m, _, _, info = lapack.dtrsen(select, T, Z, job="N")
    if info != 0:
        raise RuntimeError(f"dtrsen could not reorder the Schur form (info {info})")
    k = int(m)
    if k == n:
        e = np.zeros(0, complex)
        return T, Z, k, e, np.zeros((0, 0), complex), np.zeros(0)
    lam, vl2, V = sla.eig(T[k:, k:], left=True, right=True)
    kap2 = 1.0 / np.maximum(np.abs(np.einsum("ij,ij->j", vl2.conj(), V)), 1e-300)
    return T, Z, k, lam.astype(complex), V.astype(complex), kap2


def modal_form(
    T: np.ndarray, Z: np.ndarray, k: int, V: np.ndarray, Bb: np.ndarray, Cb: np.ndarray
) -> tuple[ComplexArray, ComplexArray, ComplexArray, ComplexArray, ComplexArray]:
    """Decouple ``T = [[T11, T12], [0, T22]]`` (Sylvester, ``dtrsyl``) and diagonalise ``T22``:
    returns the complex-triangular ``T11`` with its ``B1, C1``, the residues ``(m, ny, nu)`` of
    ``T22``'s eigenvalues and ``[X V; V]`` (eigenvectors in Schur coordinates)."""
    n = T.shape[0]
    T11, T12, T22 = T[:k, :k], T[:k, k:], T[k:, k:]
    X = np.zeros((k, n - k))
    if k and k < n:
        X, sc, info = lapack.dtrsyl(T11, T22, -T12, isgn=-1)
        if info < 0:
            raise RuntimeError(f"dtrsyl failed (info {info})")
        X = X / sc
    Bz = Z.T @ Bb
    Cz = Cb @ Z
    # Y = [[I, X], [0, I]]:  B~ = Y^-1 Bz, C~ = Cz Y.
    B1 = Bz[:k] - X @ Bz[k:]
    B2 = Bz[k:]
    C1 = Cz[:, :k]
    C2 = Cz[:, :k] @ X + Cz[:, k:]
    Bm = np.linalg.solve(V, B2) if n - k else np.zeros((0, Bb.shape[1]), complex)
    Cm = C2 @ V
    # The small defective block in complex upper-triangular form (back substitution).
    if k:
        T11c, Q11 = sla.schur(T11.astype(complex), output="complex")
        B1c, C1c = Q11.conj().T @ B1, C1 @ Q11
    else:
        T11c = np.zeros((0, 0), complex)
        B1c, C1c = B1.astype(complex), C1.astype(complex)
    residues = np.einsum("im,mj->mij", Cm, Bm)
    return T11c, B1c, C1c, residues, np.vstack([X @ V, V])
