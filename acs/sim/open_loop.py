"""Open-loop simulation of the nonlinear plant with piecewise-constant inputs.

The inputs are held constant over segments; the state is sampled on a fixed output grid.
Every output row carries the total energy (kinetic + elastic + hinge spring; gravity
gradient excluded: with an orbit it is not conserved) and the angular momentum about the
system centre of mass in inertial axes, so conservation can be checked from the file.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from acs.blas import small_matrix_threads
from acs.errors import AcsInputError, AcsNumericalError
from acs.model.nonlinear import NonlinearPlant
from acs.model.spec import FloatArray
from acs.sim.budget import check_budget
from acs.sim.compile import CompileDecision
from acs.sim.etd import RelinPolicy
from acs.sim.integrator import IntervalIntegrator, Segment
from acs.sim.plant_dynamics import PlantDynamics, plant_dynamics
from acs.sim.refresh import NonStiffRefresh, RefreshGate


@dataclass(frozen=True, kw_only=True)
class InputSegment:
    """Inputs (nonlinear layout ``w``) held on ``[t_start, t_end)``."""

    t_start: float
    t_end: float
    w: FloatArray


@dataclass(frozen=True, kw_only=True)
class OpenLoopRun:
    """What to simulate: initial state, input segments (zero elsewhere), timing."""

    x0: FloatArray
    duration: float
    output_step: float
    segments: tuple[InputSegment, ...] = ()
    step: float = 0.0025  # integrator step (s); see acs.sim.etd
    policy: RelinPolicy = field(default_factory=RelinPolicy)
    #: skip the refreshes of a non-stiff linear part that has not changed (acs.sim.refresh);
    #: None: the thresholds of ``policy`` alone
    refresh: NonStiffRefresh | None = field(default_factory=NonStiffRefresh)

    def __post_init__(self) -> None:
        for name in ("duration", "output_step", "step"):
            v = getattr(self, name)
            if not np.isfinite(v) or v <= 0:
                raise AcsInputError(f"{name} must be > 0, got {v}")
        if self.output_step > self.duration:
            raise AcsInputError(
                f"output_step {self.output_step} s exceeds duration {self.duration} s"
            )
        check_budget(
            duration=self.duration,
            step=self.step,
            step_field="integrator_step_s (or --step)",
            output_step=self.output_step,
        )
        _check_grid(self)


@dataclass(frozen=True, kw_only=True)
class OpenLoopResult:
    t: FloatArray  # (nt,)
    x: FloatArray  # (nt, nx)
    w: FloatArray  # (nt, nw): inputs applied from each output time on
    energy: FloatArray  # (nt,)
    momentum: FloatArray  # (nt, 3)
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    n_relinearisations: int
    compiled: bool  #: the right-hand side runs compiled (C)
    #: threshold crossings at which the non-stiff refresh gate kept the linear part
    n_refresh_skipped: int = 0
    #: hinge name -> first time (s) its angle left the model's angle_limits (the model has
    #: no end stops: the motion continues, the crossing is reported)
    limit_crossings: dict[str, float] = field(default_factory=dict)
    #: the whole step loop runs compiled (long runs, see :data:`COMPILE_MIN_STEPS`)
    compiled_loop: bool = False
    #: why the right-hand side is (not) compiled for this run (acs.sim.compile)
    compile_decision: CompileDecision | None = None

    def columns(self) -> tuple[list[str], np.ndarray]:
        """Named columns for CSV output."""
        names = (
            ["t"]
            + list(self.state_names)
            + list(self.input_names)
            + ["energy", "H_x", "H_y", "H_z", "H_norm"]
        )
        data = np.column_stack(
            [
                self.t,
                self.x,
                self.w,
                self.energy,
                self.momentum,
                np.linalg.norm(self.momentum, axis=1),
            ]
        )
        return names, data


def _check_grid(run: OpenLoopRun) -> None:
    """The time grid: duration a multiple of the output step, segment ends on the grid."""
    n_out = round(run.duration / run.output_step)
    if abs(n_out * run.output_step - run.duration) > 1e-9 * run.duration:
        raise AcsInputError(
            f"duration_s = {run.duration:g} s is not a multiple of output_step_s = "
            f"{run.output_step:g} s"
        )
    for k, seg in enumerate(run.segments, start=1):
        for name, t in (("t_start_s", seg.t_start), ("t_end_s", seg.t_end)):
            step = t / run.output_step
            if abs(step - round(step)) > 1e-9 and t < run.duration:
                raise AcsInputError(
                    f"input {k}: {name} = {t:g} s is not on the output grid (output_step_s = "
                    f"{run.output_step:g} s): inputs change only at output times"
                )


def _inputs_at(run: OpenLoopRun, t: float, nw: int) -> np.ndarray:
    w = np.zeros(nw)
    for seg in run.segments:
        if seg.t_start <= t < seg.t_end:
            w = w + seg.w
    return w


#: Output samples are batched into one casadi call until it has about this many steps (an
#: output step of 40 integrator steps is one call; 1 step per sample gives 32 per call).
#: Larger calls would waste work: the call is recomputed from a refresh point.
STEPS_PER_CALL = 32
#: The step loop is compiled to C (with the right-hand side) only for runs of at least this
#: many integrator steps; shorter runs call the compiled right-hand side from casadi's
#: virtual machine (compiling the loop costs tens of seconds once per model and step).
COMPILE_MIN_STEPS = 400_000


def _inputs_per_step(run: OpenLoopRun, t0: float, h: float, n: int, nw: int) -> np.ndarray:
    """``(n, nw)``: the inputs held over each of ``n`` steps of ``h`` from ``t0``."""
    t_mid = t0 + (np.arange(n) + 0.5) * h
    W = np.zeros((n, nw))
    for seg in run.segments:
        on = (t_mid >= seg.t_start) & (t_mid < seg.t_end)
        W[on] += seg.w
    return W


def _engine(dyn: PlantDynamics, *, h: float, n_steps: int, compile: bool) -> IntervalIntegrator:
    """The closed-loop engine's interval integrator (acs.sim.integrator) over
    ``n_steps`` steps of ``h``: the ETDRK4 matrices are its inputs (set once per
    relinearisation), the steps a ``mapaccum`` loop compiled to C with the right-hand side
    when a compiler is available (acs.sim.compile)."""
    segments = (Segment(n=n_steps, h=h, which=1),)
    # a chain of step calls: a mapaccum would repeat the eight nx x nx matrices for each of
    # the call's steps (hundreds at small steps: 8 x 181^2 x 123 doubles = 260 MB per call
    # for eight appendages); the states are bit-identical (acs.sim.integrator)
    return IntervalIntegrator(
        dyn.f,
        dyn.jac,
        segments,
        f_graph=dyn.f_graph,
        compile=compile and dyn.compiled,
        unroll=True,
    )


class OpenLoopFailure(AcsNumericalError):
    """The integration produced a non-finite state: the time and the state are named."""

    def __init__(self, message: str, *, t: float, state: dict[str, float]) -> None:
        self.t, self.state = t, state
        shown = list(state.items())[:12]
        detail = ", ".join(f"{k} = {v:.6g}" for k, v in shown)
        more = f", ... ({len(state)} states)" if len(state) > len(shown) else ""
        super().__init__(f"t = {t:.6g} s: {message} (state: {detail}{more})")


def _check_finite(x: np.ndarray, prev: np.ndarray | None, t: float, names: tuple[str, ...]) -> None:
    """Stop the run at the first non-finite state, naming it and the last finite state."""
    if np.all(np.isfinite(x)):
        return
    bad = [names[i] for i in np.flatnonzero(~np.isfinite(x))]
    if prev is None:
        raise OpenLoopFailure(
            f"the initial state is not finite in {bad[:6]}",
            t=t,
            state=dict(zip(names, x.tolist(), strict=True)),
        )
    raise OpenLoopFailure(
        f"the state became non-finite in {bad[:6]}{' ...' if len(bad) > 6 else ''} (inputs or "
        "initial conditions far beyond the model's range?); last finite state",
        t=t,
        state=dict(zip(names, prev.tolist(), strict=True)),
    )


def _invariants(
    plant: NonlinearPlant, X: np.ndarray, t: np.ndarray, names: tuple[str, ...]
) -> tuple[np.ndarray, np.ndarray]:
    """Total energy and angular momentum at every output sample (both must be finite)."""
    n = X.shape[0]
    T, V = (np.array(a).ravel() for a in plant.f_energy.map(n)(X.T))
    E = T + V
    H = np.array(plant.f_momentum.map(n)(X.T)).T
    bad = np.flatnonzero(~np.isfinite(E) | ~np.all(np.isfinite(H), axis=1))
    if bad.size:
        k = int(bad[0])
        raise OpenLoopFailure(
            "the total energy or angular momentum is not finite (the state overflows the "
            "energy terms)",
            t=float(t[k]),
            state=dict(zip(names, X[k].tolist(), strict=True)),
        )
    return E, H


def _store(
    X: np.ndarray, k: int, rows: np.ndarray, quat: slice, t: np.ndarray, names: tuple[str, ...]
) -> int:
    """Store ``rows`` as the samples after ``k`` (quaternions normalised); the run stops at
    the first non-finite one (:class:`OpenLoopFailure`, naming the last finite state)."""
    n = rows.shape[0]
    bad = np.flatnonzero(~np.all(np.isfinite(rows), axis=1))
    good = int(bad[0]) if bad.size else n
    X[k + 1 : k + 1 + good] = rows[:good]
    q = X[k + 1 : k + 1 + good, quat]
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    if bad.size:
        _check_finite(rows[good], X[k + good], float(t[k + 1 + good]), names)
    return n


def _march(
    X: np.ndarray,
    run: OpenLoopRun,
    integ: IntervalIntegrator,
    gate: RefreshGate,
    *,
    layout,  # noqa: ANN001 - the plant's StateLayout
    sub: int,
    per_call: int,
    progress,  # noqa: ANN001
) -> None:
    """Fill ``X`` (row 0 set) on the output grid: one casadi call per ``per_call`` samples."""
    L = layout
    n_out = X.shape[0] - 1
    h = run.output_step / sub
    t = np.arange(n_out + 1) * run.output_step
    names = tuple(L.state_names())
    k = 0
    while k < n_out:
        integ.W[:] = _inputs_per_step(run, t[k], h, per_call * sub, L.nw)
        if integ.x_lin is None or gate.needed(X[k], integ.x_lin):
            integ.relinearise(X[k], integ.W[0])
            gate.linearised(X[k], integ.W[0])
        with np.errstate(all="ignore"):
            rows = integ.advance(X[k])[sub - 1 :: sub]  # the output samples of this call
        x_lin = integ.x_lin
        assert x_lin is not None
        n = min(per_call, n_out - k)
        n = _store(X, k, rows[:n], L.quat, t, names)
        cut = gate.first_needed(X[k + 1 : k + n], x_lin)  # not the call's last sample
        if cut is not None:
            n = cut + 1  # refresh at this sample: the rest of the call is recomputed
        k += n
        if progress is not None:
            progress(k, n_out)


def _limit_crossings(plant: NonlinearPlant, X: np.ndarray, t: np.ndarray) -> dict[str, float]:
    """First time each hinge leaves its ``angle_limits`` (no end stop is modelled)."""
    L = plant.layout
    crossings = {}
    hinged = [p.spec for p in plant.parts if p.spec.hinged]
    for i, app in enumerate(hinged):
        if app.phi_limits is None:
            continue
        phi = X[:, L.s.start + i]
        out = np.flatnonzero((phi < app.phi_limits[0]) | (phi > app.phi_limits[1]))
        if out.size:
            crossings[app.name] = float(t[out[0]])
    return crossings


def simulate_open_loop(
    plant: NonlinearPlant, run: OpenLoopRun, *, progress=None, tell=None
) -> OpenLoopResult:
    """Integrate ``plant`` from ``run.x0`` (ETDRK4, compiled right-hand side).

    ``run.refresh`` skips the refreshes of a non-stiff linear part that has not changed
    (:mod:`acs.sim.refresh`); the linear algebra runs with one BLAS thread for small models
    (:mod:`acs.blas`).

    Segment boundaries must fall on the output grid (they are checked) so that the
    zero-order hold is exact. Each casadi call advances several output samples
    (:data:`STEPS_PER_CALL` steps); the linear part is refreshed at the first output sample
    where the hinge angles or rates have moved past ``run.policy`` (the rest of that call
    is recomputed from there), so the refresh points are those of one call per sample.
    The right-hand side is compiled only when that pays for this run's number of steps
    (:func:`acs.sim.compile.compile_if_it_pays`); ``tell(message)`` hears the decision.
    """
    L = plant.layout
    n_out = int(round(run.duration / run.output_step))  # the grid: checked by OpenLoopRun
    sub = max(1, int(np.ceil(run.output_step / run.step - 1e-9)))
    h = run.output_step / sub
    # ETDRK4: four right-hand-side evaluations per step (acs.sim.etd.etd_step)
    dyn = plant_dynamics(plant, rhs_evaluations=4.0 * n_out * sub)
    if tell is not None and dyn.decision is not None:
        tell(dyn.decision.message())  # before the run: whether it waits for a compiler
    per_call = max(1, min(n_out, STEPS_PER_CALL // sub))
    integ = _engine(dyn, h=h, n_steps=per_call * sub, compile=n_out * sub >= COMPILE_MIN_STEPS)
    gate = RefreshGate(
        dyn.jac,
        h=h,
        angle_idx=np.arange(L.s.start, L.s.start + L.nh),
        rate_idx=np.arange(L.u.start, L.u.start + 3 + L.nh),
        policy=run.policy,
        gate=run.refresh,
        quat=L.quat,
    )
    integ.jac = gate.jacobian  # the refresh's Jacobian, seen by the gate too
    t = np.arange(n_out + 1) * run.output_step
    X = np.empty((n_out + 1, L.nx))
    W = np.empty((n_out + 1, L.nw))
    X[0] = run.x0
    names = tuple(L.state_names())
    _check_finite(X[0], None, 0.0, names)
    # the march and the invariants at every output sample (numpy's small products: with
    # two BLAS threads the hub + panel run took 2.6x the CPU of one, measured quiet)
    with small_matrix_threads(L.nx):
        _march(X, run, integ, gate, layout=L, sub=sub, per_call=per_call, progress=progress)
        for k in range(n_out + 1):
            W[k] = _inputs_at(run, t[k] + 1e-12, L.nw)
        E, H = _invariants(plant, X, t, names)
    return OpenLoopResult(
        n_refresh_skipped=gate.n_skipped,
        limit_crossings=_limit_crossings(plant, X, t),
        t=t,
        x=X,
        w=W,
        energy=E,
        momentum=H,
        state_names=tuple(L.state_names()),
        input_names=tuple(L.input_names()),
        n_relinearisations=integ.n_relin,
        compiled=dyn.compiled,
        compiled_loop=integ.compiled,
        compile_decision=dyn.decision,
    )
