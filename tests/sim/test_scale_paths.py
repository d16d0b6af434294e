"""Open-loop runs whose right-hand side is not compiled give the states of compiled ones,
and the scale paths (sparse LDL solve, forward-mode Jacobian, unrolled interval) give the
states of the small-model paths; the user is told whether the right-hand side is compiled.

All on the seed satellite (69 states), the scale paths forced on by lowering their
thresholds: the second formulation of each is the oracle.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

import acs.sim.integrator as integrator
import acs.sim.plant_dynamics as pdyn
from acs.cli.main import main
from acs.io.model_file import load_model
from acs.model.nonlinear import NonlinearPlant
from acs.sim.open_loop import InputSegment, OpenLoopRun, simulate_open_loop

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "models" / "seed_sat.toml"


@pytest.fixture(scope="module")
def plant() -> NonlinearPlant:
    return NonlinearPlant(load_model(SEED), gravity_gradient=False)


def _run(plant: NonlinearPlant) -> OpenLoopRun:
    L = plant.layout
    x0 = np.zeros(L.nx)
    x0[0] = 1.0
    x0[L.u.start : L.u.start + 3] = np.deg2rad([0.5, -0.3, 0.2])
    x0[L.orbit.start], x0[L.orbit.start + 4] = 7.0e6, 7.5e3
    w = np.zeros(L.nw)
    w[3] = 0.5  # hinge torque (N m): moves the panel, forcing relinearisations
    seg = InputSegment(t_start=0.0, t_end=0.2, w=w)
    return OpenLoopRun(x0=x0, duration=0.5, output_step=0.05, segments=(seg,), step=0.0025)


def _states(plant: NonlinearPlant, monkeypatch: pytest.MonkeyPatch, **env: str) -> np.ndarray:
    with monkeypatch.context() as m:
        for k in ("ACS_NO_COMPILE", "ACS_COMPILE"):
            m.delenv(k, raising=False)
        for k, v in env.items():
            m.setenv(k, v)
        res = simulate_open_loop(plant, _run(plant))
    return res.x, res


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    """Largest difference relative to each column's (state's) own size: the states range
    from modal coordinates (~1e-6) to the orbit radius (7e6 m)."""
    scale = np.max(np.abs(b), axis=0, keepdims=True)
    return float(np.max(np.abs(a - b) / np.where(scale > 0, scale, 1.0)))


@pytest.mark.skipif(shutil.which("gcc") is None and shutil.which("cc") is None, reason="no cc")
def test_not_compiled_equals_compiled(plant, monkeypatch):
    x_vm, r_vm = _states(plant, monkeypatch, ACS_NO_COMPILE="1")
    x_c, r_c = _states(plant, monkeypatch, ACS_COMPILE="always")
    assert not r_vm.compiled and r_c.compiled
    assert r_vm.compile_decision is not None and "ACS_NO_COMPILE" in r_vm.compile_decision.reason
    # The C code does the VM's IEEE operations in the same order (-O2, no fast-math, no FMA
    # contraction on x86-64's baseline ISA), so the states agree to round-off: 1e-13
    # relative per state leaves room for libm differences amplified over 200 steps (measured 0).
    assert _rel(x_vm, x_c) < 1e-13


def test_sparse_ldl_and_forward_jacobian_equal_the_small_model_paths(plant, monkeypatch):
    monkeypatch.setenv("ACS_NO_COMPILE", "1")
    ref = pdyn.plant_dynamics(plant, compile_rhs=False)
    monkeypatch.setattr(pdyn, "SCALAR_LDL_MAX_SPEEDS", 10)  # the seed has 34 speeds
    big = pdyn.plant_dynamics(plant, compile_rhs=False)
    assert isinstance(big.jac, pdyn.ForwardJacobian) and not isinstance(ref.jac, type(big.jac))
    run = _run(plant)
    x, w = run.x0 + 1e-3, run.segments[0].w
    x[:4] /= np.linalg.norm(x[:4])
    # the same derivative by AD, then the same solve with M (cond ~2e4): round-off times
    # cond(M) ~ 4e-12 relative at most (measured 1.1e-16)
    J_ref, J_big = np.asarray(ref.jac(x, w)), np.asarray(big.jac(x, w))
    assert _rel(J_big, J_ref) < 4e-12
    f_ref, f_big = (np.asarray(d.f(x, w)).ravel() for d in (ref, big))
    assert _rel(f_big, f_ref) < 4e-12  # sparse LDL vs scalar LDL of the same M
    x_ref = simulate_open_loop(plant, run).x
    x_big = simulate_open_loop(plant, run).x  # SCALAR_LDL_MAX_SPEEDS still 10
    # 200 steps of a bounded, non-chaotic motion: the per-evaluation round-off above grows
    # at most linearly (measured 1.5e-13, per state)
    assert _rel(x_big, x_ref) < 1e-10


def test_unrolled_interval_is_bit_identical_to_mapaccum(plant, monkeypatch):
    monkeypatch.setenv("ACS_NO_COMPILE", "1")
    dyn = pdyn.plant_dynamics(plant, compile_rhs=False)
    run = _run(plant)
    segs = (integrator.Segment(n=7, h=0.001, which=0), integrator.Segment(n=30, h=0.0025, which=1))
    out = []
    for unroll in (False, True):
        integ = integrator.IntervalIntegrator(dyn.f, dyn.jac, segs, unroll=unroll)
        assert integ.unroll is unroll
        integ.W[:] = run.segments[0].w
        integ.relinearise(run.x0, integ.W[0])
        out.append(integ.advance(run.x0).copy())
    # the same step function on the same numbers, only called differently
    np.testing.assert_array_equal(out[1], out[0])
    assert np.max(np.abs(out[0][-1] - run.x0)) > 0  # it moved


def test_cli_says_whether_it_compiles(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("ACS_NO_COMPILE", "1")
    scen = tmp_path / "s.toml"
    scen.write_text(
        "schema_version = 1\nduration_s = 0.2\noutput_step_s = 0.1\nintegrator_step_s = 0.01\n"
        "gravity_gradient = false\n[initial]\nomega_deg_s = [0.0, 0.1, 0.0]\n"
    )
    out = tmp_path / "r.csv"
    assert main(["simulate", str(SEED), "--scenario", str(scen), "--out", str(out), "--json"]) == 0
    cap = capsys.readouterr()
    lines = [ln for ln in cap.err.splitlines() if ln.startswith("acs simulate: acs_xdot:")]
    assert len(lines) == 1 and "not compiled" in lines[0] and "ACS_NO_COMPILE" in lines[0]
    doc = json.loads(cap.out)
    assert doc["compile"]["compiled"] is False and doc["compiled_rhs"] is False
    assert "ACS_NO_COMPILE" in doc["compile"]["reason"]
