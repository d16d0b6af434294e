"""The generated C library: strict C99, no heap, same commands as the Python controller."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest

from acs.export.c_literals import c_array
from acs.export.ccode import c_library, sections_c_library
from acs.export.sil import CFLAGS, CController, c_controller, compile_shared, find_compiler
from tests.export.conftest import LINEAR, PD, bundled, excitation, python_commands
from tests.export.recording import recorded

CC = find_compiler()
needs_cc = pytest.mark.skipif(CC is None, reason="no C compiler (cc/gcc) on this system")

HEAP = ("malloc", "calloc", "realloc", "free", "aligned_alloc")

# A harness with no I/O: it steps the controller over an embedded input sequence and
# compares with the embedded Python commands; malloc & co. abort, so any heap use fails.
HARNESS = """\
#include <stdlib.h>
#include "{c}.h"
#include "data.h"
void *malloc(size_t n) {{ (void)n; abort(); }}
void *calloc(size_t n, size_t m) {{ (void)n; (void)m; abort(); }}
void *realloc(void *p, size_t n) {{ (void)p; (void)n; abort(); }}
void free(void *p) {{ if (p) abort(); }}
int main(void)
{{
    {c}_state s;
    double u[{P}_N_OUTPUTS], err = 0.0, d;
    int k, i;
    {c}_init(&s);
    for (k = 0; k < N_STEPS; ++k) {{
        {c}_step(&s, Y[k], u);
        for (i = 0; i < {P}_N_OUTPUTS; ++i) {{
            d = u[i] - U[k][i];
            if (d < 0) d = -d;
            if (d > err) err = d;
        }}
    }}
    return err <= TOL ? 0 : 1;
}}
"""


def _build(tmp: Path, name: str, Y: np.ndarray, U: np.ndarray, tol: float) -> Path:
    _, _, _, ex = bundled(name)
    files = c_library(ex)
    c = next(f for f in files if f.endswith(".c"))[:-2]
    for f, text in files.items():
        (tmp / f).write_text(text)
    data = [f"#define N_STEPS {Y.shape[0]}", f"#define TOL {tol!r}"]
    data += c_array("Y", Y) + c_array("U", U)
    (tmp / "data.h").write_text("\n".join(data) + "\n")
    (tmp / "main.c").write_text(HARNESS.format(c=c, P=c.upper()))
    # the library alone, with the strict flags of the issue: no warning at all
    obj = tmp / f"{c}.o"
    subprocess.run([CC, *CFLAGS, "-c", str(tmp / f"{c}.c"), "-o", str(obj)], check=True,
                   capture_output=True, text=True)  # fmt: skip
    undefined = subprocess.run(["nm", "-u", str(obj)], check=True, capture_output=True,
                               text=True).stdout.split()  # fmt: skip
    assert not [s for s in undefined if s.lstrip("_") in HEAP], undefined
    exe = tmp / "harness"
    subprocess.run([CC, "-std=c99", "-O2", "-ffp-contract=off", "-o", str(exe),
                    str(tmp / "main.c"), str(obj), "-lm"], check=True)  # fmt: skip
    return exe


@needs_cc
@pytest.mark.parametrize("name", LINEAR)
def test_c_compiles_strict_and_runs_without_heap(name: str, tmp_path: Path) -> None:
    _, _, cd, _ = bundled(name)
    ctrl = cd.new_controller()
    Y = excitation(500, len(ctrl.input_names), seed=2)
    U = python_commands(ctrl, Y)
    tol = 1e-12 * float(np.abs(U).max())  # same tolerance as the recorded-flight test
    exe = _build(tmp_path, name, Y, U, tol)
    assert subprocess.run([str(exe)], check=False).returncode == 0
    # the harness can fail: commands off by 1e-9 of the peak are rejected
    exe_bad = _build(tmp_path, name, Y, U + 1e-9 * np.abs(U).max(), tol)
    assert subprocess.run([str(exe_bad)], check=False).returncode == 1


@needs_cc
@pytest.mark.parametrize("name", LINEAR)
def test_c_equals_python_on_recorded_flight(name: str, tmp_path: Path) -> None:
    Y, U = recorded(name)
    _, _, cd, _ = bundled(name)
    c = c_controller(cd.new_controller(), build_dir=tmp_path)
    c.reset()
    Uc = np.array([c.step_vector(y) for y in Y])
    assert Y.shape[0] >= 1000  # a full scenario at 10 Hz
    # 1e-12 relative to the peak command: the C and numpy sums differ in order only
    # (measured <= 4e-16)
    err = np.abs(Uc - U).max() / np.abs(U).max()
    assert err <= 1e-12, err


@needs_cc
@pytest.mark.parametrize("name", PD)
def test_sections_c_equals_python_on_recorded_flight(name: str, tmp_path: Path) -> None:
    """The structured PD + SOS C (docs/flight-code.md) against the flown Python controller."""
    _, _, _, ex = bundled(name)
    files = sections_c_library(ex)
    lib = compile_shared(files, tmp_path, stem="sos")
    c = CController(bundled(name)[2].new_controller(), lib, symbol=f"{ex.name}_sos")
    subprocess.run(
        [CC, *CFLAGS, "-c", str(tmp_path / f"{ex.name}_sos.c"), "-o", str(tmp_path / "sos.o")],
        check=True,
    )  # fmt: skip (strict, no warning)
    Y, U = recorded(name)
    c.reset()
    Uc = np.array([c.step_vector(y) for y in Y])
    # 1e-12 of the peak: direct form II transposed against the controllable-canonical
    # state space, rounding only (the sosfilt test's bound; measured below 1e-15)
    err = np.abs(Uc - U).max() / np.abs(U).max()
    assert err <= 1e-12, err


@needs_cc
def test_sections_c_with_integral_action_equals_python(tmp_path: Path) -> None:
    """The PID branch of the sections C (integrator states after the sections) against the
    flown Python controller of the same design with integral action (none is bundled)."""
    import dataclasses

    from acs.design.controller_design import design
    from acs.export.discrete import export_controller

    spec, sc, _, _ = bundled("seed_pd_notch")
    pid = dataclasses.replace(spec.controller, integral_ratio=8.0)
    cd = design(dataclasses.replace(spec, name="seed_pid", controller=pid), sc)
    ex = export_controller(cd)
    assert ex.pd is not None and ex.pd.integral and np.all(ex.pd.ki > 0)
    lib = compile_shared(sections_c_library(ex), tmp_path, stem="sos_pid")
    ctrl = cd.new_controller()
    c = CController(cd.new_controller(), lib, symbol=f"{ex.name}_sos")
    Y = excitation(2000, len(ctrl.input_names), seed=3)  # includes a step: the integrator ramps
    U = python_commands(ctrl, Y)
    c.reset()
    Uc = np.array([c.step_vector(y) for y in Y])
    # 1e-12 of the peak, as for the PD sections: two realisations of the same law, rounding
    # only; the integrator adds one Tustin state per axis, summed the same way in both
    err = np.abs(Uc - U).max() / np.abs(U).max()
    assert err <= 1e-12, err
