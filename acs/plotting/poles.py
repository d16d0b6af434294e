"""Closed-loop pole maps and root loci (:mod:`acs.analysis.locus`).

Poles are drawn twice: in the s plane (continuous-time equivalents, symmetric-log axes so a
0.01 rad/s rigid-body pole and a 50 rad/s mode are both readable) and as damping ratio
versus natural frequency (Hz), where flexible modes are named and aliased ones marked.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.text import Text
from numpy.typing import NDArray

from acs.analysis.locus import PoleMap, RootLocus
from acs.plotting._common import new_figure
from acs.plotting._layout import declutter

HZ = 1.0 / (2.0 * np.pi)


def _wn_zeta(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    wn = np.abs(s)
    zeta = np.where(wn > 0, -s.real / np.where(wn > 0, wn, 1.0), 1.0)
    return wn, zeta


def _s_axes(a, s: np.ndarray) -> None:  # noqa: ANN001
    a.axvline(0.0, color="k", lw=0.7)
    a.axhline(0.0, color="0.5", lw=0.5)
    fin = s[np.isfinite(s)]
    span = float(np.max(np.abs(fin))) if fin.size else 1.0
    lin = max(
        1e-3,
        10
        ** np.floor(
            np.log10(max(np.min(np.abs(fin[fin != 0])) if np.any(fin != 0) else 1e-2, 1e-4))
        ),
    )
    a.set_xscale("symlog", linthresh=lin)
    a.set_yscale("symlog", linthresh=lin)
    a.set_xlim(-1.5 * span, 1.5 * span)
    a.set_ylim(-1.5 * span, 1.5 * span)
    a.set_xlabel("Re s (rad/s, symlog)")
    a.set_ylabel("Im s (rad/s, symlog)")
    a.grid(True, lw=0.3)


def plot_pole_map(pm: PoleMap, *, max_labels: int = 12) -> Figure:
    """Closed-loop poles: the s plane (left) and damping versus natural frequency (right),
    unstable poles red, poles of a plant mode named (aliased ones marked)."""
    fig = new_figure((10.0, 4.8))
    a, b = fig.subplots(1, 2)
    s = pm.s
    ok = np.isfinite(s)
    kinds = _PoleKinds(
        stable=pm.stable & ok,
        unstable=~pm.stable & ok,
        flexible=np.array([bool(m) for m in pm.mode]) & ok,
        aliased=np.array(pm.aliased) & ok,
    )
    _s_plane(a, pm, kinds)
    labels = _damping_plane(b, pm, kinds, ok, max_labels)
    declutter(fig, labels)
    return fig


@dataclass(frozen=True, kw_only=True)
class _PoleKinds:
    """Boolean masks over a pole map's poles (finite ones only)."""

    stable: NDArray[np.bool_]
    unstable: NDArray[np.bool_]
    flexible: NDArray[np.bool_]
    aliased: NDArray[np.bool_]


def _s_plane(a: Axes, pm: PoleMap, k: _PoleKinds) -> None:
    """The poles in the s plane (``log(z)/dt`` for a sampled loop), by kind."""
    s, st, flex, al, bad = pm.s, k.stable, k.flexible, k.aliased, k.unstable
    a.plot(s[st & ~flex].real, s[st & ~flex].imag, "x", color="C0", ms=6, label="stable pole")
    a.plot(
        s[st & flex].real,
        s[st & flex].imag,
        "o",
        mfc="none",
        color="C2",
        ms=6,
        label="flexible-mode pole",
    )
    if al.any():
        a.plot(s[al].real, s[al].imag, "D", mfc="none", color="C1", ms=8, label="aliased mode")
    if bad.any():
        a.plot(s[bad].real, s[bad].imag, "x", color="red", ms=8, mew=2, label="unstable pole")
    _s_axes(a, s)
    a.set_title(f"{pm.name}: closed-loop poles, s plane" + (" (log(z)/dt)" if pm.dt else ""))
    a.legend(fontsize=6.5, loc="upper left")


def _damping_plane(
    b: Axes, pm: PoleMap, k: _PoleKinds, ok: NDArray[np.bool_], max_labels: int
) -> list[Text]:
    """Damping versus natural frequency (upper half plane), with the plant modes named;
    returns the mode labels (for :func:`declutter`)."""
    st, flex, al, bad = k.stable, k.flexible, k.aliased, k.unstable
    wn, zeta = _wn_zeta(pm.s)
    up = ok & (pm.s.imag >= 0)
    f = wn * HZ
    b.semilogx(f[up & st & ~flex], zeta[up & st & ~flex], "x", color="C0", ms=6, label="stable")
    b.semilogx(
        f[up & st & flex],
        zeta[up & st & flex],
        "o",
        mfc="none",
        color="C2",
        ms=6,
        label="flexible mode",
    )
    if (al & up).any():
        b.semilogx(
            f[al & up],
            zeta[al & up],
            "D",
            mfc="none",
            color="C1",
            ms=8,
            label="aliased (above Nyquist)",
        )
    if (bad & up).any():
        b.semilogx(f[bad & up], zeta[bad & up], "x", color="red", ms=8, mew=2, label="unstable")
    b.axhline(0.0, color="red", lw=0.8, ls="--")
    if pm.dt:
        b.axvline(0.5 / pm.dt, color="0.4", lw=0.8, ls="-.", label=f"Nyquist {0.5 / pm.dt:g} Hz")
    pos = f[up & (f > 0)]
    if pos.size:
        b.set_xlim(pos.min() / 2.0, pos.max() * 2.0)
    zmin = float(np.min(zeta[up])) if np.any(up) else 0.0
    b.set_ylim(min(-0.05, zmin - 0.05), 1.05)
    b.set_xlabel("natural frequency (Hz)")
    b.set_ylabel("damping ratio ζ (–)")
    b.set_title("damping versus frequency")
    b.grid(True, which="both", lw=0.3)
    b.legend(fontsize=6.5, loc="upper right")
    labels: list[Text] = []
    for i in np.argsort(zeta):
        if not (up[i] and pm.mode[i]) or len(labels) >= max_labels:
            continue
        tag = pm.mode[i] + (" (aliased)" if pm.aliased[i] else "")
        labels.append(
            b.annotate(
                tag,
                (f[i], zeta[i]),
                fontsize=6,
                color="0.3",
                xytext=(4, 3),
                textcoords="offset points",
            )
        )
    return labels


def plot_root_locus(rl: RootLocus) -> Figure:
    """Closed-loop poles versus the loop gain ``k`` (colour: log k), damping versus natural
    frequency; ``k = 1`` (the design) black, the stable gain range in the title."""
    fig = new_figure((7.5, 5.0))
    a = fig.add_subplot()
    lg = np.log10(rl.gains)
    wn, zeta = _wn_zeta(rl.s)
    up = np.isfinite(rl.s) & (rl.s.imag >= -1e-12) & (wn > 0)
    kk = np.broadcast_to(lg[:, None], rl.s.shape)
    sc = a.scatter(wn[up] * HZ, zeta[up], c=kk[up], s=5, cmap="viridis", label="k K (colour)")
    i1 = int(np.flatnonzero(rl.gains == 1.0)[0])
    m = up[i1]
    a.plot(wn[i1][m] * HZ, zeta[i1][m], "k+", ms=7, label="k = 1 (design)")
    a.set_xscale("log")
    a.axhline(0.0, color="red", lw=0.8, ls="--", label="stability boundary")
    cb = fig.colorbar(sc, ax=a)
    cb.set_label("log10 k (–)")
    a.set_ylim(max(-0.5, float(np.min(zeta[up])) - 0.05), 1.05)
    a.set_xlabel("natural frequency (Hz)")
    a.set_ylabel("damping ratio ζ (–)")
    lo, hi = rl.stable_range
    rng = (
        f"stable for k in [{lo:.3g}, {hi:.3g}] of the grid"
        if np.isfinite(lo)
        else "unstable at k = 1"
    )
    a.set_title(f"{rl.name}: root locus versus a gain k on the controller; {rng}", fontsize=9)
    a.grid(True, which="both", lw=0.3)
    a.legend(fontsize=6.5, loc="lower left")
    return fig


__all__ = ["plot_pole_map", "plot_root_locus"]
