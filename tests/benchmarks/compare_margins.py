"""Compare two ``margins.json`` files of ``acs report`` for bit-identity (a speed change must
not move a number). Run ``python tests/benchmarks/compare_margins.py OLD NEW``.

Every value is compared exactly (floats by their repr, so bits), except what records time
itself: ``timings_s``, each flight's ``wall_s``, ``wall_time_s``, ``real_time_factor`` and the
``generated`` stamp, which differ on every run. Exit 0 identical, 1 with the differing paths
printed, and the largest float difference in units in the last place (ULP).
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

TIMING_KEYS = {"timings_s", "wall_s", "wall_time_s", "real_time_factor", "generated", "elapsed_s"}


def differences(a: object, b: object, path: str = "") -> list[str]:
    """Paths where ``a`` and ``b`` differ (timing keys skipped)."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            if k in TIMING_KEYS:
                continue
            if k not in a or k not in b:
                out.append(f"{path}/{k}: only in {'new' if k not in a else 'old'}")
            else:
                out += differences(a[k], b[k], f"{path}/{k}")
        return out
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{path}: length {len(a)} != {len(b)}"]
        out = []
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            out += differences(x, y, f"{path}[{i}]")
        return out
    if type(a) is not type(b) or repr(a) != repr(b):
        return [f"{path}: {a!r} != {b!r}"]
    return []


def ulps(a: object, b: object) -> float:
    """The largest difference between the floats of ``a`` and ``b`` in ULPs of the larger
    (inf when they differ otherwise)."""
    if isinstance(a, dict) and isinstance(b, dict):
        keys = (set(a) | set(b)) - TIMING_KEYS
        if set(a) - TIMING_KEYS != set(b) - TIMING_KEYS:
            return math.inf
        return max((ulps(a[k], b[k]) for k in keys), default=0.0)
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return math.inf
        return max((ulps(x, y) for x, y in zip(a, b, strict=True)), default=0.0)
    if isinstance(a, float) and isinstance(b, float) and math.isfinite(a) and math.isfinite(b):
        return abs(a - b) / math.ulp(max(abs(a), abs(b))) if a != b else 0.0
    return 0.0 if repr(a) == repr(b) else math.inf


def main() -> int:
    old, new = (json.loads(Path(p).read_text()) for p in sys.argv[1:3])
    diff = differences(old, new)
    for d in diff[:50]:
        print(d)
    print(f"{len(diff)} difference(s), largest {ulps(old, new):g} ULP")
    return 1 if diff else 0


if __name__ == "__main__":
    sys.exit(main())
