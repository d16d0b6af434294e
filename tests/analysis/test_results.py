"""JSON export conventions of the result objects, and the numerical core's import rule."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from acs.analysis.loop import LoopPoint
from acs.analysis.results import Result, array_field, to_builtin


@dataclass(frozen=True, kw_only=True)
class Demo(Result):
    gm: float
    pole: complex
    at: LoopPoint
    pair: tuple[float, float]
    data: np.ndarray = array_field()


def test_export_conventions():
    d = Demo(
        gm=np.inf,
        pole=complex(-1, 2),
        at=LoopPoint.OUTPUT,
        pair=(-np.inf, np.nan),
        data=np.arange(3.0),
    )
    assert d.to_dict() == {"gm": "inf", "pole": [-1.0, 2.0], "at": "output", "pair": ["-inf", None]}
    assert d.to_dict(arrays=True)["data"] == [0.0, 1.0, 2.0]
    doc = json.loads(d.to_json())
    assert doc["schema"] == "acs.analysis/1" and doc["kind"] == "Demo"
    assert to_builtin(np.float32(1.5)) == 1.5 and to_builtin(np.int64(3)) == 3
    assert to_builtin(np.bool_(True)) is True


def test_numerical_core_does_not_import_matplotlib_or_plotting():
    """acs.analysis imports neither matplotlib nor acs.plotting (python-control itself pulls
    matplotlib in, so this reads the import statements rather than sys.modules)."""
    root = Path(__file__).resolve().parents[2] / "acs" / "analysis"
    for path in sorted(root.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            for n in names:
                assert not n.startswith(("matplotlib", "acs.plotting", "acs.io")), (path, n)
    code = "import sys, acs.analysis; print('acs.plotting' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_numerical_core_reads_and_writes_no_files():
    root = Path(__file__).resolve().parents[2] / "acs" / "analysis"
    for path in sorted(root.glob("*.py")):
        text = path.read_text()
        for bad in ("open(", ".write_text(", ".read_text(", "np.save", "np.load"):
            assert bad not in text, (path.name, bad)
