"""Fast callables of the nonlinear plant for time integration.

``f(x, w) -> x_dot`` evaluates the mass matrix and right-hand side and solves
``M u_dot = rhs`` (LDL^T, ``M`` is symmetric positive definite), compiled to C
(:mod:`acs.sim.compile`). ``f_graph`` is the same function as a casadi graph that can be
code-generated again inside larger functions (the integrator's compiled step blocks).
``jac(x, w)`` is its exact Jacobian, ``-M^-1 d(M a - rhs)/dx`` at ``a = u_dot`` for the
speed rows, from casadi's automatic differentiation (uncompiled: it is evaluated rarely).
Above :data:`SCALAR_LDL_MAX_SPEEDS` speeds the solve is casadi's sparse LDL node and the
Jacobian forward-mode AD evaluated numerically (:class:`ForwardJacobian`): building the
scalar forms grows as ``n^3`` and ``n x nx`` (minutes at 200 modes).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from acs.model.nonlinear import NonlinearPlant
from acs.sim.compile import CompileCost, CompileDecision, compile_function, compile_if_it_pays


class ForwardJacobian:
    """``(x, w) -> d x_dot / d x`` by forward-mode AD evaluated numerically, :data:`DIRECTIONS`
    seed columns per call, for large models (more than :data:`SCALAR_LDL_MAX_SPEEDS` speeds).

    The speed rows are ``-M^-1 d(M a - rhs)/dx`` at ``a = u_dot``, as the symbolic Jacobian
    of :func:`plant_dynamics` (exact to round-off, the same derivative), but no symbolic
    ``nu x nx`` Jacobian is built: at 200 modes that took 13-27 s (its AD on the whole mass
    matrix and right-hand side), a ``DIRECTIONS``-direction forward derivative a fraction of
    it; evaluating it costs about ``nx`` right-hand sides (a relinearisation, rare)."""

    DIRECTIONS = 16

    def __init__(
        self, *, f: ca.Function, f_mass: ca.Function, g: ca.Function, f_kin: ca.Function, nq: int
    ) -> None:
        self.f, self.f_mass, self.g, self.f_kin, self.nq = f, f_mass, g, f_kin, nq
        self.nx, self.nw, self.nu = g.size1_in(0), g.size1_in(1), g.size1_in(2)
        self._fwd = g.forward(self.DIRECTIONS)

    def __call__(self, x, w) -> np.ndarray:  # noqa: ANN001
        x = np.asarray(x, dtype=float).ravel()
        w = np.asarray(w, dtype=float).ravel()
        nq, nu, nx, k = self.nq, self.nu, self.nx, self.DIRECTIONS
        a = np.asarray(self.f(x, w)).ravel()[nq : nq + nu]
        g0 = self.g(x, w, a)
        Jg = np.empty((nu, nx))
        zw, za = np.zeros((self.nw, k)), np.zeros((nu, k))
        for j0 in range(0, nx, k):
            n = min(k, nx - j0)
            seed = np.zeros((nx, k))
            seed[j0 + np.arange(n), np.arange(n)] = 1.0
            Jg[:, j0 : j0 + n] = np.asarray(self._fwd(x, w, a, g0, seed, zw, za))[:, :n]
        J_u = -np.linalg.solve(np.asarray(self.f_mass(x, w)), Jg)
        J_kin = np.asarray(self.f_kin(x, w)[1])
        return np.vstack([J_kin[:nq], J_u, J_kin[nq:]])


@dataclass(frozen=True)
class PlantDynamics:
    f: ca.Function  #: (x, w) -> x_dot, compiled when a C compiler is available
    jac: ca.Function | ForwardJacobian  #: (x, w) -> d x_dot / d x (exact; evaluated rarely)
    compiled: bool
    f_graph: ca.Function  #: the uncompiled, code-generable form of ``f``
    #: why ``f`` is (not) compiled, when the caller gave its number of evaluations
    decision: CompileDecision | None = None


def ldl_solver(n: int) -> ca.Function:
    """``(M, r) -> M^-1 r`` for a dense symmetric positive definite ``n x n`` matrix: the
    ``L D L^T`` factorisation without pivoting, written out as scalar operations (SX), so the
    generated C is straight-line code (about 1.7x faster than casadi's sparse LDL on the
    seed satellite's 31 x 31 mass matrix, same accuracy)."""
    M = ca.SX.sym("M", n, n)
    r = ca.SX.sym("r", n)
    Lf: list[list[ca.SX]] = [[ca.SX(0)] * n for _ in range(n)]
    d: list[ca.SX] = []
    d_inv: list[ca.SX] = []
    for j in range(n):
        v = [Lf[j][k] * d[k] for k in range(j)]  # L_jk D_k
        s = M[j, j]
        for k in range(j):
            s = s - Lf[j][k] * v[k]
        d.append(s)
        d_inv.append(1.0 / s)
        for i in range(j + 1, n):
            s = M[i, j]
            for k in range(j):
                s = s - Lf[i][k] * v[k]
            Lf[i][j] = s * d_inv[j]
    z: list[ca.SX] = []
    for i in range(n):
        s = r[i]
        for k in range(i):
            s = s - Lf[i][k] * z[k]
        z.append(s)
    u: list[ca.SX] = [ca.SX(0)] * n
    for i in range(n - 1, -1, -1):
        s = z[i] * d_inv[i]
        for k in range(i + 1, n):
            s = s - Lf[k][i] * u[k]
        u[i] = s
    return ca.Function(f"acs_ldl_solve_{n}", [M, r], [ca.vertcat(*u)], {"cse": True})


#: Above this many speeds the mass-matrix solve is casadi's sparse LDL (an MX node) instead of
#: :func:`ldl_solver`'s scalar code: the scalar form has ``n^3/6`` operations to build in Python
#: and to compile (at 207 speeds, 200 modes: 94 s to build, most of an 86 MB C source), while
#: the MX node is built at once and is also the faster one in the virtual machine (1.4 ms
#: per evaluation at 207 speeds; at 57 speeds 0.13 ms against 0.23 ms for the scalar form).
SCALAR_LDL_MAX_SPEEDS = 64


def plant_dynamics(
    plant: NonlinearPlant, *, compile_rhs: bool = True, rhs_evaluations: float | None = None
) -> PlantDynamics:
    """The plant's fast callables (module notes).

    ``rhs_evaluations``: how many right-hand-side evaluations the caller expects (an
    open-loop run: four per ETDRK4 step). Given, the right-hand side is compiled only when
    the predicted compile time is below the predicted saving
    (:func:`acs.sim.compile.compile_if_it_pays`); ``None`` compiles whenever a compiler is
    available (closed-loop verification, whose runs are long and cached)."""
    L = plant.layout
    x = ca.SX.sym("x", L.nx)
    w = ca.SX.sym("w", L.nw)
    M, rhs = plant.f_mass_rhs(x, w)
    a = ca.SX.sym("a", L.nu)
    g = M @ a - rhs
    xm = ca.MX.sym("x", L.nx)
    wm = ca.MX.sym("w", L.nw)
    f_mr = ca.Function(f"acs_mass_rhs_{L.nx}", [x, w], [M, rhs])
    Mm, rm = f_mr(xm, wm)
    if L.nu <= SCALAR_LDL_MAX_SPEEDS:
        u_dot = ldl_solver(L.nu)(Mm, rm)
    else:
        u_dot = ca.solve(Mm, rm, "ldl")
    kin_x = plant.f_kin(x, w)[0]
    f_k = ca.Function("acs_kin", [x, w], [kin_x])
    kin = f_k(xm, wm)
    J_kin = plant.f_kin(xm, wm)[1]
    nq = 4 + L.ns  # kinematic rows before the speeds: quaternion and shape coordinates
    xdot = ca.vertcat(kin[:nq], u_dot, kin[nq:])
    f_graph = ca.Function("acs_xdot", [xm, wm], [xdot])
    decision = None
    if not compile_rhs:
        f, compiled = f_graph, False
    elif rhs_evaluations is None:
        f, compiled = compile_function(f_graph, opt="-O2")
    else:
        # compiled, the sparse LDL node is barely faster (eight appendages: 1.14x)
        cost = CompileCost(speedup=1.2) if L.nu > SCALAR_LDL_MAX_SPEEDS else CompileCost()
        f, compiled, decision = compile_if_it_pays(
            f_graph, opt="-O2", evaluations=rhs_evaluations, probe=_probe_point(plant), cost=cost
        )
    if L.nu > SCALAR_LDL_MAX_SPEEDS:
        g_fun = ca.Function("acs_resid", [x, w, a], [g])
        jac = ForwardJacobian(
            f=f, f_mass=ca.Function("acs_mass", [x, w], [M]), g=g_fun, f_kin=plant.f_kin, nq=nq
        )
    else:
        f_g = ca.Function("acs_resid_jac", [x, w, a], [M, ca.jacobian(g, x)])
        Mv, Jg = f_g(xm, wm, u_dot)
        J_u = -ca.solve(Mv, Jg, "lapacklu")
        J = ca.vertcat(J_kin[:nq, :], J_u, J_kin[nq:, :])
        jac = ca.Function("acs_jac", [xm, wm], [J])
    return PlantDynamics(f=f, jac=jac, compiled=compiled, f_graph=f_graph, decision=decision)


def _probe_point(plant: NonlinearPlant) -> tuple[list[float], list[float]]:
    """A valid state and input to time an evaluation at (identity attitude, at rest)."""
    L = plant.layout
    x = [0.0] * L.nx
    x[L.quat.start] = 1.0
    x[L.orbit.start] = 7.0e6  # a circular orbit, away from the Earth's singular centre
    x[L.orbit.start + 4] = 7.5e3
    return x, [0.0] * L.nw
