# ruff: noqa
"""Message hunt of issue 12, defect 11 (a tool, not a test: about 10 minutes).

Mutates every line of an open-loop and three closed-loop scenarios (values NaN, -1, 0,
1e300, 1e-300, wrong types; renamed keys; deleted lines and tables), runs ``acs simulate`` /
``acs verify`` in-process on each, and prints every stderr line that names the scenario file
twice, an exit 2 that names no file, and any exception or 60 s timeout. Run:
``python tests/robust/hunt_messages.py``; the findings so far are cases of
tests/robust/test_messages.py.
"""

import contextlib, io, os, re, signal, sys, tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
from acs.cli.main import main
from tests.robust import synth

RICH_CL = """schema_version = 1
name = "tiny_hold"
description = "x"
duration_s = 0.3
seed = 1
gravity_gradient = false
delay_samples = 0.2

[initial]
quaternion = [1, 0, 0, 0]
omega_deg_s = [0, 0, 0]
hinge_angles_deg = { wing = 0.0 }
hinge_rates_deg_s = { wing = 0.0 }
modal = { wing = [0.0, 0.0] }
modal_rates = { wing = [0.0, 0.0] }

[reference]
kind = "slew"
start_quaternion = [1, 0, 0, 0]
axis = [0.3, 0.2, 1.0]
angle_deg = 1.0
start_s = 0.0
duration_s = 0.2
profile = "bang_bang"
coast_fraction = 0.0

[[disturbance]]
kind = "harmonic"
amplitude_Nm = [1e-5, 0, 0]
freq_hz = 0.01
phase_deg = 0
start_s = 0.0
end_s = 0.2

[controller]
kind = "pd"
bandwidth_hz = 0.05
damping = 0.7
sample_period_s = 0.1
feedforward = true

[actuators]
torque = "wheels"
[actuators.wheels]
layout = "pyramid"
count = 4
pyramid_angle_deg = 54.7356
spin_inertia_kgm2 = 0.05
torque_limit_Nm = 0.2
momentum_limit_Nms = 12.0
viscous_Nms_per_rad = 2e-5
coulomb_Nm = 1e-3
coulomb_speed_rad_s = 0.5
null_space_gain_per_s = 0.01
bias_momentum_Nms = [2, -2, 2, -2]

[sensors.star_tracker]
noise_arcsec = [3, 3, 20]
rate_hz = 5.0
latency_s = 0.1
[sensors.gyro]
arw_deg_per_rt_h = 0.005
rrw_deg_per_h_per_rt_h = 0.001
bias_deg_h = [0.05, -0.03, 0.02]
scale_factor_ppm = [100, -80, 50]

[integrator]
max_step_s = 0.05
relinearise_angle_deg = 2.0
relinearise_rate_deg_s = 0.573
compile = false
rate_limit_deg_s = 57.3
method = "etdrk4"

[metrics]
settle_band_deg = 0.05
window_start_s = 0.1
rpe_window_s = 0.1
modal_nodes = { wing = [1] }

[checks]
max_settling_time_s = 60.0
max_overshoot_percent = 5.0
max_ape_deg = 0.02
max_rpe_deg = 0.01
allow_torque_saturation = false
allow_momentum_saturation = false
"""
HOLD_CL = synth.CLOSEDLOOP_TOML.replace("duration_s = 2.0", "duration_s = 0.3")
LVLH_CL = HOLD_CL.replace('kind = "hold"', 'kind = "lvlh"\noffset_quaternion = [1, 0, 0, 0]')
OL = (
    synth.OPENLOOP_TOML.replace("duration_s = 2.0", "duration_s = 0.2")
    + """
[[input]]
t_start_s = 0.0
t_end_s = 0.1
hinge_torque_Nm = { wing = 0.5 }
disturbance_torque_Nm = [0, 0, 0]
force_N = [0, 0, 0]
"""
)
VALUES = ["nan", "-1", "0", "1e300", '"x"', "[1, 2]", "{ a = 1 }", "true", "1e-300", "[nan, 0, 0]"]


def mutants(text):
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if "=" in line and not line.startswith("["):
            k, _, v = line.partition("=")
            for val in VALUES:
                yield "\n".join(lines[:i] + [f"{k}= {val}"] + lines[i + 1 :])
            yield "\n".join(lines[:i] + [f"{k.strip()}_x = {v}"] + lines[i + 1 :])
        yield "\n".join(lines[:i] + lines[i + 1 :])
        if line.startswith("["):
            yield "\n".join(lines[:i] + [line.replace("]", "x]", 1)] + lines[i + 1 :])


def alarm(*a):
    raise TimeoutError


def run(argv):
    err = io.StringIO()
    signal.signal(signal.SIGALRM, alarm)
    signal.alarm(60)
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            code = main(argv)
    except TimeoutError:
        code = "timeout"
    except BaseException as e:
        code = f"exc {type(e).__name__}: {e}"
    finally:
        signal.alarm(0)
    return code, err.getvalue()


def hunt(kind, text, out):
    d = Path(tempfile.mkdtemp())
    os.chdir(d)
    synth.write_model(d, "npz")
    name = "sc_file.toml"
    n = 0
    for k, m in enumerate(mutants(text)):
        (d / name).write_text(m)
        if kind == "ol":
            argv = ["simulate", "tiny.toml", "--scenario", name, "--out", f"reports/o{k}.csv"]
        else:
            argv = ["verify", "tiny.toml", "--scenario", name, "--out", f"reports/v{k}"]
        code, err = run(argv)
        n += 1
        for line in err.splitlines():
            if "warning" in line and code == 0:
                continue
            c = line.count(name)
            if c > 1 or (code == 2 and c == 0) or not isinstance(code, int):
                out.write(
                    f"{kind} code={code} count={c}: {line}\n   mutant line: {[l for l in m.splitlines() if l not in text.splitlines()]}\n"
                )
                out.flush()
    print(kind, n, "mutants", file=sys.stderr, flush=True)
    os.chdir(Path(__file__).resolve().parents[2])
    __import__("shutil").rmtree(d, ignore_errors=True)


if __name__ == "__main__":
    for kind, text in [("ol", OL), ("hold", HOLD_CL), ("lvlh", LVLH_CL), ("rich", RICH_CL)]:
        hunt(kind, text, sys.stdout)
