"""The tutorial (``docs/tutorial.md``) in Python: model, modes, design, analysis, review.

Run from the repository root; writes only under ``--out`` (default ``reports/tutorial``)::

    python examples/tutorial/tutorial.py [--out DIR] [--no-fly]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import acs

HERE = Path(__file__).resolve().parent


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("reports/tutorial"))
    parser.add_argument("--no-fly", action="store_true", help="loop requirements only")
    args = parser.parse_args(argv)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)

    # 1-2. The satellite and its appendages (the panel's modes come from panel_modes.csv).
    sat = acs.load_model(HERE / "tutorial_sat.toml")
    print(sat.name, [a.name for a in sat.appendages])

    # 4. Both designs: the controller is designed on first use.
    passed = True
    for name in ("tutorial_pd_notch", "tutorial_lqg"):
        d = acs.load_design(HERE / f"{name}.toml")
        c = d.controller
        print(d, "- closed loop on the design plant", "stable" if c.stable else "UNSTABLE")

        # The loop the review analyses, its margins, and a figure.
        a = acs.analyse(d)
        print(a)
        (out / f"{name}_analysis.json").write_text(json.dumps(a.to_dict(), default=str))
        acs.plot(a, "bode").savefig(out / f"{name}_bode.png")

        # 5-6. Every requirement, flights included unless --no-fly.
        r = d.review(fly=not args.no_fly)
        print("\n".join(x.message for x in r.requirements))
        passed = passed and r.passed
    print("all requirements met" if passed else "a requirement failed")
    return 0 if passed else 1


if __name__ == "__main__":
    raise SystemExit(main())
