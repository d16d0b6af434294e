# ruff: noqa: E501  (fixed-width solver lines and long literal inputs)
"""Acceptance fuzz suite of issue 12: every input kind, mutated, through ``acs.cli.main.main``.

For each input kind a small valid file set is written (:mod:`tests.robust.synth`), one file
of that kind is mutated (numbers replaced by NaN/inf/1e300/0/-1/tiny/40-digit values, lines
deleted, duplicated or swapped, unknown keys, renamed keys, truncation, stray bytes; NPZ
arrays changed in value, shape and dtype, dropped or added) and the command that reads it is
run in-process. Every example must:

* return 0, 1 or 2 -- any exception escaping ``main`` (a traceback) fails the test;
* finish within :data:`EXAMPLE_TIMEOUT_S` (SIGALRM; zero hangs);
* on exit 2, name the mutated file in the one-line message (or, for an appendage data
  file whose values break the assembled model, the model file and the appendages) and
  leave no output behind
  (no new file anywhere under the run folder); on exit 1 of ``acs simulate`` (a failed
  simulation) likewise leave no output.

Examples per kind: :data:`DEFAULT_EXAMPLES` in the default run (derandomised: the same
examples every run), :data:`SLOW_EXAMPLES` in the ``slow`` run (seeded).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import signal
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

from acs.cli.main import main
from tests.robust import synth

DEFAULT_EXAMPLES = 3
SLOW_EXAMPLES = int(os.environ.get("ACS_FUZZ_EXAMPLES", "200"))
#: No single example may run longer (the tiny inputs run in seconds; a hang would not end).
EXAMPLE_TIMEOUT_S = 300

DESIGN_TOML = """schema_version = 1
name = "tiny_pd"
model = "tiny.toml"

[plant]
reference = "inertial"

[sampling]
rate_hz = 10.0
delay_s = 0.0

[controller]
family = "pd_notch"

[controller.pd]
bandwidth_hz = 0.02
zeta = 0.8

[[requirement]]
id = "rigid-gm"
quantity = "gain_margin_db"
min = 6.0
loops = ["T_x", "T_y", "T_z"]
"""

BASELINE = {
    "schema": "acs.baseline/1",
    "design": "tiny_pd",
    "values": {"input.T_x.gain_margin_db": 30.0, "input.T_x.phase_margin_deg": 60.0,
               "req.rigid-gm": 30.0},
    "senses": {"req.rigid-gm": "min"},
    "quantities": {"req.rigid-gm": "gain_margin_db"},
}  # fmt: skip


def _setup(folder: Path, source: str = "npz") -> None:
    synth.write_model(folder, source)
    synth.write_openloop(folder / "ol.toml")
    cl = synth.write_closedloop(folder / "cl.toml")
    cl.write_text(cl.read_text() + "\n[integrator]\ncompile = false\n")
    (folder / "tiny_pd.toml").write_text(DESIGN_TOML)
    (folder / "b.json").write_text(json.dumps(BASELINE, indent=1))
    synth.write_nastran(folder)


_NASTRAN = ["--units", "m-kg-s", "--out", "reports/a.npz"]
#: kind -> (modal-data source of the model, file to mutate, command line)
KINDS: dict[str, tuple[str, str, list[str]]] = {
    "model_toml": ("npz", "tiny.toml", ["modes", "tiny.toml"]),
    "nodal_npz": ("npz", "wing.npz", ["modes", "tiny.toml"]),
    "nodal_csv": ("csv", "wing.csv", ["modes", "tiny.toml"]),
    "interface_json": ("json", "wing.json", ["modes", "tiny.toml"]),
    "openloop_scenario": ("npz", "ol.toml",
                          ["simulate", "tiny.toml", "--scenario", "ol.toml", "--out", "reports/o.csv"]),
    "closedloop_scenario": ("rigid", "cl.toml",
                            ["verify", "tiny.toml", "--scenario", "cl.toml", "--out", "reports/v"]),
    "design_toml": ("npz", "tiny_pd.toml", ["design", "tiny_pd.toml", "--out", "reports/d"]),
    "baseline_json": ("npz", "b.json", ["check", "tiny_pd.toml", "--baseline", "b.json", "--no-fly"]),
    "f06": ("npz", "tiny.f06", ["import-nastran", "tiny.f06", "tiny.bdf", *_NASTRAN]),
    "pch": ("npz", "tiny.pch", ["import-nastran", "tiny.pch", "tiny.bdf", *_NASTRAN]),
    "bulk": ("npz", "tiny.bdf", ["import-nastran", "tiny.f06", "tiny.bdf", *_NASTRAN]),
}  # fmt: skip

_NUMBER = re.compile(r"(?<![A-Za-z_])[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_VALUES = ["nan", "inf", "-inf", "1e300", "-1e300", "0", "-1", "0.0", "1e-300", "-0.0", "0.5",
           "3", "1" + "0" * 40, "\"text\"", "true", "[]", "[1.0, 2.0]", "{}", "1e-7", "2.5"]  # fmt: skip
_KEYS = ["bogus_key = 1", "mass_kg = 5.0", "duration_s = 1.0", '"extra": 1,', "[extra]",
         "[[appendage]]", "GRID,99,0,1.,2.,3.", "CONM2,77,99,0,-5.0"]  # fmt: skip
_BYTES = list("0123456789.+-eE ,=[]{}\"'#\n\t*$GSx") + ["\x00", "\u00e9", "\r"]


@st.composite
def text_mutation(draw, text: str) -> str:
    for _ in range(draw(st.integers(1, 3))):
        op = draw(st.sampled_from(["number", "number", "number", "delete", "duplicate", "swap",
                                   "truncate", "insert", "rename", "bytes"]))  # fmt: skip
        lines = text.split("\n")
        if op == "number":
            spans = [m.span() for m in _NUMBER.finditer(text)]
            if spans:
                a, b = draw(st.sampled_from(spans))
                text = text[:a] + draw(st.sampled_from(_VALUES)) + text[b:]
        elif op in ("delete", "duplicate", "swap", "insert") and lines:
            i = draw(st.integers(0, len(lines) - 1))
            if op == "delete":
                del lines[i]
            elif op == "duplicate":
                lines.insert(i, lines[i])
            elif op == "swap":
                j = draw(st.integers(0, len(lines) - 1))
                lines[i], lines[j] = lines[j], lines[i]
            else:
                lines.insert(i, draw(st.sampled_from(_KEYS)))
            text = "\n".join(lines)
        elif op == "truncate":
            text = text[: draw(st.integers(0, max(0, len(text) - 1)))]
        elif op == "rename":
            keys = [m.span(1) for m in re.finditer(r"\b([a-z][a-z_]{3,})\b", text)]
            if keys:
                a, b = draw(st.sampled_from(keys))
                k = draw(st.integers(a, b - 1))
                text = text[:k] + draw(st.sampled_from("xqz_")) + text[k + 1 :]
        elif text:
            for _ in range(draw(st.integers(1, 5))):
                k = draw(st.integers(0, len(text) - 1))
                text = text[:k] + draw(st.sampled_from(_BYTES)) + text[k + 1 :]
    return text


@st.composite
def npz_mutation(draw, arrays: dict[str, np.ndarray]) -> dict[str, np.ndarray] | bytes:
    arrays = {k: np.array(v) for k, v in arrays.items()}
    for _ in range(draw(st.integers(1, 3))):
        op = draw(st.sampled_from(["value", "value", "shape", "dtype", "drop", "add", "bytes"]))
        name = draw(st.sampled_from(sorted(arrays))) if arrays else None
        if name is None:
            break
        a = arrays[name]
        if op == "value" and a.size:
            a = a.astype(float) if a.dtype.kind != "f" else a.copy()
            k = draw(st.integers(0, a.size - 1))
            a.flat[k] = draw(st.sampled_from([np.nan, np.inf, 1e300, -1.0, 0.0, 1e-300, 2**63]))
            arrays[name] = a
        elif op == "shape":
            arrays[name] = a.reshape(-1)[:-1] if a.size else np.zeros((2, 2))
        elif op == "dtype":
            arrays[name] = a.astype(draw(st.sampled_from([np.complex128, np.int8, np.str_, bool])))
        elif op == "drop":
            del arrays[name]
        elif op == "add":
            arrays[draw(st.sampled_from(["bogus", "damping", "mode_rotations"]))] = np.ones(3)
        else:
            buf = io.BytesIO()
            np.savez(buf, **arrays)
            data = bytearray(buf.getvalue())
            for _ in range(draw(st.integers(1, 8))):
                data[draw(st.integers(0, len(data) - 1))] = draw(st.integers(0, 255))
            return bytes(data)
    return arrays


class Hang(Exception):
    pass


def _alarm(signum, frame):  # noqa: ANN001
    raise Hang(f"example ran longer than {EXAMPLE_TIMEOUT_S} s")


def _files(folder: Path) -> set[Path]:
    return {p for p in folder.rglob("*") if p.is_file()}


def _run_example(kind: str, mutate: Callable[[Path], None]) -> None:
    source, target, argv = KINDS[kind]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        _setup(folder, source)
        mutate(folder / target)
        before = _files(folder)
        err = io.StringIO()
        old_cwd = os.getcwd()
        old_handler = signal.signal(signal.SIGALRM, _alarm)
        signal.alarm(EXAMPLE_TIMEOUT_S)
        try:
            os.chdir(folder)
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                code = main(argv)
        finally:
            signal.alarm(0)
            signal.signal(signal.SIGALRM, old_handler)
            os.chdir(old_cwd)
        message = err.getvalue()
        assert code in (0, 1, 2), (code, message)
        assert "Traceback" not in message, message
        if code == 2:
            # a data file's values can make the assembled model unusable: the model file
            # that names it is then named, with the appendages
            named = target in message or (
                target.startswith("wing.") and "tiny.toml" in message and "appendage" in message
            )
            assert named, f"exit 2 without naming {target}: {message!r}"
        if code == 2 or (code == 1 and argv[0] == "simulate"):
            left = sorted(str(p.relative_to(folder)) for p in _files(folder) - before)
            assert not left, f"exit {code} left {left}: {message!r}"


def _mutator(kind: str, data: st.DataObject) -> Callable[[Path], None]:
    def mutate(path: Path) -> None:
        if kind == "nodal_npz":
            with np.load(path) as z:
                arrays = {k: np.array(z[k]) for k in z.files}
            new = data.draw(npz_mutation(arrays))
            if isinstance(new, bytes):
                path.write_bytes(new)
            else:
                np.savez(path, **new)
        else:
            text = path.read_text(encoding="latin-1")
            path.write_text(data.draw(text_mutation(text)), encoding="latin-1")

    return mutate


_COMMON = dict(deadline=None, database=None, suppress_health_check=list(HealthCheck))


@pytest.fixture(autouse=True)
def _no_compile(monkeypatch):
    """Interpreted right-hand sides: no C compiler run per mutated plant (same results)."""
    monkeypatch.setenv("ACS_NO_COMPILE", "1")


@pytest.mark.parametrize("kind", sorted(KINDS))
@settings(max_examples=DEFAULT_EXAMPLES, derandomize=True, **_COMMON)
@given(data=st.data())
def test_fuzz_every_input_kind(kind, data):
    _run_example(kind, _mutator(kind, data))


@pytest.mark.slow
@pytest.mark.parametrize("kind", sorted(KINDS))
@seed(20261220)
@settings(max_examples=SLOW_EXAMPLES, **_COMMON)
@given(data=st.data())
def test_fuzz_every_input_kind_slow(kind, data):
    _run_example(kind, _mutator(kind, data))
