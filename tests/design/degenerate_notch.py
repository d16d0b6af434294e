"""The degenerate-notch design of issue 10, written from the bundled seed PD + notch design.

``designs/seed_pd_notch.toml`` with the rigid-body bandwidth raised from 0.025 to 0.04 Hz
(everything else, requirements included, unchanged). Before the notch bounds, automatic
placement gave axis z a "notch" of Q 0.039 at 1.06 Hz costing 47 deg at crossover; the
rigid PM on z was 6.7 deg against the design's own 30 deg, and ``acs design`` exited 0.
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "designs" / "seed_pd_notch.toml"


def degenerate_text(bandwidth_hz: float = 0.04, extra: str = "") -> str:
    """The design text, its relative paths made absolute (it is written elsewhere)."""
    text = SEED.read_text(encoding="utf-8")
    subs = {
        "bandwidth_hz = 0.025": f"bandwidth_hz = {bandwidth_hz!r}",
        'model = "../models/': f'model = "{(ROOT / "models").as_posix()}/',
        '"scenarios/': f'"{(ROOT / "designs" / "scenarios").as_posix()}/',
        'name = "seed_pd_notch"': 'name = "degenerate_notch"',
    }
    for old, new in subs.items():
        assert old in text, old  # the seed file changed: update this reproduction
        text = text.replace(old, new)
    return text + extra


def write_degenerate(folder: Path, bandwidth_hz: float = 0.04, extra: str = "") -> Path:
    path = Path(folder) / "degenerate_notch.toml"
    path.write_text(degenerate_text(bandwidth_hz, extra), encoding="utf-8")
    return path
