"""Disk margins: loop-at-a-time, multiloop and input-output (Seiler, Packard & Gahinet 2020).

A disk margin ``alpha`` with skew ``sigma`` guarantees stability for every simultaneous gain
and phase variation ``f`` in the disk

``D(alpha, sigma) = { (1 + (1 - sigma)/2 delta) / (1 - (1 + sigma)/2 delta) : |delta| < alpha }``

inserted in the loop(s). For a loop ``L`` with ``S = (I + L)^-1`` it is

``alpha = 1 / max_w mu_Delta( S + (sigma - 1)/2 I )``

with ``Delta`` one complex scalar per channel (multiloop) or ``1 / max_w |S + (sigma - 1)/2|``
for a single loop (``sigma = 0``: the balanced ``(S - T)/2``; ``1``: ``S``; ``-1``: ``T``).
This is exactly what ``control.disk_margins`` computes (its formulas for the real-axis
intercepts ``gamma_min, gamma_max`` and the phase margin are reproduced in
:func:`disk_gain_phase`); here it runs on the fast modal evaluator and the mode-resolving grid,
and the multiloop ``mu`` needs no slycot: its standard upper bound
``inf_D sigma_max(D M D^-1)`` over positive diagonal ``D`` is minimised directly (convex in
``log D``; gradient ``sigma (|u_i|^2 - |v_i|^2)`` from the top singular vectors, then a
derivative-free polish). For up to three loops the bound equals ``mu`` (Doyle 1982; Packard &
Doyle 1993), so the multiloop margin is exact there and conservative beyond.

**Input-output** (:func:`io_disk_margin`; MATLAB ``diskmargin(P, C)``'s ``MMIO``): one
independent disk factor on every plant input *and* every plant output at once. Each factor
``f = (1 + a delta)/(1 - b delta)`` (``a = (1 - sigma)/2``, ``b = (1 + sigma)/2``) is the LFT
``x' = x + w``, ``w = delta z``, ``z = x + b w``; closing the loop around all of them gives
the ``(nu + ny)`` square matrix of :func:`io_matrix`,
``[[S_i - a I, -S_i K], [P S_i, S_o - a I]]``, and ``alpha = 1 / max_w mu`` over
``nu + ny`` complex scalar blocks. For one input and one output the two factors multiply;
since ``log D(alpha, sigma)`` is convex the worst split is symmetric, so the io margin of
``L`` is the plain disk margin of ``-sqrt(-L)`` (tests/analysis/test_io_disk.py). With more
than three blocks the bound may be conservative: :func:`mu_lower_bound` at the worst
frequency then brackets the true margin, ``[alpha, alpha_max]``.

The worst frequency is refined by bounded scalar minimisation between its grid neighbours.
As with every margin here, the nominal closed loop must be stable; the caller checks.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import minimize, minimize_scalar

from acs.analysis.freqresp import ComplexArray, FloatArray
from acs.analysis.results import Result, array_field
from acs.errors import AcsInputError

MatrixLoopFunction = Callable[[FloatArray], ComplexArray]


@dataclass(frozen=True, kw_only=True)
class DiskMargin(Result):
    """A disk margin and the gain/phase variations it guarantees.

    Attributes
    ----------
    name : loop label (``"input/T_x"`` loop-at-a-time, ``"input"`` multiloop).
    channels : the channels perturbed simultaneously.
    multiloop : independent simultaneous perturbations in all ``channels``.
    skew : ``sigma``.
    alpha : disk size (``inf`` if no frequency limits it).
    omega : rad/s where the smallest disk occurs.
    gain_margin : ``(gamma_min, gamma_max)`` gain factors of the disk's real-axis intercepts.
    gain_margin_db : the same in dB (``gamma_min`` < 0 dB < ``gamma_max``).
    phase_margin_deg : ``+-`` phase variation guaranteed.
    method : ``"exact"`` or ``"mu upper bound"`` (more than three loops: conservative).
    omega_grid, alpha_curve : disk margin versus frequency (plots; not exported). For the
        multiloop case, points where ``mu`` was not needed carry the cheaper, conservative
        ``1 / sigma_max``.
    alpha_max : when ``method`` is ``"mu upper bound"`` (input-output margin): an upper
        bound of the true margin (``1 / mu`` lower bound at ``omega``), so the true margin
        lies in ``[alpha, alpha_max]``; ``None`` otherwise.
    """

    name: str
    channels: tuple[str, ...]
    multiloop: bool
    skew: float
    alpha: float
    omega: float
    gain_margin: tuple[float, float]
    gain_margin_db: tuple[float, float]
    phase_margin_deg: float
    method: str
    omega_grid: FloatArray = array_field()
    alpha_curve: FloatArray = array_field()
    alpha_max: float | None = None


def disk_gain_phase(alpha: float, skew: float = 0.0) -> tuple[float, float, float]:
    """Real-axis intercepts ``(gamma_min, gamma_max)`` of the disk and its phase margin (deg).

    ``gamma_min = (1 - alpha (1 - sigma)/2) / (1 + alpha (1 + sigma)/2)``,
    ``gamma_max = (1 + alpha (1 - sigma)/2) / (1 - alpha (1 + sigma)/2)`` (``inf`` when the
    denominator is <= 0), ``cos(phi) = (1 + gamma_min gamma_max) / (gamma_min + gamma_max)``
    (Seiler et al. 2020, eqs. for ``D(alpha, sigma)``; the same as ``control.disk_margins``).
    """
    if not np.isfinite(alpha):
        return 0.0, float("inf"), 180.0
    a, s = float(alpha), float(skew)
    gmin = (1.0 - 0.5 * a * (1.0 - s)) / (1.0 + 0.5 * a * (1.0 + s))
    den = 1.0 - 0.5 * a * (1.0 + s)
    if den <= 0.0:
        gmax = float("inf")
        c = gmin  # the disk is the half plane Re f > gamma_min
    else:
        gmax = (1.0 + 0.5 * a * (1.0 - s)) / den
        c = (1.0 + gmin * gmax) / (gmin + gmax)
    phase = float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))
    return float(gmin), float(gmax), phase


def _db(g: float) -> float:
    if g <= 0.0:
        return float("-inf")
    return float(20.0 * np.log10(g)) if np.isfinite(g) else float("inf")


def _check_skew(skew: float) -> float:
    s = float(skew)
    if not np.isfinite(s):
        raise AcsInputError(f"disk-margin skew must be finite, got {skew!r}")
    return s


def _result(
    name: str,
    channels: tuple[str, ...],
    multiloop: bool,
    skew: float,
    alpha: float,
    omega: float,
    method: str,
    grid: np.ndarray,
    curve: np.ndarray,
) -> DiskMargin:
    gmin, gmax, ph = disk_gain_phase(alpha, skew)
    return DiskMargin(
        name=name,
        channels=channels,
        multiloop=multiloop,
        skew=skew,
        alpha=float(alpha),
        omega=float(omega),
        gain_margin=(gmin, gmax),
        gain_margin_db=(_db(gmin), _db(gmax)),
        phase_margin_deg=ph,
        method=method,
        omega_grid=np.asarray(grid, float),
        alpha_curve=np.asarray(curve, float),
    )


def _refine_peak(
    g: Callable[[float], float], omega: FloatArray, i: int, best: float, rtol: float
) -> tuple[float, float]:
    """Maximise ``g`` between the grid neighbours of its grid maximum ``omega[i]`` (value
    ``best``); the larger of the two and its frequency."""
    w_best = float(omega[i])
    a, b = omega[max(i - 1, 0)], omega[min(i + 1, omega.size - 1)]
    if b > a:
        r = minimize_scalar(
            lambda w: -g(w), bounds=(a, b), method="bounded", options={"xatol": rtol * b}
        )
        if -r.fun > best:
            return float(-r.fun), float(r.x)
    return best, w_best


def siso_disk_margin(
    f: Callable[[FloatArray], ComplexArray],
    omega: FloatArray,
    *,
    skew: float = 0.0,
    name: str = "loop",
    channel: str = "",
) -> DiskMargin:
    """Disk margin of the SISO loop ``f`` (``omega -> L(j omega)``) on the grid ``omega``."""
    skew = _check_skew(skew)
    omega = np.asarray(omega, float)

    def inv_alpha(L: ComplexArray) -> FloatArray:
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.abs(1.0 / (1.0 + L) + 0.5 * (skew - 1.0))

    # |L| = inf (a pole of the loop on the axis) gives S = 0 exactly; an indeterminate
    # value (nan) carries no information and is skipped.
    m = inv_alpha(f(omega))
    m = np.where(np.isnan(m), -np.inf, m)
    i = int(np.argmax(m))
    best, w_best = _refine_peak(
        lambda w: float(inv_alpha(f(np.array([w])))[0]), omega, i, float(m[i]), 1e-12
    )
    with np.errstate(divide="ignore"):
        curve = np.where(np.isfinite(m), 1.0 / m, np.nan)  # skipped points: nan
    alpha = 1.0 / best if best > 0.0 else float("inf")
    return _result(
        name, (channel,) if channel else (), False, skew, alpha, w_best, "exact", omega, curve
    )


def mu_upper_bound(M: ComplexArray, x0: FloatArray | None = None) -> tuple[float, FloatArray]:
    """``inf_D sigma_max(D M D^-1)`` over positive diagonal ``D = diag(exp(x), 1)``.

    Returns the bound and the optimal ``x`` (length ``n - 1``; warm start for the next call).
    Any ``D`` gives an upper bound on ``mu`` for complex scalar blocks; the optimum equals
    ``mu`` for ``n <= 3``.
    """
    M = np.asarray(M, complex)
    n = M.shape[0]
    if n == 1:
        return float(abs(M[0, 0])), np.zeros(0)

    def scaled(x: FloatArray) -> ComplexArray:
        d = np.exp(np.append(np.clip(x, -50.0, 50.0), 0.0))
        return (d[:, None] * M) / d[None, :]

    def fg(x: FloatArray) -> tuple[float, FloatArray]:
        U, s, Vh = np.linalg.svd(scaled(x))
        u, v = U[:, 0], Vh[0].conj()
        g = s[0] * (np.abs(u) ** 2 - np.abs(v) ** 2)
        return float(s[0]), g[:-1]

    def top(x: FloatArray) -> float:
        return float(np.linalg.svd(scaled(x), compute_uv=False)[0])

    if x0 is None or len(x0) != n - 1:
        # Osborne-style start: equalise row and column norms of |M|.
        # In log space, clipped like ``scaled``: a decoupled channel (a zero row or column
        # off the diagonal) would otherwise drive its scaling to 0 or inf.
        A = np.abs(M)
        lx = np.zeros(n)
        for _ in range(20):
            d = np.exp(lx)
            R = A * (d[:, None] / d[None, :])
            r = R.sum(axis=1) - np.diag(R)
            c = R.sum(axis=0) - np.diag(R)
            lx = lx + 0.5 * (np.log(np.maximum(c, 1e-300)) - np.log(np.maximum(r, 1e-300)))
            lx = np.clip(lx - lx[-1], -50.0, 50.0)
        x0 = lx[:-1]
    r1 = minimize(fg, x0, jac=True, method="BFGS", options={"gtol": 1e-12, "maxiter": 200})
    r2 = minimize(
        top,
        r1.x,
        method="Nelder-Mead",
        options={"xatol": 1e-10, "fatol": 1e-14 * max(r1.fun, 1e-300), "maxiter": 2000},
    )
    cands = [(top(x0), x0), (float(r1.fun), r1.x), (float(r2.fun), r2.x)]
    val, x = min(cands, key=lambda t: t[0])
    return val, np.asarray(x, float)


def _mu_scan(
    m_of: Callable[[FloatArray], ComplexArray], omega: FloatArray, M: ComplexArray
) -> tuple[float, float, FloatArray, FloatArray | None]:
    """``max_w mu(M(j w))`` (upper bound) over the grid ``omega`` (``M`` on it), refined
    between the grid neighbours of the worst point. Frequencies are visited in decreasing
    ``sigma_max(M)`` (an upper bound of ``mu``) and the scan stops once it drops below the
    largest ``mu`` bound found. Returns the peak, its frequency, the bound per grid point
    (``1 / sigma_max`` where ``mu`` was not needed) and the optimal log-scaling there."""
    n = M.shape[1]
    # ub[i] >= mu(M_i) always (any D); tightened with the latest optimal D, batched.
    ub = np.linalg.svd(M, compute_uv=False)[:, 0]
    done = np.zeros(ub.size, bool)
    best, ib, xb = -1.0, 0, None
    x_warm = None
    while True:
        open_ = np.flatnonzero(~done & (ub > best * (1.0 + 1e-9)))
        if not open_.size:
            break
        i = int(open_[np.argmax(ub[open_])])
        mu, x_warm = mu_upper_bound(M[i], x_warm)
        ub[i], done[i] = mu, True
        if mu > best:
            best, ib, xb = mu, i, x_warm
        if n > 1:
            d = np.exp(np.append(x_warm, 0.0))
            rest = np.flatnonzero(~done)
            Ms = (d[None, :, None] * M[rest]) / d[None, None, :]
            ub[rest] = np.minimum(ub[rest], np.linalg.svd(Ms, compute_uv=False)[:, 0])
    if n > 1:
        best, w_best = _refine_peak(
            lambda w: mu_upper_bound(m_of(np.array([w]))[0], xb)[0], omega, ib, best, 1e-10
        )
    else:
        best, w_best = _refine_peak(
            lambda w: float(abs(m_of(np.array([w]))[0, 0, 0])), omega, ib, best, 1e-12
        )
    return best, w_best, ub, xb


def multiloop_disk_margin(
    F: MatrixLoopFunction,
    omega: FloatArray,
    *,
    skew: float = 0.0,
    name: str = "loop",
    channels: tuple[str, ...] = (),
) -> DiskMargin:
    """Multiloop disk margin of the square MIMO loop ``F`` (``omega -> L``, ``(nw, n, n)``):
    ``1 / max_w mu(S + (sigma - 1)/2 I)``, one complex scalar block per channel."""
    skew = _check_skew(skew)
    omega = np.asarray(omega, float)
    n = F(omega[:1]).shape[1]
    eye = np.eye(n)

    def m_of(w: FloatArray) -> ComplexArray:
        return np.linalg.inv(eye[None] + F(w)) + 0.5 * (skew - 1.0) * eye[None]

    best, w_best, curve_inv, _ = _mu_scan(m_of, omega, m_of(omega))
    with np.errstate(divide="ignore"):
        curve = 1.0 / curve_inv
    alpha = 1.0 / best if best > 0.0 else float("inf")
    method = "exact" if n <= 3 else "mu upper bound"
    return _result(name, channels, True, skew, alpha, w_best, method, omega, curve)


PlantControllerFunction = Callable[[FloatArray], tuple[ComplexArray, ComplexArray]]


def io_matrix(P: ComplexArray, K: ComplexArray, skew: float = 0.0) -> ComplexArray:
    """The matrix whose ``mu`` gives the input-output disk margin, ``(nw, nu + ny, nu + ny)``.

    ``P`` ``(nw, ny, nu)``, ``K`` ``(nw, nu, ny)`` with the loop closed as ``u = -K y``. The
    disk factor ``f = (1 + a delta) / (1 - b delta)`` (``a = (1 - sigma)/2``, ``b = (1 +
    sigma)/2``) on each signal ``x`` is ``x' = x + w``, ``w = delta z``, ``z = x + b w``;
    with one such factor on every plant input ``u`` and output ``y`` the closed loop from
    ``(w_u, w_y)`` to ``(z_u, z_y)`` is ``[[S_i - a I, -S_i K], [P S_i, S_o - a I]]``,
    ``S_i = (I + K P)^-1``, ``S_o = (I + P K)^-1`` (its diagonal blocks are the one-sided
    matrices ``S + (sigma - 1)/2 I``; the signs of the off-diagonal blocks do not change
    ``mu``)."""
    P, K = np.asarray(P, complex), np.asarray(K, complex)
    nu, ny = K.shape[1], P.shape[1]
    a = 0.5 * (1.0 - float(skew))
    Si = np.linalg.inv(np.eye(nu)[None] + K @ P)
    So = np.linalg.inv(np.eye(ny)[None] + P @ K)
    top = np.concatenate([Si - a * np.eye(nu)[None], -Si @ K], axis=2)
    bottom = np.concatenate([P @ Si, So - a * np.eye(ny)[None]], axis=2)
    return np.concatenate([top, bottom], axis=1)


def io_disk_margin(
    PK: PlantControllerFunction,
    omega: FloatArray,
    *,
    skew: float = 0.0,
    name: str = "io",
    channels: tuple[str, ...] = (),
) -> DiskMargin:
    """Input-output disk margin: independent disk perturbations of every plant input **and**
    every plant output at once (MATLAB ``diskmargin(P, C)``, output ``MMIO``; Seiler, Packard
    & Gahinet 2020, "input-output disk margin").

    ``PK``: ``omega -> (P, K)`` with the loop closed as ``u = -K y`` (shapes as in
    :func:`io_matrix`). ``alpha = 1 / max_w mu(io_matrix)`` over ``nu + ny`` complex scalar
    blocks; grid points where ``P`` or ``K`` is not finite (an integrator at ``w = 0``) are
    skipped. With more than three blocks the ``mu`` bound is conservative; ``alpha_max``
    then bounds the true margin from above (a ``mu`` lower bound at the worst frequency).
    """
    skew = _check_skew(skew)
    omega = np.asarray(omega, float)

    def m_of(w: FloatArray) -> ComplexArray:
        with np.errstate(all="ignore"):
            return io_matrix(*PK(w), skew)

    M = m_of(omega)
    ok = np.all(np.isfinite(M), axis=(1, 2))
    omega, M = omega[ok], M[ok]
    if not omega.size:
        raise AcsInputError(f"{name}: no frequency with a finite plant and controller response")
    n = M.shape[1]
    best, w_best, curve_inv, xb = _mu_scan(m_of, omega, M)
    with np.errstate(divide="ignore"):
        curve = 1.0 / curve_inv
    alpha = 1.0 / best if best > 0.0 else float("inf")
    method = "exact" if n <= 3 else "mu upper bound"
    res = _result(name, channels, True, skew, alpha, w_best, method, omega, curve)
    if n > 3 and best > 0.0:
        Mw = m_of(np.array([w_best]))[0]
        lb, _ = mu_lower_bound(Mw, mu_upper_bound(Mw, xb)[1], starts=1)
        res = replace(res, alpha_max=1.0 / lb if lb > 0.0 else float("inf"))
    return res


def mu_lower_bound(
    M: ComplexArray, x: FloatArray | None = None, *, starts: int = 4, seed: int = 0
) -> tuple[float, ComplexArray]:
    """``max rho(M Q)`` over diagonal unitary ``Q`` (local search): a lower bound on ``mu``
    for complex scalar blocks (equal to ``mu`` at the global maximum, Doyle 1982).

    Returns the bound and ``diag(Q)``: with ``lambda`` the eigenvalue of ``M Q`` of largest
    modulus, ``Delta = Q / lambda`` (every ``|delta_i| = 1 / bound``) makes ``I - M Delta``
    singular. Started from the phases of the top singular vectors ``u, v`` of ``D M D^-1``
    (``D = diag(exp(x), 1)``, the optimal scaling of :func:`mu_upper_bound` if given, else
    ``I``): ``Q = diag(v_i / u_i)`` aligns them, so at the optimal ``D`` (where
    ``|u_i| = |v_i|``) ``rho(M Q)`` already equals the upper bound unless ``sigma_max`` is
    repeated; then from ``starts`` seeded random phases; Nelder-Mead on ``n - 1`` phases.
    """
    M = np.asarray(M, complex)
    n = M.shape[0]
    if n == 1:
        return float(abs(M[0, 0])), np.ones(1, complex)

    def q_of(th: FloatArray) -> ComplexArray:
        return np.exp(1j * np.append(0.0, th))

    def rho(th: FloatArray) -> float:
        return float(np.max(np.abs(np.linalg.eigvals(M * q_of(th)[None, :]))))

    d = np.exp(np.append(np.clip(x, -50.0, 50.0), 0.0)) if x is not None else np.ones(n)
    U, _, Vh = np.linalg.svd((d[:, None] * M) / d[None, :])
    ph = np.angle(Vh[0].conj()) - np.angle(U[:, 0])
    x0s = [ph[1:] - ph[0]]
    rng = np.random.default_rng(seed)
    x0s += [rng.uniform(-np.pi, np.pi, n - 1) for _ in range(starts)]
    best, xb = -1.0, x0s[0]
    for x0 in x0s:
        r = minimize(
            lambda t: -rho(t),
            x0,
            method="Nelder-Mead",
            options={"xatol": 1e-10, "fatol": 1e-14, "maxiter": 400 * n},
        )
        for v, x in ((-float(r.fun), r.x), (rho(x0), x0)):
            if v > best:
                best, xb = v, np.asarray(x, float)
    return best, q_of(xb)


__all__ = [
    "DiskMargin",
    "disk_gain_phase",
    "io_disk_margin",
    "io_matrix",
    "mu_lower_bound",
    "mu_upper_bound",
    "multiloop_disk_margin",
    "siso_disk_margin",
]
