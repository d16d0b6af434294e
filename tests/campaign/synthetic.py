"""A cheap deterministic evaluator for the engine tests (pickled by value to workers)."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Synthetic:
    """``value = sin(a) * exp(b)``-like closed form; raises for ``a > raise_above``; kills its
    own process once (``kill_once`` marker file absent) at sample parameter ``a`` in
    ``kill_at`` (a worker loss, rescheduled by Dask)."""

    raise_above: float = math.inf
    kill_once: str = ""
    kill_at: tuple[float, float] = (0.45, 0.55)

    def evaluate(self, p):
        a, b = p["a"], p["b"]
        if self.kill_once and self.kill_at[0] < a < self.kill_at[1]:
            marker = Path(self.kill_once)
            if not marker.exists():
                marker.write_text(str(os.getpid()))
                os._exit(1)
        if a > self.raise_above:
            raise ValueError(f"a = {a} too large")
        s = 0.0
        for k in range(1, 2000):  # a little work, so samples overlap on the workers
            s += math.sin(k * a + b) / k
        return {"q": s * math.exp(b), "q.passed": s > 0.0, "stable": True}


def make(raise_above=math.inf, kill_once=""):
    return Synthetic(raise_above=raise_above, kill_once=kill_once)


#: The narrow well of the global-phase tests, in the plane of ``x0, x1`` (a Gaussian dip of
#: width ``WIDTH`` at ``CENTRE`` on the rising trend ``TREND + SLOPE (x0 + x1)``), scaled by
#: ``1 + (1 - x2) + (1 - x3)``: where the dip makes it negative the worst has ``x2 = x3 = 0``,
#: elsewhere ``x2 = x3 = 1``, so a local search that starts outside the dip stays out.
CENTRE = (0.47, 0.62)
TREND, SLOPE, WIDTH = 0.2, 0.1, 0.05


def dip(u) -> float:
    """``TREND + SLOPE (u0 + u1) - exp(-|u - CENTRE|^2 / (2 WIDTH^2))``."""
    r2 = (u[0] - CENTRE[0]) ** 2 + (u[1] - CENTRE[1]) ** 2
    return TREND + SLOPE * (u[0] + u[1]) - math.exp(-r2 / (2 * WIDTH**2))


def well(x) -> float:
    """``dip(x0, x1) (1 + (1 - x2) + (1 - x3))``."""
    return dip(x[:2]) * (1.0 + (1.0 - x[2]) + (1.0 - x[3]))


@dataclass(frozen=True)
class Well:
    """:func:`well` as a campaign evaluator of parameters ``x0..x3`` (quantity ``q``)."""

    def evaluate(self, p):
        return {"q": well([p[f"x{j}"] for j in range(4)])}


def make_well():
    return Well()
