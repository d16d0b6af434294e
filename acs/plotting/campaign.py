"""Figures of a robustness campaign (``docs/campaigns.md``): per quantity the empirical CDF
with its requirement line, and the quantity against its most influential parameters."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

from acs.plotting._common import new_figure


def empirical_cdf(values: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """``(x, F)`` of the empirical CDF of the finite ``values``: ``x`` sorted, ``F[i] =
    (i + 1) / n`` (the fraction of samples ``<= x[i]``)."""
    x = np.sort(np.asarray([v for v in values if v is not None and np.isfinite(v)], float))
    return x, np.arange(1, x.size + 1) / max(x.size, 1)


def plot_quantity_cdf(
    name: str,
    values: Sequence[float | None],
    *,
    limit: float,
    sense: str,
    unit: str = "",
    missing: int = 0,
) -> Figure:
    """Empirical CDF of one quantity over the samples, its requirement line at ``limit``
    (``sense`` ``"min"``: values below fail, ``"max"``: above), the failing fraction
    named. ``missing``: samples without a value (unstable or raised), counted as failing."""
    fig = new_figure((6.5, 3.6))
    ax = fig.add_subplot()
    x, F = empirical_cdf([v for v in values if v is not None])
    n = x.size + missing
    if x.size:
        ax.step(np.concatenate([[x[0]], x]), np.concatenate([[0.0], F * x.size / n]),
                where="post", color="C0", lw=1.4, label=f"{x.size} samples")  # fmt: skip
    ax.axvline(limit, color="C3", ls="--", lw=1.2, label=f"requirement {sense} {limit:g}")
    bad = int(np.sum(x < limit) if sense == "min" else np.sum(x > limit)) + missing
    ax.set_title(f"{name}: {bad} of {n} samples fail", fontsize=10)
    ax.set_xlabel(f"{name} ({unit})" if unit else name)
    ax.set_ylabel("fraction of samples <= value")
    ax.set_ylim(0.0, 1.02)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    return fig


def plot_quantity_scatter(
    name: str,
    values: Sequence[float | None],
    parameters: Mapping[str, Sequence[float]],
    *,
    limit: float,
    rho: Mapping[str, float | None] | None = None,
) -> Figure:
    """The quantity against each of ``parameters`` (its most influential ones), one panel
    each, the requirement line across; samples without a value are left out."""
    k = max(len(parameters), 1)
    fig = new_figure((3.4 * k, 3.2))
    axs = fig.subplots(1, k, sharey=True, squeeze=False)[0]
    y = np.array([np.nan if v is None else v for v in values], float)
    for ax, (p, xs) in zip(axs, parameters.items(), strict=False):
        ok = np.isfinite(y)
        ax.scatter(np.asarray(xs, float)[ok], y[ok], s=8, alpha=0.6, color="C0")
        ax.axhline(limit, color="C3", ls="--", lw=1.0)
        r = (rho or {}).get(p)
        ax.set_xlabel(p if r is None else f"{p} (rho {r:+.2f})", fontsize=8)
        ax.grid(True, alpha=0.3)
    axs[0].set_ylabel(name)
    return fig


__all__ = ["empirical_cdf", "plot_quantity_cdf", "plot_quantity_scatter"]
