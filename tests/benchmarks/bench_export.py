"""Benchmark: step time of the generated C controller against the Python controller.

For every bundled design (``designs/*.toml``), timed in the same run on the same input
sequence (``--steps`` samples of white noise, the controller's own input order):

* Python: ``controller.step(measurement, t)`` as ``acs verify`` calls it (LinearController or
  MpcController: estimator + OSQP solve);
* C via ctypes: :meth:`acs.export.sil.CController.step_vector` (what SIL pays per sample,
  the ctypes call included);
* C native: a C harness calling ``<p>_step`` ``--steps`` times, timed with ``clock()``
  (what the flight computer pays, on this machine, ``-O2``).

Medians of ``--repeat`` runs (the machine is shared); the ratios are Python / C in the same
run. The MPC's C (OSQP embedded code, fixed rho, iteration cap) is timed through ctypes
only (its solve dominates). Run with
``python tests/benchmarks/bench_export.py``; not collected by pytest.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from acs.design.controller_design import design
from acs.export.c_literals import c_array
from acs.export.ccode import linear_c_library
from acs.export.mpc_code import mpc_inputs
from acs.export.sil import CFLAGS, c_controller, find_compiler
from acs.hardware.controller import LinearController, Measurement
from acs.io.design_file import load_design
from acs.io.model_file import load_model

ROOT = Path(__file__).resolve().parents[2]

HARNESS = """\
#include <stdio.h>
#include <time.h>
#include "{c}.h"
#include "data.h"
int main(void)
{{
    {c}_state s;
    double u[{P}_N_OUTPUTS], acc = 0.0;
    int k, r;
    clock_t t0, t1;
    {c}_init(&s);
    t0 = clock();
    for (r = 0; r < REPEAT; ++r)
        for (k = 0; k < N_STEPS; ++k) {{
            {c}_step(&s, Y[k], u);
            acc += u[0];
        }}
    t1 = clock();
    printf("%.9e %g\\n", (double)(t1 - t0) / CLOCKS_PER_SEC / (REPEAT * N_STEPS), acc);
    return 0;
}}
"""


def _measure(names: tuple[str, ...], y: np.ndarray) -> Measurement:
    z = np.zeros(4)
    return Measurement(t=0.0, names=names, y=y, q_meas=z, omega_meas=z[:3], q_ref=z,
                       hinge_angle=np.zeros(0))  # fmt: skip


def _median_time(fn, repeat: int) -> float:  # noqa: ANN001
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return float(np.median(out))


def _native(ctrl: LinearController, Y: np.ndarray, repeat: int, tmp: Path) -> float:
    ss = ctrl.ss
    files = linear_c_library("bench", A=ss.A, B=ss.B, C=ss.C, D=ss.D,
                             inputs=tuple(ss.input_labels), outputs=tuple(ss.output_labels),
                             dt=float(ss.dt), delay_s=0.0)  # fmt: skip
    for f, text in files.items():
        (tmp / f).write_text(text)
    data = [f"#define N_STEPS {Y.shape[0]}", f"#define REPEAT {repeat}", *c_array("Y", Y)]
    (tmp / "data.h").write_text("\n".join(data) + "\n")
    (tmp / "main.c").write_text(HARNESS.format(c="bench", P="BENCH"))
    exe = tmp / "bench"
    subprocess.run([find_compiler(), *CFLAGS, "-o", str(exe), str(tmp / "main.c"),
                    str(tmp / "bench.c")], check=True)  # fmt: skip
    return float(subprocess.run([str(exe)], capture_output=True, text=True, check=True)
                 .stdout.split()[0])  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}; {args.steps} steps, median of {args.repeat}")
    print(f"{'design':<20} {'family':<9} {'states':>6} {'python us':>10} {'C ctypes us':>12} "
          f"{'C native us':>12} {'py/ctypes':>10} {'py/native':>10}")  # fmt: skip
    rng = np.random.default_rng(0)
    for path in sorted((ROOT / "designs").glob("*.toml")):
        spec = load_design(path)
        cd = design(spec, load_model(spec.model_path))
        ctrl = cd.new_controller()
        mpc = not isinstance(ctrl, LinearController)
        names = mpc_inputs(cd.details) if mpc else tuple(cd.compensator.input_labels)
        Y = 1e-4 * rng.standard_normal((args.steps, len(names)))
        ms = [_measure(names, y) for y in Y]
        n_states = cd.compensator.nstates

        def run_py(c=ctrl, ms=ms) -> None:  # noqa: ANN001
            c.reset()
            for m in ms:
                c.step(m, 0.0)

        t_py = _median_time(run_py, args.repeat) / args.steps
        if find_compiler() is None:
            print(f"{spec.name:<20} {cd.family.value:<9} {n_states:>6} {t_py * 1e6:>10.2f} "
                  f"{'-':>12} {'-':>12} {'-':>10} {'-':>10}")  # fmt: skip
            continue
        cc = c_controller(ctrl)

        def run_c(c=cc, Y=Y) -> None:  # noqa: ANN001
            c.reset()
            for y in Y:
                c.step_vector(y)

        t_c = _median_time(run_c, args.repeat) / args.steps
        if mpc:  # the solve dominates: the ctypes figure is the native one to ~1 us
            print(f"{spec.name:<20} {cd.family.value:<9} {n_states:>6} {t_py * 1e6:>10.2f} "
                  f"{t_c * 1e6:>12.2f} {'-':>12} {t_py / t_c:>10.1f} {'-':>10}")  # fmt: skip
            continue
        with tempfile.TemporaryDirectory() as tmp:
            t_n = _native(ctrl, Y, 50 * args.repeat, Path(tmp))
        print(f"{spec.name:<20} {cd.family.value:<9} {n_states:>6} {t_py * 1e6:>10.2f} "
              f"{t_c * 1e6:>12.2f} {t_n * 1e6:>12.3f} {t_py / t_c:>10.1f} "
              f"{t_py / t_n:>10.0f}")  # fmt: skip


if __name__ == "__main__":
    main()
