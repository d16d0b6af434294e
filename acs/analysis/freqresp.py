"""Fast frequency response of LTI systems from a block-diagonal modal form.

``G(x) = D + C (x I - A)^-1 B`` costs ``O(n^3)`` per frequency when solved directly (what
``control.frequency_response`` does without slycot). A flexible spacecraft is almost
diagonalisable: its ``2 n_modes`` lightly damped poles are simple and well separated, and only
the rigid-body and free-hinge poles at the origin form Jordan blocks. :class:`ModalResponse`
therefore decomposes ``A`` once (``O(n^3)``) into

.. math::

    G(x) = D + C_1 (x I - A_{11})^{-1} B_1 + \\sum_k \\frac{R_k}{x - \\lambda_k},
    \\qquad R_k = c_k b_k^T \\in \\mathbb{C}^{n_y \\times n_u},

after which every frequency costs ``O(n n_y n_u)`` (one matrix product for the whole grid)
plus a ``k x k`` solve for the small defective block ``A_11``. Steps (Bavely & Stewart 1979,
"An algorithm for computing reducing subspaces by block diagonalization"):

1. balance ``A`` (diagonal similarity, exact in floating point) to equalise row/column norms;
2. real Schur form ``A = Z T Z^T``; flag the eigenvalues whose condition number
   ``1 / |y^H x|`` exceeds ``cond_max`` (defective or nearly so: the rigid-body double poles
   at 0) and move them first (LAPACK ``dtrsen``): ``T = [[T11, T12], [0, T22]]``;
3. decouple the blocks with the Sylvester equation ``T11 X - X T22 = -T12`` (``dtrsyl``);
4. diagonalise the well-conditioned ``T22 = V diag(lambda) V^-1``; the small ``T11`` goes to
   complex triangular form for back substitution.

The same object evaluates discrete-time systems at ``x = exp(j w dt)``.

The modal form also makes a per-mode perturbation cheap (:meth:`ModalResponse.with_pole`):
moving a conjugate pole pair while keeping its numerator ``N(x) = R (x - conj p) + conj(R)
(x - p)`` fixed is the frequency/damping change of a structural mode with fixed mode shapes
(mass-normalised modal coordinates ``q'' + 2 zeta w q' + w^2 q = phi_b^T u``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import control as ct
import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from acs.analysis.channels import select_channels
from acs.analysis.freqresp_exact import (
    DIRECT_MAX_STATES,
    DirectEvaluator,
    SchurEvaluator,
    check_points,
    contour_residues,
    normwise_error,
    rigid_tolerance,
    s_image,
)
from acs.analysis.modal_form import (
    balance_system,
    block_diagonalise,
    modal_form,
)
from acs.errors import AcsInputError

if TYPE_CHECKING:
    from acs.model.linearise import LinearModel

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]

#: Default torque -> attitude channels of an acs plant (:mod:`acs.model.linearise` names).
TORQUES = ("T_x", "T_y", "T_z")
ATTITUDES = ("theta_x", "theta_y", "theta_z")

#: Default ``check_tol`` of :meth:`ModalResponse.from_statespace` (see the class docstring).
CHECK_TOL = 1e-9


@dataclass(frozen=True, kw_only=True)
class PlantMode:
    """An oscillatory pole pair of a system, as a structural mode.

    Attributes
    ----------
    index : int — index of the pole with positive imaginary part in :attr:`ModalResponse.poles`.
    name : str — dominant state of its eigenvector (``_dot`` stripped), or ``mode<k>``.
    omega : rad/s — natural frequency ``|s|`` (continuous-time equivalent for discrete systems).
    zeta : damping ratio ``-Re(s) / |s|``.
    folded_omega : rad/s — damped frequency at which the mode shows in a sampled loop (folded
        into ``[0, pi/dt]``; the damped frequency itself in a continuous loop; ``nan`` when
        not known).
    aliased : the mode's damped frequency is above the sampled loop's Nyquist frequency.
    physical : ``omega``/``zeta`` are the continuous-time (physical) values; ``False`` for
        the ``log(z)/dt`` image of a discrete pole, which folds modes above Nyquist.
    stiffness_share, damping_share : the shares ``e_K``, ``e_D`` of the mode's stiffness and
        damping that a frequency dispersion scales (1: all of it; the cantilever shares of
        :meth:`acs.design.synthesis_model.DesignPlant.dispersion_shares` for an acs design plant).
    """

    index: int
    name: str
    omega: float
    zeta: float
    folded_omega: float = float("nan")
    aliased: bool = False
    physical: bool = True
    stiffness_share: float = 1.0
    damping_share: float = 1.0

    @property
    def freq_hz(self) -> float:
        return self.omega / (2.0 * np.pi)

    @property
    def folded_hz(self) -> float:
        return self.folded_omega / (2.0 * np.pi)


class ModalResponse:
    """Frequency-response evaluator of ``G(x) = D + C (xI - A)^-1 B`` in block-diagonal form.

    Build with :meth:`from_statespace` or :meth:`from_linear_model`; evaluate with
    :meth:`frequency_response` (``omega`` in rad/s) or :meth:`__call__` (``x = s`` or ``z``).

    Accuracy, whatever the realisation. Rigid poles, ``|s| <= rigid_tol = 10 sqrt(eps)
    ||A_bal||_1`` (``s = log(z)/dt``, the tolerance over ``dt`` when discrete;
    :mod:`acs.analysis.freqresp_exact`), go to the dense block, are reported at exactly
    ``s = 0`` by :attr:`all_poles`, and are never modes. The modal sum is then checked against
    an accurate evaluator (LU solves of the system ``[[A, B], [C, 0]]`` balanced as a whole, up
    to 120 states; Schur-form back substitution above) at 16 to 44 points; if the
    normwise difference exceeds ``check_tol`` (1e-9; the 50-mode benchmark plant's modal
    sum is 1.3e-11 off, docs/analysis.md) the accurate evaluator is used instead
    (:attr:`evaluator`, :attr:`modal_error`), ``O(n^3)`` or ``O(n^2)`` per point, and the poles
    and residues behind :meth:`pair_response`, :meth:`with_pole` and :meth:`moved_pair` are
    refined by contour integration of it. Measured against mpmath on the same float matrices
    (``tests/analysis/test_realisation.py``): within 1e-12 normwise for modal, companion
    (``scipy.signal.tf2ss``) and ``control.ss(tf)`` (slycot) realisations of a rigid body plus a
    lightly damped mode, where the slycot one was off by 1.8e-5 before; no worse than 4x a dense
    LU solve plus 1e-11 under an ill-conditioned similarity, whose float matrices are
    themselves determined only that well. Physical-coordinate plants keep the fast path (seed
    satellite: modal sum within 1.5e-12 of the accurate evaluator at the check points).

    Attributes
    ----------
    poles : (m,) complex — the diagonalised poles (``s`` or ``z`` plane).
    residues : (m, ny, nu) complex — ``R_k`` of each pole.
    dense_poles : (k,) complex — eigenvalues of the defective block kept dense (as computed;
        :attr:`all_poles` puts the rigid ones at exactly 0).
    D : (ny, nu) feedthrough.
    dt : sample period (s) or 0 for continuous time.
    input_labels, output_labels : signal names.
    rigid_tol : rad/s — poles with ``|s|`` up to this are rigid (continuous-time image).
    modal_error : normwise difference of the modal sum to the accurate evaluator at the
        check points.
    """

    def __init__(
        self,
        *,
        poles: ComplexArray,
        residues: ComplexArray,
        A11: ComplexArray,
        B1: ComplexArray,
        C1: ComplexArray,
        D: FloatArray,
        dt: float,
        input_labels: tuple[str, ...],
        output_labels: tuple[str, ...],
        pole_states: tuple[tuple[str, ...], ...],
        exact: DirectEvaluator | SchurEvaluator | None = None,
        delta: tuple[ComplexArray, ComplexArray] | None = None,
        modal_error: float = 0.0,
        rigid_tol: float = 0.0,
    ) -> None:
        self.poles = poles
        self.residues = residues
        self._A11, self._B1, self._C1 = A11, B1, C1
        self.D = D
        self.dt = float(dt)
        self.input_labels = input_labels
        self.output_labels = output_labels
        self._pole_states = pole_states
        self._R_flat = residues.reshape(poles.size, len(output_labels) * len(input_labels))
        self._exact = exact
        nyu = len(output_labels) * len(input_labels)
        self._delta = delta or (np.zeros(0, complex), np.zeros((0, nyu), complex))
        self.modal_error = float(modal_error)
        self.rigid_tol = float(rigid_tol)

    @property
    def evaluator(self) -> str:
        """``"modal"`` (the fast pole-residue sum passed its self-check), ``"direct"`` (LU
        solves, ``O(n^3)`` per point) or ``"schur"`` (back substitution on the Schur form,
        ``O(n^2)`` per point, above ``DIRECT_MAX_STATES`` states)."""
        if self._exact is None:
            return "modal"
        return "direct" if isinstance(self._exact, DirectEvaluator) else "schur"

    def _copy(self, **changes: object) -> ModalResponse:
        kw: dict[str, object] = dict(
            poles=self.poles,
            residues=self.residues,
            A11=self._A11,
            B1=self._B1,
            C1=self._C1,
            D=self.D,
            dt=self.dt,
            input_labels=self.input_labels,
            output_labels=self.output_labels,
            pole_states=self._pole_states,
            exact=self._exact,
            delta=self._delta,
            modal_error=self.modal_error,
            rigid_tol=self.rigid_tol,
        )
        kw.update(changes)
        return ModalResponse(**kw)  # type: ignore[arg-type]

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_statespace(
        cls,
        sys: ct.StateSpace,
        *,
        inputs: tuple[str, ...] | None = None,
        outputs: tuple[str, ...] | None = None,
        cond_max: float = 1e6,
        check_tol: float = CHECK_TOL,
    ) -> ModalResponse:
        """Decompose ``sys`` (optionally only the named channels) once.

        Parameters
        ----------
        sys : continuous or discrete ``StateSpace``.
        inputs, outputs : signal names to keep (default: all).
        cond_max : eigenvalues with a condition number above this and a neighbour within their
            error bound go to the dense block (as do the rigid poles, ``|s| <= rigid_tol``; see
            :mod:`acs.analysis.freqresp_exact`).
        check_tol : largest normwise difference between the modal sum and the Schur-form
            solve at the check points for which the modal sum is used (else the Schur form).
        """
        sub = select_channels(sys, inputs, outputs)
        A = np.asarray(sub.A, dtype=float)
        B = np.asarray(sub.B, dtype=float)
        C = np.asarray(sub.C, dtype=float)
        D = np.asarray(sub.D, dtype=float).reshape(sub.noutputs, sub.ninputs)
        if sub.dt is True:
            raise AcsInputError(f"system {sys.name!r}: discrete with unspecified sample period")
        dt = 0.0 if sub.dt in (None, 0) else float(sub.dt)
        labels = tuple(sub.state_labels) if sub.nstates else ()
        n = A.shape[0]
        ins, outs = tuple(sub.input_labels), tuple(sub.output_labels)
        common = dict(D=D, dt=dt, input_labels=ins, output_labels=outs)
        if n == 0:
            e = np.zeros((0, sub.noutputs, sub.ninputs), complex)
            z = np.zeros((0, 0), complex)
            return cls(
                poles=np.zeros(0, complex),
                residues=e,
                A11=z,
                B1=np.zeros((0, sub.ninputs), complex),
                C1=np.zeros((sub.noutputs, 0), complex),
                pole_states=(),
                **common,  # type: ignore[arg-type]
            )
        Ab, (scale, _) = sla.matrix_balance(A, permute=False, separate=True)
        Bb = B / scale[:, None]
        Cb = C * scale[None, :]
        tol_s = rigid_tolerance(Ab, dt)
        T, Z, k, lam, V, kappa = block_diagonalise(Ab, cond_max, dt, tol_s)
        form = modal_form(T, Z, k, V, Bb, Cb)
        T11, B1, C1, residues, XV = form
        names = _pole_names(labels, scale, Z, XV, n - k)
        ev = cls(
            poles=lam.astype(complex),
            residues=residues,
            A11=T11,
            B1=B1,
            C1=C1,
            pole_states=names,
            rigid_tol=tol_s,
            **common,  # type: ignore[arg-type]
        )
        return ev._checked(A, B, C, T, Z, Bb, Cb, kappa, check_tol)

    def _checked(
        self,
        A: FloatArray,
        B: FloatArray,
        C: FloatArray,
        T: FloatArray,
        Z: FloatArray,
        Bb: FloatArray,
        Cb: FloatArray,
        kappa: FloatArray,
        check_tol: float,
    ) -> ModalResponse:
        """Self-check of the modal sum against the backward-stable Schur-form (or direct)
        solve at check points near the poles (:func:`check_points`): ``self`` with its
        error when within ``check_tol``, else the accurate evaluator with contour-refined
        poles and residues."""
        ev, n, dt, tol_s, D = self, A.shape[0], self.dt, self.rigid_tol, self.D
        ins, outs = self.input_labels, self.output_labels
        exact: DirectEvaluator | SchurEvaluator
        if n <= DIRECT_MAX_STATES:
            exact = DirectEvaluator(*balance_system(A, B, C)[:3])
        else:
            Tc, Zc = sla.rsf2csf(T, Z)
            exact = SchurEvaluator(Tc, Zc.conj().T @ Bb, Cb @ Zc)
        x = check_points(ev.poles, kappa, ev.dense_poles, dt, tol_s, check_tol)
        ref = exact(x) + D.reshape(1, -1)
        err = normwise_error(ev(x).reshape(x.size, -1), ref)
        if err <= check_tol:
            return ev._copy(modal_error=err)
        nyu = len(ins) * len(outs)
        P, R = contour_residues(exact, ev.poles, ev.dense_poles, ev._R_flat)
        return ev._copy(
            poles=P,
            residues=R.reshape(P.size, len(outs), len(ins)),
            exact=exact,
            delta=(np.zeros(0, complex), np.zeros((0, nyu), complex)),
            modal_error=err,
        )

    @classmethod
    def from_linear_model(
        cls,
        lin: LinearModel,
        *,
        inputs: tuple[str, ...] = TORQUES,
        outputs: tuple[str, ...] = ATTITUDES,
    ) -> ModalResponse:
        """Evaluator of an acs linear plant, by default the 3x3 torque -> attitude transfer."""
        return cls.from_statespace(lin.sys, inputs=inputs, outputs=outputs)

    # ------------------------------------------------------------------ evaluation
    @property
    def ninputs(self) -> int:
        return len(self.input_labels)

    @property
    def noutputs(self) -> int:
        return len(self.output_labels)

    @property
    def dense_poles(self) -> ComplexArray:
        return np.diag(self._A11).copy()

    @property
    def all_poles(self) -> ComplexArray:
        """Every pole, diagonal and dense (``s`` or ``z`` plane). Rigid poles (``|s| <=
        rigid_tol``) are reported at exactly ``s = 0`` (``z = 1``): a realisation that split
        them (``+-j 1e-8`` rad/s) would otherwise announce a feature there (a frequency grid
        reaching down to it, a phase crossing of the huge rigid-body gain) that a realisation
        with exact double integrators does not have. The response itself is not changed."""
        dense = self.dense_poles
        rigid = np.abs(s_image(dense, self.dt)) <= self.rigid_tol
        dense[rigid] = 1.0 if self.dt else 0.0
        return np.concatenate([dense, self.poles])

    def variable(self, omega: FloatArray) -> ComplexArray:
        """``s = j omega`` (continuous) or ``z = exp(j omega dt)`` (discrete)."""
        w = np.asarray(omega, dtype=float)
        return np.exp(1j * w * self.dt) if self.dt else 1j * w

    def frequency_response(self, omega: FloatArray | float) -> ComplexArray:
        """``G`` at the frequencies ``omega`` (rad/s): shape ``(len(omega), ny, nu)``."""
        return self(self.variable(np.atleast_1d(np.asarray(omega, dtype=float))))

    def __call__(self, x: ComplexArray | complex) -> ComplexArray:
        """``G(x)`` at the complex points ``x`` (``s`` or ``z``): shape ``(len(x), ny, nu)``.

        ``inf`` within ``rigid_tol`` of the rigid poles (``s = 0``, ``z = 1``), as for exact
        double integrators, whichever realisation split them (see :attr:`all_poles`)."""
        out = self._evaluate(np.atleast_1d(np.asarray(x, dtype=complex)))
        if self.rigid_tol and self._A11.size:
            at0 = np.abs(s_image(np.atleast_1d(np.asarray(x, complex)), self.dt)) <= self.rigid_tol
            if np.any(at0) and np.any(np.abs(s_image(self.dense_poles, self.dt)) <= self.rigid_tol):
                out[at0] = np.inf
        return out

    def _evaluate(self, x: ComplexArray) -> ComplexArray:
        ny, nu = self.noutputs, self.ninputs
        out = np.empty((x.size, ny * nu), complex)
        out[:] = self.D.reshape(1, -1)
        if self._exact is not None:
            out += self._exact(x)
            dp, dR = self._delta
            if dp.size:
                with np.errstate(divide="ignore", invalid="ignore"):
                    out += (1.0 / (x[:, None] - dp[None, :])) @ dR
            return out.reshape(x.size, ny, nu)
        if self.poles.size:
            with np.errstate(divide="ignore", invalid="ignore"):
                inv = 1.0 / (x[:, None] - self.poles[None, :])
            out += inv @ self._R_flat
        k = self._A11.shape[0]
        if k and x.size <= 4:  # scalar calls (root finding): one small solve per point
            for i, xi in enumerate(x):
                try:
                    yi = np.linalg.solve(xi * np.eye(k) - self._A11, self._B1)
                except np.linalg.LinAlgError:
                    yi = np.full((k, nu), np.inf, complex)
                with np.errstate(invalid="ignore"):
                    out[i] += (self._C1 @ yi).ravel()
        elif k:
            # Back substitution on the upper-triangular (complex Schur) block, vectorised over x:
            # y_i = (B1_i + sum_{j>i} T_ij y_j) / (x - T_ii); 1/0 -> inf on a pole.
            T = self._A11
            y = np.empty((x.size, k, nu), complex)
            with np.errstate(divide="ignore", invalid="ignore"):
                for i in range(k - 1, -1, -1):
                    acc = np.broadcast_to(self._B1[i], (x.size, nu)).copy()
                    if i < k - 1:
                        acc += np.einsum("j,wju->wu", T[i, i + 1 :], y[:, i + 1 :, :])
                    y[:, i, :] = acc / (x - T[i, i])[:, None]
                out += (self._C1[None] @ y).reshape(x.size, -1)
        return out.reshape(x.size, ny, nu)

    # ------------------------------------------------------------------ modes
    def continuous_poles(self, poles: ComplexArray | None = None) -> ComplexArray:
        """Poles mapped to the ``s`` plane (``log(z) / dt`` for a discrete system)."""
        p = self.poles if poles is None else np.asarray(poles, complex)
        if not self.dt:
            return p
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.log(p) / self.dt  # z = 0 (delay states) -> -inf

    def modes(self, *, zeta_max: float = 0.3, omega_min: float = 0.0) -> tuple[PlantMode, ...]:
        """Oscillatory pole pairs with damping ``< zeta_max`` above ``omega_min`` (rad/s),
        sorted by frequency. Each is named after the most dominant state of its eigenvector
        not already naming a lower mode (coupled modes share coordinates)."""
        s = self.continuous_poles()
        found = []
        for i, p in enumerate(s):
            wn = abs(p)
            if p.imag <= 0.0 or not np.isfinite(wn) or wn <= omega_min:
                continue
            zeta = -p.real / wn
            if zeta < zeta_max:
                found.append((wn, zeta, i))
        found.sort()
        used: set[str] = set()
        out = []
        for wn, zeta, i in found:
            cands = self._pole_states[i] or (f"mode{i + 1}",)
            name = next((c for c in cands if c not in used), None)
            if name is None:
                k = 2
                while f"{cands[0]}#{k}" in used:
                    k += 1
                name = f"{cands[0]}#{k}"
            used.add(name)
            out.append(PlantMode(index=i, name=name, omega=float(wn), zeta=float(zeta)))
        return tuple(out)

    def partner(self, index: int) -> int:
        """Index of the complex-conjugate partner of pole ``index``."""
        p = self.poles[index]
        d = np.abs(self.poles - np.conj(p))
        d[index] = np.inf
        j = int(np.argmin(d))
        if d[j] > 1e-6 * max(1.0, abs(p)):
            raise ValueError(f"pole {p} has no conjugate partner")
        return j

    def moved_pair(self, index: int, pole: complex) -> tuple[int, complex, ComplexArray]:
        """Partner index, new pole and new residue of pair ``index`` moved to ``pole``.

        The pair's numerator ``N(x) = R (x - conj p) + conj(R) (x - p)`` is kept: with
        ``R' = a + j b``, ``a = Re R`` and ``b = (Re(R conj p) - a Re p') / Im p'``.
        """
        j = self.partner(index)
        p, pn = self.poles[index], complex(pole)
        if abs(pn.imag) < 1e-300:
            raise ValueError("the new pole must be complex")
        if np.sign(pn.imag) != np.sign(p.imag):
            pn = np.conj(pn)
        R = self.residues[index]
        a = R.real
        c = (R * np.conj(p)).real
        return j, pn, a + 1j * (c - a * pn.real) / pn.imag

    def pair_response(
        self, index: int, x: ComplexArray, *, pole: complex | None = None
    ) -> ComplexArray:
        """Contribution ``R/(x - p) + conj(R)/(x - conj p)`` of pair ``index`` at the points
        ``x`` (``(len(x), ny, nu)``), optionally with the pair moved to ``pole``."""
        x = np.atleast_1d(np.asarray(x, complex))
        if pole is None:
            j, p, R = self.partner(index), self.poles[index], self.residues[index]
        else:
            j, p, R = self.moved_pair(index, pole)
        q, Rq = np.conj(p), np.conj(R)
        with np.errstate(divide="ignore", invalid="ignore"):
            return R[None] / (x - p)[:, None, None] + Rq[None] / (x - q)[:, None, None]

    def with_pole(self, index: int, pole: complex) -> ModalResponse:
        """A copy with the pole pair ``index`` (and its conjugate) moved to ``pole`` with the
        pair's numerator kept (:meth:`moved_pair`). ``pole`` is in the plane of :attr:`poles`
        (``s``, or ``z`` for discrete systems)."""
        j, pn, Rn = self.moved_pair(index, pole)
        poles = self.poles.copy()
        residues = self.residues.copy()
        p, R = complex(poles[index]), residues[index].copy()
        poles[index], poles[j] = pn, np.conj(pn)
        residues[index], residues[j] = Rn, np.conj(Rn)
        delta = None
        if self._exact is not None:  # Schur evaluator: add the new pair, remove the old one
            dp, dR = self._delta
            add_p = np.array([pn, np.conj(pn), p, np.conj(p)])
            add_R = np.stack([Rn, np.conj(Rn), -R, -np.conj(R)]).reshape(4, -1)
            delta = (np.concatenate([dp, add_p]), np.concatenate([dR, add_R]))
        return self._copy(poles=poles, residues=residues, delta=delta)

    def pole_from_mode(self, omega: float, zeta: float) -> complex:
        """Pole (upper half plane, ``s`` or ``z``) of a mode with natural frequency ``omega``
        (rad/s) and damping ratio ``zeta < 1``."""
        s = complex(-zeta * omega, omega * np.sqrt(1.0 - zeta * zeta))
        return complex(np.exp(s * self.dt)) if self.dt else s


def _pole_names(
    labels: tuple[str, ...], scale: np.ndarray, Z: np.ndarray, XV: np.ndarray, m: int
) -> tuple[tuple[str, ...], ...]:
    """States of each diagonal pole's eigenvector, most dominant first (original coordinates;
    a state and its ``_dot`` rate count as one coordinate)."""
    if not labels:
        return tuple((f"mode{i + 1}",) for i in range(m))
    x_full = np.abs(scale[:, None] * (Z @ XV))
    coords = [lab.removesuffix("_dot") for lab in labels]
    names: list[tuple[str, ...]] = []
    for i in range(m):
        best: dict[str, float] = {}
        for j in np.argsort(-x_full[:, i])[:8]:
            best.setdefault(coords[j], float(x_full[j, i]))
        names.append(tuple(best))
    return tuple(names)


def frequency_response(
    model: ct.StateSpace | LinearModel,
    omega: FloatArray,
    *,
    inputs: tuple[str, ...] | None = None,
    outputs: tuple[str, ...] | None = None,
) -> ComplexArray:
    """``G(j omega)`` of ``model`` (the named channels, default all), shape
    ``(len(omega), ny, nu)``.

    An acs :class:`~acs.model.linearise.LinearModel` is evaluated by
    :func:`acs.analysis.freqresp_so.plant_response` (the second-order solve, no
    eigen-decomposition, whenever the outputs are positions); a ``StateSpace`` by
    :class:`ModalResponse`: one ``O(n^3)`` decomposition, then ``O(n)`` per frequency."""
    if isinstance(model, ct.StateSpace):
        ev = ModalResponse.from_statespace(model, inputs=inputs, outputs=outputs)
        return ev.frequency_response(omega)
    from acs.analysis.freqresp_so import plant_response

    return plant_response(model, inputs=inputs, outputs=outputs).frequency_response(omega)


__all__ = [
    "ATTITUDES",
    "TORQUES",
    "ModalResponse",
    "PlantMode",
    "frequency_response",
    "select_channels",
]
