"""Issue 11 point 6: a numerical failure is not bad input -- its own class, exit 1, cause named.

The failures are injected at the numerical core (the inputs are valid, so a real model never
produces them): the test checks that the check catches them where they arise, names the
failing quantity, and that the CLI maps them to exit 1 (not 2, not a traceback) without
writing an output.
"""

from __future__ import annotations

import numpy as np
import pytest

import acs.model.linearise as lz
import acs.model.modes as modes_mod
from acs.cli.main import main
from acs.errors import AcsError, AcsInputError, AcsNumericalError
from acs.sim.open_loop import OpenLoopFailure
from tests.robust import synth


def test_numerical_error_is_not_an_input_error():
    assert issubclass(AcsNumericalError, AcsError)
    assert not issubclass(AcsNumericalError, AcsInputError)  # else the CLI would exit 2
    assert issubclass(OpenLoopFailure, AcsNumericalError)  # a non-finite simulated state
    e = AcsNumericalError("Riccati: no solution", where="m.toml")
    assert str(e) == "m.toml: Riccati: no solution"


def _nan_at(so, name: str, i: int, j: int):  # noqa: ANN001, ANN202
    arr = np.array(getattr(so, name), dtype=float)
    arr[i, j] = np.nan
    return type(so)(**{**{k: getattr(so, k) for k in ("M", "D", "K", "B")}, name: arr})


@pytest.mark.parametrize("method", ["analytic", "ad"])
def test_non_finite_linearisation_exits_1_naming_the_entry(tmp_path, monkeypatch, capsys, method):
    model = synth.write_model(tmp_path, "npz")
    monkeypatch.chdir(tmp_path)
    # K[3, 3] is the stiffness of the first non-attitude coordinate: the hinge 'wing'
    if method == "analytic":
        real = lz.second_order_model
        monkeypatch.setattr(
            lz, "second_order_model", lambda *a, **k: _nan_at(real(*a, **k), "K", 3, 3)
        )
    else:
        real_chart = lz._chart

        class Chart:
            def __init__(self, chart):  # noqa: ANN001
                self.chart = chart

            def __getattr__(self, name):  # noqa: ANN001, ANN204
                return getattr(self.chart, name)

            def f_jac(self, *a):  # noqa: ANN002, ANN202
                out = [np.array(x) for x in self.chart.f_jac(*a)]
                out[2][3, 3] = np.nan  # the K block of the Jacobian
                return out

        monkeypatch.setattr(lz, "_chart", lambda plant, op: Chart(real_chart(plant, op)))
    code = main(["linearise", str(model), "--method", method, "--out", "reports/l.npz"])
    err = capsys.readouterr().err
    assert code == 1, err
    assert "numerical failure" in err and "Traceback" not in err
    assert "non-finite K[3, 3]" in err and "'wing_phi'" in err, err
    assert err.count(str(model)) == 1, err  # the model file, named once
    assert not (tmp_path / "reports").exists()  # nothing written


def test_eigen_solver_failure_exits_1_naming_where(tmp_path, monkeypatch, capsys):
    model = synth.write_model(tmp_path, "npz")

    def fails(*a, **k):  # noqa: ANN002, ANN003, ANN202
        raise np.linalg.LinAlgError("the eigenvalue solver did not converge")

    monkeypatch.setattr(modes_mod.sla, "eigh", fails)
    code = main(["modes", str(model)])
    err = capsys.readouterr().err
    assert code == 1, err
    assert "numerical failure: acs.model.modes.system_modes" in err, err
    assert "did not converge" in err and "Traceback" not in err


def test_check_finite_passes_finite_matrices_unchanged(tmp_path):
    from acs.io.model_file import load_model
    from acs.model.nonlinear import NonlinearPlant

    plant = NonlinearPlant(load_model(synth.write_model(tmp_path, "npz")))
    tr = lz.trim(plant, lz.OperatingPoint())
    so = lz.analytic_second_order(plant, tr)
    assert lz.check_finite(so, plant, "x") is so
    with pytest.raises(AcsNumericalError, match=r"non-finite B\[4, 2\] \(row 'wing_q1', input 2\)"):
        lz.check_finite(_nan_at(so, "B", 4, 2), plant, "x")
