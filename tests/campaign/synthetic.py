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


#: The narrow well of the global-phase tests: a linear trend ``B . x`` (lowest at the
#: corner ``x = 0``) and a paraboloid well of depth ``DEPTH`` and radius ``RADIUS`` around
#: ``CENTRE`` (a 1/400 of the unit box in 4 dimensions).
B = (0.2, 0.3, 0.25, 0.15)
CENTRE = (0.62, 0.71, 0.33, 0.55)
DEPTH, RADIUS = 1.0, 0.15


def well(x) -> float:
    """``B . x - DEPTH max(0, 1 - |x - CENTRE|^2 / RADIUS^2)``."""
    r2 = sum((xi - ci) ** 2 for xi, ci in zip(x, CENTRE, strict=True))
    return sum(b * xi for b, xi in zip(B, x, strict=True)) - DEPTH * max(0.0, 1.0 - r2 / RADIUS**2)


@dataclass(frozen=True)
class Well:
    """:func:`well` as a campaign evaluator of parameters ``x0..x3`` (quantity ``q``)."""

    def evaluate(self, p):
        return {"q": well([p[f"x{j}"] for j in range(len(B))])}


def make_well():
    return Well()
