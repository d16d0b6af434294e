"""State roles come from the model's structure, never from its signal names (issue 11.3).

The linear state names are built from user-chosen hinge and appendage names, so names can
look like other roles: a hinge ``solar_quad`` has the rate ``solar_quad_phi_dot`` (ends in
``_dot`` and contains ``_q``: a "modal rate" to the old Kalman label test), an appendage
``q_dot_boom`` has ``q_dot_boom_q1_dot``, and a hinge ``omega_arm`` has the angle
``omega_arm_phi`` (starts with ``omega_``: a "rate" to the old LQR and second-order-response
label tests). Oracle: the same bundled model and designs with neutral names. Renaming changes
labels only, so every number must be bit-identical (the same floating-point operations in
the same order); the comparisons are exact (``assert_array_equal``), which is stricter than
the 1e-12 relative tolerance the issue allows.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import acs
from acs.analysis.analyse import AnalysisSettings
from acs.analysis.freqresp_so import SecondOrderResponse
from acs.analysis.loop import LoopPoint
from acs.cli.main import main
from acs.design.kalman import Gyro, ProcessNoise, Sensors, StarTracker, design_estimator
from acs.design.lqg import LqrWeights, design_regulator
from acs.design.synthesis_model import design_plant, sample
from acs.model.roles import Role, state_roles
from acs.model.truncated_model import Truncation, linear_model
from acs.model.truncation import TruncationRule

ROOT = Path(__file__).resolve().parents[2]

#: (hinged panel, clamped antenna) names: the neutral pair and the colliding ones.
NEUTRAL = ("wing", "boom")
COLLIDING = (("solar_quad", "q_dot_boom"), ("omega_arm", "omega_x_dot"))


def _write_case(tmp: Path, panel: str, antenna: str) -> Path:
    """The seed model, its two designs and a short slew with the appendages renamed."""
    tmp.mkdir(parents=True, exist_ok=True)
    model = (ROOT / "models/seed_sat.toml").read_text()
    model = model.replace('name = "panel"', f'name = "{panel}"')
    model = model.replace('name = "antenna"', f'name = "{antenna}"')
    (tmp / "model.toml").write_text(model)
    scn = (ROOT / "designs/scenarios/slew_30deg.toml").read_text()
    scn = scn.replace("\nduration_s = 200.0", "\nduration_s = 12.0")
    scn = scn.replace("start_s = 5.0", "start_s = 1.0").replace(
        "duration_s = 90.0", "duration_s = 8.0"
    )
    scn = scn.replace("{ antenna = [41], panel = [91] }", f"{{ {antenna} = [41], {panel} = [91] }}")
    (tmp / "slew_30deg.toml").write_text(scn)
    scn = (ROOT / "designs/scenarios/hold_disturbance.toml").read_text()
    scn = scn.replace("\nduration_s = 300.0", "\nduration_s = 6.0")
    scn = scn.replace("start_s = 150.0", "start_s = 2.0").replace(
        "window_start_s = 50.0", "window_start_s = 1.0"
    )
    scn = scn.replace("{ antenna = [41] }", f"{{ {antenna} = [41] }}")
    (tmp / "hold_disturbance.toml").write_text(scn)
    for name in ("seed_pd_notch", "seed_lqg"):
        d = (ROOT / f"designs/{name}.toml").read_text()
        d = d.replace('model = "../models/seed_sat.toml"', 'model = "model.toml"')
        d = d.replace("{ panel = 0.0 }", f"{{ {panel} = 0.0 }}")
        d = re.sub(
            r"\nscenarios = \[.*\]", '\nscenarios = ["slew_30deg.toml", "hold_disturbance.toml"]', d
        )
        (tmp / f"{name}.toml").write_text(d)
    return tmp


@pytest.fixture(scope="module")
def cases(tmp_path_factory: pytest.TempPathFactory) -> dict[tuple[str, str], Path]:
    base = tmp_path_factory.mktemp("roles")
    return {names: _write_case(base / "_".join(names), *names) for names in (NEUTRAL, *COLLIDING)}


def test_roles_follow_the_layout_not_the_names(cases: dict[tuple[str, str], Path]) -> None:
    """Each role's indices are the states the layout puts there, whatever the names."""
    for (panel, antenna), folder in cases.items():
        sc = acs.load_model(folder / "model.toml")
        rule = TruncationRule.parse("modes=2")
        lin, _ = linear_model(sc, truncation=Truncation(default=rule))
        r = lin.roles
        assert len(r) == lin.sys.nstates
        # theta (3), omega (3), (phi, phi_dot) of the hinge, then (q1, q2, q1_dot, q2_dot)
        # per appendage in model order (antenna, then panel): docs/dynamics.md §5.
        assert lin.indices(Role.ATTITUDE) == [0, 1, 2]
        assert lin.indices(Role.RATE) == [3, 4, 5]
        assert r.index(Role.HINGE_ANGLE, panel) == 6
        assert r.index(Role.HINGE_RATE, panel) == 7
        assert lin.indices(Role.MODAL, owner=antenna) == [8, 9]
        assert lin.indices(Role.MODAL_RATE, owner=antenna) == [10, 11]
        assert lin.indices(Role.MODAL_RATE) == [10, 11, 14, 15]
        assert r.positions() == [0, 1, 2, 6, 8, 9, 12, 13]
        assert r.rates() == [3, 4, 5, 7, 10, 11, 14, 15]
        # The labels the layout wrote agree with the roles (a second formulation).
        labels = list(lin.sys.state_labels)
        assert labels[r.index(Role.HINGE_RATE, panel)] == f"{panel}_phi_dot"
        assert [labels[i] for i in lin.indices(Role.MODAL_RATE, owner=antenna)] == [
            f"{antenna}_q1_dot",
            f"{antenna}_q2_dot",
        ]
        assert state_roles(lin.layout) == r


def _assert_same_numbers(x: object, y: object, where: str) -> None:
    """Every number of two nested results equal (strings: labels, may differ)."""
    if isinstance(x, dict):
        assert isinstance(y, dict) and len(x) == len(y), where
        for (kx, vx), (_, vy) in zip(x.items(), y.items(), strict=True):
            _assert_same_numbers(vx, vy, f"{where}.{kx}")
    elif isinstance(x, (list, tuple)):
        assert isinstance(y, (list, tuple)) and len(x) == len(y), where
        for i, (vx, vy) in enumerate(zip(x, y, strict=True)):
            _assert_same_numbers(vx, vy, f"{where}[{i}]")
    elif isinstance(x, (bool, int, float)) or x is None:
        assert x == y or (x != x and y != y), f"{where}: {x} != {y}"


def _linear(folder: Path, rule: str = "modes=2"):  # noqa: ANN202
    sc = acs.load_model(folder / "model.toml")
    return linear_model(sc, truncation=Truncation(default=TruncationRule.parse(rule)))[0]


@pytest.mark.parametrize("names", COLLIDING, ids=lambda n: "+".join(n))
def test_lqg_and_second_order_response_do_not_depend_on_names(
    cases: dict[tuple[str, str], Path], names: tuple[str, str]
) -> None:
    """The three places that parsed labels: LQR energy weights (positions and rates), the
    Kalman modal process noise (modal rates) and the second-order response (positions)."""
    out = []
    w = np.logspace(-2, 2, 40)
    for folder in (cases[NEUTRAL], cases[names]):
        lin = _linear(folder)
        p = design_plant(lin)
        sp = sample(p, dt=0.1, delay=0.02)
        sensors = Sensors(
            star_tracker=StarTracker(noise=(1e-5,) * 3), gyro=Gyro(arw=1e-6, rrw=1e-8)
        )
        noise = ProcessNoise(torque=(1e-3,) * 3, modal=1e-4)
        est = design_estimator(p, sp, sensors=sensors, noise=noise)
        weights = LqrWeights(
            theta_max=(6e-3,) * 3, omega_max=(1.6e-3,) * 3, torque_max=(0.2,) * 3,
            elastic_energy_max=1e-3,
        )  # fmt: skip
        reg = design_regulator(p, sp, weights)
        g = SecondOrderResponse.from_linear_model(lin, allow_dense=True)(w)
        out.append((est.Q, est.M, est.P, reg.Q, reg.Kx, g))
    for x, y in zip(*out, strict=True):
        np.testing.assert_array_equal(x, y)


def _matrices(sys) -> list[np.ndarray]:  # noqa: ANN001
    return [np.asarray(m) for m in (sys.A, sys.B, sys.C, sys.D)]


@pytest.mark.slow  # ~2 min: two full designs and loop analyses per name set
@pytest.mark.parametrize("names", COLLIDING, ids=lambda n: "+".join(n))
def test_design_and_analysis_do_not_depend_on_names(
    cases: dict[tuple[str, str], Path], names: tuple[str, str]
) -> None:
    ref_dir, dir_ = cases[NEUTRAL], cases[names]
    for design in ("seed_pd_notch", "seed_lqg"):
        a = acs.load_design(ref_dir / f"{design}.toml")
        b = acs.load_design(dir_ / f"{design}.toml")
        ca, cb = a.controller, b.controller
        for x, y in zip(_matrices(ca.compensator), _matrices(cb.compensator), strict=True):
            np.testing.assert_array_equal(x, y)
        np.testing.assert_array_equal(ca.closed_loop_poles, cb.closed_loop_poles)
        if ca.estimator is not None:
            # The Kalman process noise sits on the modal rates (the old label test also
            # took the hinge rate of ``solar_quad``) and the LQR weights on the positions.
            for f in ("Q", "M", "P"):
                np.testing.assert_array_equal(getattr(ca.estimator, f), getattr(cb.estimator, f))
            for f in ("Q", "Kx", "Ku", "KI"):
                np.testing.assert_array_equal(getattr(ca.details, f), getattr(cb.details, f))
        # Loop analysis at the plant input (margins, sensitivity, plant modes) without the
        # flexible dispersion sweep (the slow part; it only reuses these responses).
        settings = AnalysisSettings(points=(LoopPoint.INPUT,), flexible=None)
        _assert_same_numbers(a.analyse(settings).to_dict(), b.analyse(settings).to_dict(), design)


@pytest.mark.slow  # ~30 s: four short flights
@pytest.mark.parametrize("design", ["seed_pd_notch", "seed_lqg"])
def test_verification_does_not_depend_on_names(
    cases: dict[tuple[str, str], Path], design: str, tmp_path: Path
) -> None:
    """``acs verify`` of a 12 s slew flies the same trajectory to the last bit."""
    runs = []
    for names in (NEUTRAL, COLLIDING[0]):
        out = tmp_path / "_".join(names)
        assert main(["verify", str(cases[names] / f"{design}.toml"), "--out", str(out)]) in (0, 1)
        for scn in ("slew_30deg", "hold_disturbance"):
            with np.load(out / f"{scn}.npz") as z:
                runs.append({f"{scn}.{k}": z[k] for k in z.files})
    a, b = runs[0] | runs[1], runs[2] | runs[3]
    assert sorted(a) == sorted(b) and len(a) > 4
    for k in a:
        if a[k].dtype.kind in "fc":
            np.testing.assert_array_equal(a[k], b[k], err_msg=k)
