"""Exported second-order sections against the designed filters and the flown controller."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal as sig

from tests.export.conftest import PD, bundled, excitation, python_commands

AXES = "xyz"


def _freqs(dt: float) -> np.ndarray:
    # 1000 frequencies from 1e-4 Hz to 0.999 Nyquist, log-spaced (the notches sit in there)
    return np.geomspace(1e-4, 0.999 * 0.5 / dt, 1000)


def _rounding_scale(sos: np.ndarray, f: np.ndarray, dt: float) -> np.ndarray:
    """prod_sections (|b0| + |b1| + |b2|) / |1 + a1 z^-1 + a2 z^-2| (>= |H|)."""
    zi = np.exp(-2j * np.pi * f * dt)
    out = np.ones(f.shape)
    for b0, b1, b2, _, a1, a2 in sos:
        out *= (abs(b0) + abs(b1) + abs(b2)) / np.abs(1.0 + a1 * zi + a2 * zi**2)
    return out


@pytest.mark.parametrize("name", PD)
@pytest.mark.parametrize("axis", range(3))
def test_sos_reproduce_designed_discrete_response(name: str, axis: int) -> None:
    _, _, cd, ex = bundled(name)
    f, dt = _freqs(ex.dt), ex.dt
    sos = ex.pd.sos[axis]
    assert sos.shape[1] == 6 and np.all(sos[:, 3] == 1.0)
    _, h_sos = sig.sosfreqz(sos, worN=f, fs=1.0 / dt)
    # Oracle 1: the designed chain's discrete response (per-section Tustin images).
    chain = cd.details.compensator.filters[axis]
    h_design = chain.discrete_response(f, dt)
    # 1e-12 relative to the rounding scale of the numerators: a product of <= 3 biquads
    # evaluated two ways, each exact to a few ulp of sum |b_k| / |a(z)| per section. That
    # scale is |H| itself except near Nyquist, where the Tustin zeros at z = -1 make
    # b0 + b1 z^-1 + b2 z^-2 a cancellation (|H| down to 1e-17 for the 4th-order roll-off)
    np.testing.assert_array_less(np.abs(h_sos - h_design), 1e-12 * _rounding_scale(sos, f, dt))
    # Oracle 2: the flown compensator (dense realisation): dT_j / domega_j = -F_j J_dec[j,j] kd_j.
    comp = cd.compensator
    j_in = list(comp.input_labels).index(f"omega_{AXES[axis]}")
    fr = comp(np.exp(2j * np.pi * f * dt))[axis, j_in]
    scale = -ex.pd.J_dec[axis, axis] * ex.pd.kd[axis]
    # 1e-12 of the same scale: (zI - A)^-1 B of the 12-14 state realisation is an LU solve
    # per frequency (measured: <= 6e-14 of the scale)
    err = np.abs(fr - scale * h_sos)
    np.testing.assert_array_less(err, 1e-12 * abs(scale) * _rounding_scale(sos, f, dt))


@pytest.mark.parametrize("name", PD)
def test_sosfilt_equals_python_filter_output(name: str) -> None:
    _, _, cd, ex = bundled(name)
    ctrl = cd.new_controller()
    names = tuple(ctrl.input_names)
    Y = excitation(3000, len(names), seed=1)
    T = python_commands(ctrl, Y)
    th = Y[:, [names.index(f"theta_{a}") for a in AXES]]
    om = Y[:, [names.index(f"omega_{a}") for a in AXES]]
    pd = ex.pd
    assert not pd.integral  # the bundled designs are PD (the integrator would add a state)
    v = (-(th * pd.kp) - om * pd.kd) @ pd.J_dec.T  # v = J_dec a, per sample
    ff = np.zeros_like(T)
    if "alpha_ref_x" in names:
        al = Y[:, [names.index(f"alpha_ref_{a}") for a in AXES]]
        ff = al @ pd.J_ff.T
    for j in range(3):
        out = sig.sosfilt(pd.sos[j], v[:, j]) + ff[:, j]
        # 1e-12 of the peak command: two realisations (direct form II transposed and the
        # controllable-canonical state space) of the same stable filters, rounding only
        np.testing.assert_allclose(out, T[:, j], rtol=0, atol=1e-12 * np.abs(T[:, j]).max())


@pytest.mark.parametrize("name", PD)
def test_sections_in_flight_order_with_labels(name: str) -> None:
    _, _, cd, ex = bundled(name)
    for j in range(3):
        chain = cd.details.compensator.filters[j]
        assert ex.pd.section_labels[j] == tuple(b.label for b in chain.biquads())
        assert ex.pd.sos[j].shape == (len(chain.sections), 6)
