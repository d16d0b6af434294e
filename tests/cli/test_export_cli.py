"""``acs export`` and ``acs verify --controller c`` end to end."""

from __future__ import annotations

import json
import math
import subprocess
from pathlib import Path

import pytest

from acs.cli.main import main
from acs.export.sil import CFLAGS, find_compiler
from acs.io.export_file import schema
from acs.io.json_schema import validate
from tests.export.test_sil import _flat

ROOT = Path(__file__).resolve().parents[2]
needs_cc = pytest.mark.skipif(find_compiler() is None, reason="no C compiler (cc/gcc)")

SHORT = """
schema_version = 1
name = "short_step"
duration_s = 8.0

[reference]
kind = "hold"
quaternion = [0.9999996192, 0.0008726646, 0.0, 0.0]   # 0.1 deg about x

[initial]
quaternion = [1.0, 0.0, 0.0, 0.0]
{controller}
"""
PD_LAW = """
[controller]
kind = "pd"
bandwidth_hz = 0.05
damping = 0.7
sample_period_s = 0.1
"""


def test_export_writes_every_format(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "x"
    args = ["export", str(ROOT / "designs/seed_pd_notch.toml"), "--out", str(out)]
    for f in ("json", "mat", "h", "c"):
        args += ["--format", f]
    assert main(args) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == ["controller.json", "controller.mat", "seed_pd_notch.c", "seed_pd_notch.h",
                     "seed_pd_notch_constants.h"]  # fmt: skip
    assert validate(json.loads((out / "controller.json").read_text()), schema()) == []
    assert "wrote" in capsys.readouterr().out
    # never overwritten outside reports/ without --force
    assert main(args[:4]) == 2
    assert "exists" in capsys.readouterr().err
    assert main([*args[:4], "--force"]) == 0


@needs_cc
def test_export_mpc_c_writes_law_and_osqp(tmp_path: Path) -> None:
    code = main(["export", str(ROOT / "designs/seed_mpc.toml"), "--format", "c", "--out",
                 str(tmp_path)])  # fmt: skip
    assert code == 0
    assert {"seed_mpc.c", "seed_mpc.h", "osqp"} <= {p.name for p in tmp_path.iterdir()}
    assert (tmp_path / "osqp" / "seed_mpc_workspace.c").is_file()
    # the law itself is strict C99 (OSQP's headers included)
    inc = [f"-I{tmp_path / 'osqp'}", f"-I{tmp_path / 'osqp/inc/public'}"]
    subprocess.run([find_compiler(), *CFLAGS, *inc, "-c", str(tmp_path / "seed_mpc.c"), "-o",
                    str(tmp_path / "m.o")], check=True)  # fmt: skip
    assert main(["export", str(ROOT / "designs/seed_mpc.toml"), "--format", "c", "--out",
                 str(tmp_path)]) == 2  # fmt: skip


def _verify(tmp_path: Path, target: str, scn: Path, controller: str, capsys) -> dict:  # noqa: ANN001
    out = tmp_path / controller
    code = main(["verify", target, "--scenario", str(scn), "--out", str(out), "--json",
                 "--progress", "never", "--controller", controller])  # fmt: skip
    assert code == 0
    return json.loads(capsys.readouterr().out)


@needs_cc
@pytest.mark.parametrize(
    ("target", "law"),
    [("models/seed_sat.toml", PD_LAW), ("designs/seed_lqg.toml", "")],
    ids=["static-pd-test-law", "seed_lqg"],
)
def test_verify_controller_c_flies_like_python(
    tmp_path: Path, capsys: pytest.CaptureFixture, target: str, law: str
) -> None:
    scn = tmp_path / "s.toml"
    scn.write_text(SHORT.format(controller=law))
    py = _verify(tmp_path, str(ROOT / target), scn, "python", capsys)
    c = _verify(tmp_path, str(ROOT / target), scn, "c", capsys)
    assert c["controller"] == py["controller"] + "_c"
    mp, mc = _flat(py["metrics"]), _flat(c["metrics"])
    assert mp.keys() == mc.keys()
    for k in mp:  # 1e-9 relative, the SIL acceptance figure
        assert math.isclose(mc[k], mp[k], rel_tol=1e-9, abs_tol=1e-300), k


def test_design_writes_the_export_data(tmp_path: Path) -> None:
    out = tmp_path / "d"
    assert main(["design", str(ROOT / "designs/seed_lqg.toml"), "--out", str(out),
                 "--no-check"]) == 0  # fmt: skip
    names = {p.name for p in out.iterdir()}
    assert {"controller.json", "controller.mat", "seed_lqg_constants.h"} <= names
    doc = json.loads((out / "controller.json").read_text())
    assert validate(doc, schema()) == [] and doc["family"] == "lqg"
