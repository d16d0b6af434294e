"""The MPC in C (OSQP embedded code): strict C99 law, no heap, the Python commands to the QP
tolerance on a recorded flight, and SIL flights (slow)."""

from __future__ import annotations

import math
import subprocess
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from acs.design.mpc import MpcController
from acs.export.mpc_code import mpc_inputs
from acs.export.sil import c_controller, find_compiler
from tests.export.conftest import bundled, excitation
from tests.export.recording import fly
from tests.export.test_ccode import HEAP
from tests.export.test_sil import _flat

pytestmark = pytest.mark.skipif(find_compiler() is None, reason="no C compiler (cc/gcc)")


def _design():  # noqa: ANN202
    """The seed MPC without its wall-clock limit: under the 0.05 s limit the Python solver's
    outcome depends on the machine load (the C has the fixed iteration cap only)."""
    d = bundled("seed_mpc")[2].details
    return replace(d, settings=replace(d.settings, time_limit=0.0))


class Recorder(MpcController):
    def __init__(self, design) -> None:  # noqa: ANN001
        super().__init__(design, name="seed_mpc")
        self.Y: list[np.ndarray] = []
        self.U: list[np.ndarray] = []

    def step(self, measurement, t):  # noqa: ANN001, ANN201
        cmd = super().step(measurement, t)
        idx = [measurement.names.index(n) for n in mpc_inputs(self.design)]
        self.Y.append(np.array(measurement.y[idx]))
        self.U.append(np.array(cmd.torque))
        return cmd


@pytest.fixture(scope="module")
def c_mpc(tmp_path_factory: pytest.TempPathFactory):  # noqa: ANN201
    build = tmp_path_factory.mktemp("mpc")
    # compile_mpc compiles the law itself with -std=c99 -Wall -Wextra -Werror -pedantic
    return c_controller(MpcController(_design(), name="seed_mpc"), build_dir=build), build


def test_mpc_c_has_no_heap_use(c_mpc) -> None:  # noqa: ANN001
    _, build = c_mpc
    objs = sorted(Path(build).glob("*.o"))
    assert len(objs) > 5  # the law + OSQP's sources + the workspace
    for obj in objs:
        undefined = subprocess.run(["nm", "-u", str(obj)], check=True, capture_output=True,
                                   text=True).stdout.split()  # fmt: skip
        assert not [s for s in undefined if s in HEAP], (obj.name, undefined)


def _qp_tolerance() -> float:
    # OSQP stops at eps_abs = eps_rel = 1e-6 on the normalised QP; the two solvers (Python
    # with adaptive rho, embedded with fixed rho) stop at different iterates within it:
    # commands agree to 1e-5 of the torque bound (measured 7e-7 N m over the slew)
    return 1e-5 * max(_design().settings.torque_max)


def test_mpc_c_equals_python_on_excitation(c_mpc) -> None:  # noqa: ANN001
    c, _ = c_mpc
    py = MpcController(_design(), name="seed_mpc")
    Y = excitation(300, len(c.input_names), seed=5)
    names = c.input_names
    Y[:, [names.index(f"alpha_ref_{a}") for a in "xyz"]] *= 1e-2
    c.reset()
    from tests.export.conftest import measurement

    U = np.array([py.step(measurement(names, y), 0.0).torque for y in Y])
    Uc = np.array([c.step_vector(y) for y in Y])
    assert np.abs(U).max() > 0.25  # the excitation drives the torque box
    np.testing.assert_allclose(Uc, U, rtol=0, atol=_qp_tolerance())


@pytest.mark.slow
def test_mpc_c_equals_python_on_recorded_flight(c_mpc) -> None:  # noqa: ANN001
    c, _ = c_mpc
    rec = Recorder(_design())
    fly("seed_mpc", rec, 0)
    assert rec.stats["steps"] == rec.stats["status: solved"] >= 2000
    c.reset()
    Uc = np.array([c.step_vector(y) for y in rec.Y])
    np.testing.assert_allclose(Uc, np.array(rec.U), rtol=0, atol=_qp_tolerance())


@pytest.mark.slow
@pytest.mark.parametrize("scenario", [0, 1])
def test_mpc_sil_metrics_agree_with_python(scenario: int) -> None:
    py = fly("seed_mpc", MpcController(_design(), name="seed_mpc"), scenario)
    c = fly("seed_mpc", c_controller(MpcController(_design(), name="seed_mpc")), scenario)
    mp, mc = _flat(py.summary()["metrics"]), _flat(c.summary()["metrics"])
    # 2e-3 relative: the per-sample command differences (~1e-6 N m, the QP tolerance)
    # against hold torques of ~1e-3 N m (measured worst 6e-4, torque_peak in the hold)
    for k in mp:
        assert math.isclose(mc[k], mp[k], rel_tol=2e-3, abs_tol=1e-9), (k, mc[k], mp[k])
    assert py.passed == c.passed
