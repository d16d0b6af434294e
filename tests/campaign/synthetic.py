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
