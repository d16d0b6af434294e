"""Frequency response of a flexible plant from its second-order form, ``O(n)`` per frequency.

For ``M z'' + D z' + K z = B u``, ``y = C z`` the response is

.. math::

    G(j\\omega) = C\\, S(\\omega)^{-1} B, \\qquad S(\\omega) = K - \\omega^2 M + j \\omega D .

In acs coordinates ``z = (theta, hinge angles, modal coordinates)`` the *leading* block
(attitude and hinges, a handful of coordinates) is dense, and the *modal* block is a diagonal
``diag(K_q - w^2 M_q + j w D_q)`` plus, for some models, a coupling of low rank. Measured on
the bundled models (``models/seed_sat.toml``, ``models/two_wing_sat.toml``):

* small-mass form, inertial hold: ``M_qq``, ``D_qq``, ``K_qq`` diagonal (off-diagonal entries are
  the round-off of the modal reduction, ``< 1e-14`` of ``sqrt(X_ii X_jj)``);
* exact (free-floating) form: ``M_qq = M_q - B_q^T B_q / m`` -- diagonal plus rank 3 (the
  eliminated translation; rank 1 for two_wing), same at LVLH for ``M``; at LVLH the exact ``K_qq``
  gets a rank-1..3 part too;
* LVLH with complete modal invariants (seed_sat): the gyroscopic ``D_qq`` (``w0 . H1``,
  skew, rank ~10 of 12 per appendage) and centrifugal/gravity-gradient ``K_qq`` (``w0^T d2J w0``,
  ``~4e-8`` of ``sqrt(K_ii K_jj)``) couplings are dense within each appendage: no cheap structure.

:class:`SecondOrderResponse` splits each modal block once into ``diag + U V^T`` (rank ``r``,
found without iteration from the off-diagonal entries, checked to ``coupling_tol``), and per
frequency solves the Schur complement on the leading block with the low-rank part carried as
``r`` auxiliary unknowns ``y = V^T z_q``:

.. math::

    \\Sigma(\\omega) = \\begin{bmatrix} S_{ll} & 0 \\\\ 0 & -I \\end{bmatrix}
      - \\begin{bmatrix} S_{lq} \\\\ V^T \\end{bmatrix} \\Delta^{-1}
        \\begin{bmatrix} S_{ql} & U F(\\omega) \\end{bmatrix},

``Delta`` the diagonal, ``F = diag(1 | j w | -w^2)`` for the columns from ``K | D | M``: one
``(n_l + r)``-square LU per frequency, ``O(n (n_l + r)^2)`` in all, vectorised over the grid.
No eigen-decomposition: every entry of ``Sigma`` is a sum of terms computed to round-off, so
small near-cancelling cross-couplings keep their own relative accuracy (unlike a modal residue
sum, whose eigenvector errors are ``eps ||A|| / gap`` of the largest entry).

Modes whose coupling is not of low rank are moved to the dense leading block only with
``allow_dense=True`` (their cost is then ``O(n_dense^3)`` per frequency); by default such a
model is refused with an :class:`~acs.errors.AcsInputError` that points to
:class:`~acs.analysis.freqresp.ModalResponse`.

Limits: outputs are positions ``y = C z`` (no rate outputs, no feedthrough: a model with the
static correction of dropped modes is refused); continuous time only.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from acs.analysis.channels import _indices
from acs.analysis.freqresp import ATTITUDES, TORQUES
from acs.errors import AcsInputError

if TYPE_CHECKING:
    from acs.analysis.freqresp import ModalResponse
    from acs.model.linearise import LinearModel

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]

_NAMES = ("K", "D", "M")


def _as_matrix(x: object, name: str, shape: tuple[int | None, int | None]) -> FloatArray:
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise AcsInputError(f"{name}: not a real numeric array ({exc})") from None
    if a.ndim != 2 or any(s is not None and s != d for s, d in zip(shape, a.shape, strict=True)):
        want = "x".join("n" if s is None else str(s) for s in shape)
        raise AcsInputError(f"{name}: shape {a.shape}, expected {want}")
    if not np.all(np.isfinite(a)):
        raise AcsInputError(f"{name}: has non-finite entries")
    return a


def _mode_scales(K: FloatArray, D: FloatArray, M: FloatArray) -> dict[str, FloatArray]:
    """Per-mode scales of the modal blocks: ``|X_ii|``, with critical damping
    ``2 sqrt(K_ii M_ii)`` as the floor for ``D`` (undamped modes) and ``|M_ii|`` for ``K``."""
    k, d, m = (np.abs(np.diag(X)) for X in (K, D, M))
    tiny = np.finfo(float).tiny
    return {
        "K": np.maximum(k, np.maximum(m, tiny)),
        "D": np.maximum(np.maximum(d, 2.0 * np.sqrt(k * m)), tiny),
        "M": np.maximum(m, tiny),
    }


def _low_rank_svd(B: FloatArray, k: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Leading ``k`` singular triplets of ``B`` (all when ``B`` is small): a range sketch
    ``B (B^T B Omega)`` with a fixed Gaussian ``Omega`` (one power step, deterministic),
    orthonormalised, then the SVD of its ``k x n`` projection -- ``O(m n k)`` instead of
    ``O(m n min(m, n))``. Exact for rank ``< k`` up to round-off; singular values past the
    sketch are not seen, so a caller that finds ``k`` above its tolerance must treat ``B``
    as not of low rank (and the caller's residual check catches any miss)."""
    m, n = B.shape
    if min(m, n) <= 2 * k:
        return np.linalg.svd(B, full_matrices=False)
    omega = np.random.default_rng(0).standard_normal((n, k))
    Qb = np.linalg.qr(B @ (B.T @ (B @ omega)))[0]
    u, s, vt = np.linalg.svd(Qb.T @ B, full_matrices=False)
    return Qb @ u, s, vt


def diagonal_plus_low_rank(
    A: FloatArray, *, tol: float, max_rank: int
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Split ``A = diag(delta) + U V^T + R`` with ``rank <= max_rank``; returns ``delta, U, V, R``.

    ``A`` is assumed scaled (unit-size diagonal). The low-rank part is determined by the
    off-diagonal entries alone: with ``P``/``Q`` the even/odd indices, ``L_PQ = A_PQ`` and
    ``L_QP = A_QP`` are known (truncated SVDs ``X S Y^T``, ``X2 S2 Y2^T`` at ``tol``), so
    ``L_PP = X T Y2^T`` and ``L_QQ = X2 T2 Y^T`` with small ``T``, ``T2`` fitted by least squares
    to the off-diagonal entries of ``A_PP``, ``A_QQ``; ``delta`` is what is left on the
    diagonal and ``R`` the residual (to be checked by the caller). No iteration.
    """
    n = A.shape[0]
    off = A - np.diag(np.diag(A))
    zero = np.zeros((n, 0))
    if n < 2 or np.max(np.abs(off)) <= tol:
        return np.diag(A).copy(), zero, zero, off
    if n < 4:
        return np.diag(A).copy(), zero, zero, off
    P, Q = np.arange(0, n, 2), np.arange(1, n, 2)

    def trunc(B: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        X, s, Yt = _low_rank_svd(B, max_rank + 8)
        r = int(np.sum(s > tol))
        return X[:, :r], s[:r], Yt[:r].T

    X, S, Y = trunc(A[np.ix_(P, Q)])  # A_PQ = X S Y^T, orthonormal X (over P), Y (over Q)
    X2, S2, Y2 = trunc(A[np.ix_(Q, P)])  # A_QP = X2 S2 Y2^T
    if max(S.size, S2.size) > max_rank:
        return np.diag(A).copy(), zero, zero, off

    def core(Xl: FloatArray, Yr: FloatArray, idx: np.ndarray) -> FloatArray:
        # Least squares for T in A[idx, idx] ~ Xl T Yr^T over the off-diagonal entries. With
        # orthonormal Xl, Yr the normal matrix over all entries is I; the diagonal entries
        # (rows z_i = kron(x_i, y_i)) are taken out: (I - Z^T Z) vec T = vec(Xl^T A Yr) - Z^T a.
        ra, rb = Xl.shape[1], Yr.shape[1]
        if not ra or not rb:
            return np.zeros((ra, rb))
        Aii = A[np.ix_(idx, idx)]
        Z = (Xl[:, :, None] * Yr[:, None, :]).reshape(idx.size, ra * rb)
        G = np.eye(ra * rb) - Z.T @ Z
        rhs = (Xl.T @ Aii @ Yr).ravel() - Z.T @ np.diag(Aii)
        return np.linalg.lstsq(G, rhs, rcond=None)[0].reshape(ra, rb)

    T = core(X, Y2, P)  # L_PP = X T Y2^T
    T2 = core(X2, Y, Q)  # L_QQ = X2 T2 Y^T
    # L = Lf Rf^T with the factors known (rows P: X [T Y2^T | S Y^T], rows Q: X2 [S2 Y2^T |
    # T2 Y^T]): its SVD from two thin QRs and a small core, O(n r^2) instead of O(n^3).
    ra, rb = S.size, S2.size
    if not ra + rb:
        return np.diag(A).copy(), zero, zero, off
    Lf = np.zeros((n, ra + rb))
    Rf = np.zeros((n, ra + rb))
    Lf[P, :ra], Lf[Q, ra:] = X, X2
    Rf[P, :ra], Rf[Q, :ra] = Y2 @ T.T, Y * S
    Rf[P, ra:], Rf[Q, ra:] = Y2 * S2, Y @ T2.T
    Q1, R1 = np.linalg.qr(Lf)
    Q2, R2 = np.linalg.qr(Rf)
    u, s, vt = np.linalg.svd(R1 @ R2.T)
    r = int(np.sum(s > tol))
    if r > max_rank:
        return np.diag(A).copy(), zero, zero, off
    Ul, Vt = Q1 @ u, vt @ Q2.T
    U, V = Ul[:, :r] * s[:r], Vt[:r].T
    L = U @ V.T
    delta = np.diag(A - L).copy()
    R = A - np.diag(delta) - L
    return delta, U, V, R


class SecondOrderResponse:
    """``G(j w) = C (K - w^2 M + j w D)^-1 B`` by a Schur complement on the leading block.

    Parameters
    ----------
    M, D, K : (n, n) second-order matrices over ``z``; the first ``n_lead`` coordinates are the
        dense leading block, the rest the modal block (diagonal + low rank).
    B_in : (n, nu) input matrix; C_out : (ny, n) output matrix over ``z``.
    n_lead : size of the leading block (acs: ``3 + n_hinges``).
    input_labels, output_labels : signal names (default ``u1..``, ``y1..``).
    coupling_tol : largest modal coupling left out, relative to ``sqrt(X_ii X_jj)`` (a dropped
        coupling ``c`` changes a response by at most about ``c / (2 zeta)``).
    max_rank : largest rank of the low-rank part of each of ``K_qq``, ``D_qq``, ``M_qq``.
    allow_dense : modes with a coupling that is not of low rank join the leading block (correct,
        ``O(n_dense^3)`` per frequency) instead of raising :class:`AcsInputError`.

    Attributes
    ----------
    ranks : dict ``{"K": r, "D": r, "M": r}`` of the low-rank parts.
    dense_modes : indices (into the modal block) of the modes kept dense.
    """

    def __init__(
        self,
        M: FloatArray,
        D: FloatArray,
        K: FloatArray,
        B_in: FloatArray,
        C_out: FloatArray,
        *,
        n_lead: int,
        input_labels: tuple[str, ...] | None = None,
        output_labels: tuple[str, ...] | None = None,
        coupling_tol: float = 1e-13,
        max_rank: int = 12,
        allow_dense: bool = False,
        name: str = "plant",
    ) -> None:
        M = _as_matrix(M, "M", (None, None))
        n = M.shape[0]
        if M.shape[1] != n or n == 0:
            raise AcsInputError(f"M: shape {M.shape}, expected a non-empty square matrix")
        D = _as_matrix(D, "D", (n, n))
        K = _as_matrix(K, "K", (n, n))
        B_in = _as_matrix(B_in, "B_in", (n, None))
        C_out = _as_matrix(C_out, "C_out", (None, n))
        if isinstance(n_lead, bool) or not isinstance(n_lead, int | np.integer):
            raise AcsInputError(f"n_lead: expected an integer, got {n_lead!r}")
        if not 0 <= n_lead <= n:
            raise AcsInputError(f"n_lead: {n_lead} outside 0..{n} (the number of coordinates)")
        if not (np.isfinite(coupling_tol) and coupling_tol > 0):
            raise AcsInputError(f"coupling_tol: must be > 0, got {coupling_tol}")
        nu, ny = B_in.shape[1], C_out.shape[0]
        self.input_labels = tuple(input_labels or (f"u{i + 1}" for i in range(nu)))
        self.output_labels = tuple(output_labels or (f"y{i + 1}" for i in range(ny)))
        if len(self.input_labels) != nu or len(self.output_labels) != ny:
            raise AcsInputError(
                f"{len(self.input_labels)} input / {len(self.output_labels)} output labels for "
                f"B_in with {nu} columns and C_out with {ny} rows"
            )
        self.name = name
        self.coupling_tol = float(coupling_tol)
        mats = {"K": K, "D": D, "M": M}
        q = np.arange(n_lead, n)
        fit = self._fit(mats, q, max_rank)
        bad = np.flatnonzero(fit[3])
        dense = np.zeros(0, dtype=np.int64)
        if bad.size:
            if not allow_dense:
                raise AcsInputError(
                    f"{name}: the modal block is not diagonal plus low rank: {bad.size} of "
                    f"{q.size} modes have couplings above {coupling_tol:g} of sqrt(X_ii X_jj) "
                    f"that no rank <= {max_rank} part explains (e.g. gyroscopic/centrifugal "
                    "couplings at LVLH); use acs.analysis.ModalResponse (or allow_dense=True: "
                    "those modes solved densely, O(n_dense^3) per frequency)"
                )
            dense = bad
            keep = np.setdiff1d(np.arange(q.size), dense)
            fit = self._fit(mats, q[keep], max_rank)
            if np.any(fit[3]):  # the rest still does not fit: everything dense
                dense = np.arange(q.size)
                fit = self._fit(mats, q[:0], max_rank)
        self.dense_modes = dense
        lead = np.concatenate([np.arange(n_lead), n_lead + dense]).astype(np.int64)
        diag_idx = np.setdiff1d(q, n_lead + dense)
        diag, U, V, _, ranks = fit
        self.ranks = ranks
        self._lead, self._q = lead, diag_idx
        self._diag = diag  # {"K": (nq,), ...}
        self._U, self._V = U, V  # (nq, r), with the column kinds in self._kinds
        self._kinds = np.concatenate([np.full(ranks[k], i) for i, k in enumerate(_NAMES)]).astype(
            np.int64
        )
        self._ll = {k: X[np.ix_(lead, lead)] for k, X in mats.items()}
        self._lq = {k: X[np.ix_(lead, diag_idx)] for k, X in mats.items()}
        self._ql = {k: X[np.ix_(diag_idx, lead)] for k, X in mats.items()}
        self._B_l, self._B_q = B_in[lead], B_in[diag_idx]
        self._C_l, self._C_q = C_out[:, lead], C_out[:, diag_idx]
        self._products = _coupling_products(
            self._lq, self._ql, U, V, self._kinds, self._B_q, self._C_q
        )

    def _fit(
        self, mats: dict[str, FloatArray], q: np.ndarray, max_rank: int
    ) -> tuple[dict, FloatArray, FloatArray, np.ndarray, dict[str, int]]:
        """Diagonal + low-rank split of the modal blocks ``X[q, q]``: diagonals, stacked factors
        (unscaled), a flag per mode of ``q`` whose residual exceeds the tolerance, ranks."""
        blocks = {k: X[np.ix_(q, q)] for k, X in mats.items()}
        scales = _mode_scales(blocks["K"], blocks["D"], blocks["M"])
        diag, Us, Vs, ranks = {}, [], [], {}
        bad = np.zeros(q.size, dtype=bool)
        tol = self.coupling_tol
        for k in _NAMES:
            s = np.sqrt(scales[k])
            # Round-off level: |X_ij| <= tol max(|X_ii|, |X_jj|) is dropped (a backward
            # perturbation of each row no larger than a direct solve's).
            ratio = np.maximum(s[:, None] / s[None, :], s[None, :] / s[:, None])
            An = blocks[k] / s[:, None] / s[None, :]
            off = ~np.eye(q.size, dtype=bool)
            An[off & (np.abs(An) <= tol * ratio)] = 0.0
            delta, U, V, R = diagonal_plus_low_rank(An, tol=tol, max_rank=max_rank)
            over = np.abs(R) > tol * ratio
            bad |= over.any(axis=0) | over.any(axis=1)
            diag[k] = delta * s * s
            Us.append(U * s[:, None])
            Vs.append(V * s[:, None])
            ranks[k] = U.shape[1]
        return diag, np.hstack(Us), np.hstack(Vs), bad, ranks

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_linear_model(
        cls,
        lin: LinearModel,
        *,
        inputs: tuple[str, ...] = TORQUES,
        outputs: tuple[str, ...] = ATTITUDES,
        **kwargs: object,
    ) -> SecondOrderResponse:
        """Evaluator of an acs linear plant (default: 3x3 torque -> attitude) from
        ``lin.second_order``. Outputs must be positions (combinations of ``theta``, hinge
        angles and modal coordinates, e.g. pointing outputs), without feedthrough."""
        sys, so = lin.sys, lin.second_order
        pos, iu, C, why = _position_channels(lin, inputs, outputs)
        if why:
            raise AcsInputError(f"{why}: use acs.analysis.ModalResponse")
        # The position states appear in z order: theta, hinge angles, modes per appendage.
        return cls(
            so.M,
            so.D,
            so.K,
            so.B[:, iu],
            C[:, pos],
            n_lead=3 + lin.layout.nh,
            input_labels=tuple(inputs),
            output_labels=tuple(outputs),
            name=str(sys.name),
            **kwargs,  # type: ignore[arg-type]
        )

    # ------------------------------------------------------------------ evaluation
    @property
    def ninputs(self) -> int:
        return len(self.input_labels)

    @property
    def noutputs(self) -> int:
        return len(self.output_labels)

    def frequency_response(self, omega: FloatArray | float) -> ComplexArray:
        """Alias of :meth:`__call__`."""
        return self(omega)

    def __call__(self, omega: FloatArray | float) -> ComplexArray:
        """``G(j omega)`` at the frequencies ``omega`` (rad/s): shape ``(len(omega), ny, nu)``.
        A frequency where ``S`` is singular (a pole on the axis, e.g. ``w = 0`` with a rigid
        body) gives ``inf``."""
        try:
            w = np.atleast_1d(np.asarray(omega, dtype=float))
        except (TypeError, ValueError):
            raise AcsInputError(
                f"omega: expected real frequencies in rad/s, got {omega!r}"
            ) from None
        if w.ndim != 1 or not np.all(np.isfinite(w)):
            raise AcsInputError("omega: expected a 1-D array of finite frequencies (rad/s)")
        if self._products is not None:
            return self._evaluate_products(w)
        return self._evaluate_factored(w)

    def _lead_and_diagonal(self, w: FloatArray) -> tuple[ComplexArray, ComplexArray]:
        """``S_ll(w)`` (nw, nl, nl) and ``1 / diag(S_qq(w))`` (nw, nq)."""
        S_ll = _lin_comb(self._ll, w)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / _lin_comb(self._diag, w)
        return S_ll, inv

    def _evaluate_products(self, w: FloatArray) -> ComplexArray:
        """Every coupling entry a monomial in ``j w`` (:func:`_coupling_products`): the
        frequency-dependent sums over the modes are one real matrix product for the grid,
        ``[Re; Im](1 / diag S_qq) @ W``, then scaled by ``(j w)^k``."""
        nw, nl, r = w.size, self._lead.size, self._U.shape[1]
        na = nl + r
        W, blocks = self._products
        S_ll, inv = self._lead_and_diagonal(w)
        Y = np.empty((nw, W.shape[1]), complex)
        with np.errstate(invalid="ignore", over="ignore"):
            Y.real = inv.real @ W
            Y.imag = inv.imag @ W
        jw = 1j * w
        acc: dict[str, ComplexArray] = {}
        for role, k, shape, a, b in blocks:
            t = Y[:, a:b].reshape(nw, *shape)
            if k:
                t = t * (jw**k)[:, None, None]
            acc[role] = acc[role] + t if role in acc else t
        Sig = np.zeros((nw, na, na), complex)
        Sig[:, :nl, :nl] = S_ll
        Sig[:, nl:, nl:] = -np.eye(r)
        if "sig" in acc:
            Sig -= acc["sig"]
        rhs = np.zeros((nw, na, self.ninputs), complex)
        rhs[:, :nl] = self._B_l
        if "rhs" in acc:
            rhs -= acc["rhs"]
        X = _solve(Sig, rhs)
        with np.errstate(invalid="ignore"):
            out = self._C_l @ X[:, :nl]
            if "cb" in acc:
                out = out + acc["cb"]
            if "cr" in acc:
                out = out - acc["cr"] @ X
        return out

    def _evaluate_factored(self, w: FloatArray) -> ComplexArray:
        """General couplings (an entry mixing stiffness, damping and inertia): the coupling
        rows and columns formed at each frequency, then one batched product per frequency."""
        nw, nl, nq, r = w.size, self._lead.size, self._q.size, self._U.shape[1]
        ny, nu = self.noutputs, self.ninputs
        c = np.stack([np.ones(nw), 1j * w, -(w * w)]).astype(complex)  # (3, nw): K, D, M
        S_ll, inv = self._lead_and_diagonal(w)
        na = nl + r
        Sig = np.zeros((nw, na, na), complex)
        Sig[:, :nl, :nl] = S_ll
        Sig[:, nl:, nl:] = -np.eye(r)
        rhs = np.zeros((nw, na, nu), complex)
        rhs[:, :nl] = self._B_l
        if nq:
            Lw = np.empty((nw, na, nq), complex)
            Lw[:, :nl] = _lin_comb(self._lq, w)
            Lw[:, nl:] = self._V.T
            Rw = np.empty((nw, nq, na), complex)
            Rw[:, :, :nl] = _lin_comb(self._ql, w)
            Rw[:, :, nl:] = self._U[None] * c[self._kinds].T[:, None, :]
            LD = Lw * inv[:, None, :]
            Sig -= LD @ Rw
            if np.any(self._B_q):
                rhs -= LD @ self._B_q
        X = _solve(Sig, rhs)  # (nw, na, nu): (z_lead, y)
        with np.errstate(invalid="ignore"):
            out = self._C_l @ X[:, :nl]
            if nq and np.any(self._C_q):
                zq = inv[:, :, None] * (self._B_q[None] - Rw @ X)
                out = out + self._C_q @ zq
        return out.reshape(nw, ny, nu)


def _lin_comb(parts: dict[str, FloatArray], w: FloatArray) -> ComplexArray:
    """``K - w^2 M + j w D`` of ``parts`` at every frequency: ``(nw, *shape)``."""
    Kp, Dp, Mp = (parts[k] for k in _NAMES)
    ww = w.reshape(-1, *([1] * Kp.ndim))
    out = np.empty((w.size, *Kp.shape), complex)
    out.real = Kp - (ww * ww) * Mp
    out.imag = ww * Dp
    return out


#: Power of ``j w`` multiplying the K, D and M parts of ``S = K + j w D + (j w)^2 M``.
_POWERS = {"K": 0, "D": 1, "M": 2}


def _coupling_products(
    lq: dict[str, FloatArray],
    ql: dict[str, FloatArray],
    U: FloatArray,
    V: FloatArray,
    kinds: np.ndarray,
    B_q: FloatArray,
    C_q: FloatArray,
) -> tuple[FloatArray, list[tuple[str, int, tuple[int, int], int, int]]] | None:
    """The mode sums of :class:`SecondOrderResponse` as products ``(1 / diag S_qq) @ W``.

    The coupling rows ``[S_lq; V^T]`` and columns ``[S_ql, U F]`` are sums of ``(j w)^p X_p``;
    when no entry mixes two powers (each is a monomial: e.g. only ``M_lq`` couples the lead
    block to the modes, as at inertial hold), every product ``row_iq col_qj / S_qq`` is a
    monomial ``(j w)^(p + p') x_iq y_qj / S_qq`` and the sums over ``q`` group by the total
    power without changing a single term. Returns ``W`` (nq, m) and its column blocks
    ``(role, power, shape, start, stop)``, roles ``sig`` (the Schur complement), ``rhs`` (the
    ``B_q`` part of the right-hand side), ``cb``/``cr`` (the ``C_q`` outputs); None when an
    entry mixes powers (an expanded sum could then cancel: the factored form is used).
    """
    nq = U.shape[0]
    r = U.shape[1]
    rows = {k: np.vstack([lq[k], V.T if k == "K" else np.zeros((r, nq))]) for k in _NAMES}
    cols = {k: np.hstack([ql[k], U * (kinds == i)[None, :]]) for i, k in enumerate(_NAMES)}
    for parts in (rows, cols):
        if np.any(sum((p != 0).astype(int) for p in parts.values()) > 1):
            return None
    if not nq:
        return np.zeros((0, 0)), []
    mats: dict[tuple[str, int], FloatArray] = {}

    def add(role: str, k: int, x: FloatArray) -> None:
        if np.any(x):
            mats[(role, k)] = mats[(role, k)] + x if (role, k) in mats else x

    for a in _NAMES:
        for b in _NAMES:
            add("sig", _POWERS[a] + _POWERS[b], np.einsum("iq,qj->qij", rows[a], cols[b]))
        if np.any(B_q):
            add("rhs", _POWERS[a], np.einsum("iq,qu->qiu", rows[a], B_q))
        if np.any(C_q):
            add("cr", _POWERS[a], np.einsum("yq,qj->qyj", C_q, cols[a]))
    if np.any(B_q) and np.any(C_q):
        add("cb", 0, np.einsum("yq,qu->qyu", C_q, B_q))
    blocks, start = [], 0
    for (role, k), x in mats.items():
        size = x.shape[1] * x.shape[2]
        blocks.append((role, k, (x.shape[1], x.shape[2]), start, start + size))
        start += size
    W = np.hstack([x.reshape(nq, -1) for x in mats.values()]) if mats else np.zeros((nq, 0))
    return W, blocks


def _position_channels(
    lin: LinearModel, inputs: tuple[str, ...], outputs: tuple[str, ...]
) -> tuple[list[int], list[int], FloatArray, str]:
    """Position states, input indices and output rows of ``lin.sys`` for the channels, and
    why :class:`SecondOrderResponse` cannot evaluate them (empty when it can). Unknown
    channel names raise :class:`AcsInputError`."""
    sys, n = lin.sys, lin.second_order.M.shape[0]
    labels = list(sys.state_labels)
    pos = list(lin.roles.positions())  # from the layout (acs.model.roles), not the labels
    iu = _indices(list(sys.input_labels), inputs, "input", sys.name)
    iy = _indices(list(sys.output_labels), outputs, "output", sys.name)
    C = np.asarray(sys.C, dtype=float)[iy]
    if len(pos) != n:
        why = f"{sys.name}: {len(pos)} position states in the StateSpace but {n} second-order "
        return pos, iu, C, why + "coordinates"
    vel = np.setdiff1d(np.arange(len(labels)), pos)
    Dft = np.asarray(sys.D, dtype=float)[np.ix_(iy, iu)]
    if np.any(C[:, vel]) or np.any(Dft):
        why = (
            f"{sys.name}: outputs {list(outputs)} depend on rates or have a feedthrough (e.g. "
            "the static correction of dropped modes); SecondOrderResponse evaluates position "
            "outputs only"
        )
        return pos, iu, C, why
    return pos, iu, C, ""


def plant_response(
    lin: LinearModel,
    *,
    inputs: tuple[str, ...] | None = TORQUES,
    outputs: tuple[str, ...] | None = ATTITUDES,
) -> SecondOrderResponse | ModalResponse:
    """The fastest accurate frequency-response evaluator of an acs linear plant.

    :class:`SecondOrderResponse` (no eigen-decomposition; modes whose coupling is not of low
    rank solved densely, ``allow_dense=True``) when the outputs are positions without
    feedthrough, else :class:`~acs.analysis.freqresp.ModalResponse`. Evaluate with
    ``.frequency_response(omega)`` (rad/s, both classes; their ``__call__`` differ:
    ``omega`` against ``s``). ``inputs``/``outputs`` None: every signal.
    """
    from acs.analysis.freqresp import ModalResponse

    sys = lin.sys
    ins = tuple(sys.input_labels) if inputs is None else tuple(inputs)
    outs = tuple(sys.output_labels) if outputs is None else tuple(outputs)
    if _position_channels(lin, ins, outs)[3]:
        return ModalResponse.from_linear_model(lin, inputs=ins, outputs=outs)
    return SecondOrderResponse.from_linear_model(lin, inputs=ins, outputs=outs, allow_dense=True)


def _solve(A: ComplexArray, b: ComplexArray) -> ComplexArray:
    """Batched ``A x = b``; a singular or non-finite system gives ``inf``."""
    ok = np.all(np.isfinite(A), axis=(1, 2)) & np.all(np.isfinite(b), axis=(1, 2))
    x = np.full(b.shape, np.inf, complex)
    if np.all(ok):
        try:
            return np.linalg.solve(A, b)
        except np.linalg.LinAlgError:
            pass
    for i in np.flatnonzero(ok):
        try:
            x[i] = np.linalg.solve(A[i], b[i])
        except np.linalg.LinAlgError:
            pass
    return x


__all__ = ["SecondOrderResponse", "diagonal_plus_low_rank", "plant_response"]
