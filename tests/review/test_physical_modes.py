"""Flexible-mode rows carry physical (continuous-time) frequencies: every row's frequency is
an eigenfrequency of the continuous design plant, and a mode above the Nyquist frequency is
marked aliased with the frequency at which it shows in the sampled loop."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from acs.analysis import ModeUncertainty, flexible_modes
from acs.design.controller_design import design
from acs.io.design_file import load_design
from acs.io.model_file import load_model
from acs.review.review import design_loop

ROOT = Path(__file__).resolve().parents[2]
BUNDLED = ["seed_pd_notch", "seed_lqg", "seed_mpc", "two_wing_pd_notch"]


def _spec(name: str, tmp_path: Path):  # noqa: ANN202
    if name != "seed_4hz":
        return load_design(ROOT / "designs" / f"{name}.toml")
    # the seed PD + notch sampled at 4 Hz with every cantilever mode up to 30 Hz kept
    text = (ROOT / "designs" / "seed_pd_notch.toml").read_text()
    text = text.replace('truncation = "modes=6"', 'truncation = "freq_hz=30"')
    text = text.replace("rate_hz = 10.0", "rate_hz = 4.0")
    p = tmp_path / "designs" / "seed_4hz.toml"
    p.parent.mkdir()
    p.write_text(text.replace('model = "../models/', f'model = "{ROOT}/models/'))
    return load_design(p)


@pytest.mark.parametrize("name", [*BUNDLED, "seed_4hz"])
def test_rows_are_physical_modes(name: str, tmp_path: Path) -> None:
    spec = _spec(name, tmp_path)
    sc = load_model(spec.model_path)
    d = design(spec, sc)
    loop = design_loop(d, d.continuous_loop_plant(), d.plant.dispersion_shares())
    rows = flexible_modes(loop, uncertainty=ModeUncertainty(n_freq=1, n_zeta=1))
    lam = np.linalg.eigvals(d.plant.A)  # the oracle: eigenvalues of the continuous plant
    lam = lam[lam.imag > 0]
    dt = spec.sampling.dt
    assert rows and dt == d.dt
    n_alias = 0
    for r in rows:
        m = r.mode
        j = int(np.argmin(np.abs(np.abs(lam) - m.omega)))
        # 1e-9 relative: the same eigenvalues by two eigen-solvers (balanced Schur vs eig)
        assert abs(abs(lam[j]) - m.omega) <= 1e-9 * m.omega, (m.name, m.omega, lam[j])
        assert abs(-lam[j].real / abs(lam[j]) - m.zeta) <= 1e-9 * max(m.zeta, 1e-3)
        wd = lam[j].imag
        assert m.aliased == bool(wd > np.pi / dt)
        ws = 2 * np.pi / dt
        folded = min(wd % ws, ws - wd % ws)  # independent of acs' folding formula
        assert abs(m.folded_omega - folded) <= 1e-9 * max(wd, 1.0)
        n_alias += m.aliased
    if name in ("seed_pd_notch", "seed_4hz"):
        assert n_alias > 0  # these plants keep modes above Nyquist: the check bites
