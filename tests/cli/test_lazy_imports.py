"""``acs --help`` and every ``acs COMMAND --help`` build the parser without the numerical stack.

Each check runs in a fresh interpreter (a subprocess), so modules imported by other tests
cannot hide an eager import. This is a structural check, not a wall-time gate: the
start-up times themselves are measured by ``tests/benchmarks/bench_startup.py``.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from acs.cli.main import COMMANDS

#: The packages whose import dominates start-up (seconds of CPU each, see the benchmark).
HEAVY = ("casadi", "control", "scipy", "matplotlib", "osqp")

_PROBE = """
import contextlib, io, json, sys
from acs.cli.main import main
with contextlib.redirect_stdout(io.StringIO()) as out:
    code = main({argv!r})
heavy = sorted(m for m in sys.modules if m.split('.')[0] in {heavy!r})
print(json.dumps({{"code": code, "heavy": heavy, "help": len(out.getvalue())}}))
"""


def _probe(argv: list[str]) -> dict[str, object]:
    src = _PROBE.format(argv=argv, heavy=HEAVY)
    done = subprocess.run([sys.executable, "-c", src], capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_top_level_help_imports_no_heavy_package() -> None:
    res = _probe(["--help"])
    assert res["code"] == 0
    assert res["help"] > 0  # the help text was printed (the probe is not vacuous)
    assert res["heavy"] == []


@pytest.mark.parametrize("command", [c.replace("_", "-") for c in COMMANDS])
def test_command_help_imports_no_heavy_package(command: str) -> None:
    res = _probe([command, "--help"])
    assert res["code"] == 0
    assert res["help"] > 0
    assert res["heavy"] == []


def test_probe_sees_heavy_imports_when_a_command_runs(tmp_path) -> None:  # noqa: ANN001
    """The probe can fail: running ``acs design`` imports casadi and control (then stops on
    the missing design file, exit 2)."""
    res = _probe(["design", str(tmp_path / "missing.toml")])
    assert res["code"] == 2
    assert {"casadi", "control"} <= {m.split(".")[0] for m in res["heavy"]}


SEED = Path(__file__).resolve().parents[2] / "models" / "seed_sat.toml"


@pytest.mark.parametrize("command", ["modes", "linearise"])
def test_modes_and_linearise_run_without_python_control(command: str, tmp_path) -> None:  # noqa: ANN001
    """``acs modes`` and ``acs linearise`` need only the matrices (``LinearModel.ss``):
    python-control (seconds of CPU to import) stays out, casadi is in (the probe sees it)."""
    argv = [command, str(SEED)]
    if command == "linearise":
        argv += ["--out", str(tmp_path / "lin.npz")]
    res = _probe(argv)
    assert res["code"] == 0
    heavy = {m.split(".")[0] for m in res["heavy"]}
    assert "casadi" in heavy and "control" not in heavy


@pytest.mark.parametrize("command", ["modes", "linearise"])
def test_modes_and_linearise_build_no_casadi_jacobian(
    command: str,
    tmp_path,
    monkeypatch,
    capsys,  # noqa: ANN001
) -> None:
    """Both commands linearise analytically (numpy jets; ``--method ad`` is the AD
    reference): no casadi Jacobian is built. Measured before the fix: ``acs modes`` at 200
    modes spent 33 of 35 s in ``casadi.jacobian`` (the AD default of ``linear_model``)."""
    import casadi

    from acs.cli.main import main

    calls: list[int] = []
    real = casadi.jacobian

    def counting(*a, **k):  # noqa: ANN002, ANN003, ANN202
        calls.append(1)
        return real(*a, **k)

    monkeypatch.setattr(casadi, "jacobian", counting)
    argv = [command, str(SEED), "--json"]
    if command == "linearise":
        argv += ["--out", str(tmp_path / "lin.npz")]
    assert main(argv) == 0
    assert calls == []
    # the control: the AD route goes through the patched function
    if command == "linearise":
        assert main([*argv, "--force", "--method", "ad"]) == 0
        assert calls
    capsys.readouterr()
