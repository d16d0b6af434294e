"""``acs modes MODEL``: cantilever modes per appendage and the coupled system modes."""

from __future__ import annotations

import argparse
from pathlib import Path

from acs.cli.common import add_truncation_args, parse_hinge_angles, parse_truncation, print_json

NAME = "modes"
HELP = "appendage (cantilever) and coupled system mode tables"


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("model", help="spacecraft model file (.toml)")
    p.add_argument("--hinge-angle", action="append", default=[], metavar="NAME=DEG")
    add_truncation_args(p)
    p.add_argument("--json", action="store_true", help="machine-readable output")


def run(args: argparse.Namespace) -> int:
    # heavy imports only when the command runs (``acs --help`` stays fast)
    from acs.io.model_file import load_model
    from acs.model.modes import cantilever_table, system_modes
    from acs.model.nonlinear import plant_parts
    from acs.model.options import Method, Reference
    from acs.model.truncated_model import linear_model

    sc = load_model(Path(args.model))
    tables = [cantilever_table(p.spec.name, p.inv) for p in plant_parts(sc)]
    lin, reports = linear_model(
        sc,
        reference=Reference.INERTIAL,
        method=Method.ANALYTIC,  # no casadi Jacobian (docs/performance.md)
        hinge_angles=parse_hinge_angles(args.hinge_angle),
        truncation=parse_truncation(args.truncate),
    )
    sm = system_modes(lin.second_order, lin.layout)
    if args.json:
        print_json(
            {
                "model": sc.name,
                "appendages": [t.to_dict() for t in tables],
                "truncation": [r.to_dict() for r in reports],
                "system": sm.to_dict(),
                "warnings": list(lin.warnings),
            }
        )
        return 0
    for t in tables:
        print(f"appendage {t.appendage!r}: {t.freq_hz.size} cantilever modes, mass {t.mass:.3f} kg")
        print("  mode   freq_hz    zeta    m_eff_t fraction x/y/z      m_eff_r fraction x/y/z")
        for k in range(t.freq_hz.size):
            ft = " ".join(f"{v:6.3f}" for v in t.frac_t[:, k])
            fr = " ".join(f"{v:6.3f}" for v in t.frac_r[:, k])
            print(f"  {k + 1:4d} {t.freq_hz[k]:9.4f} {t.zeta[k]:7.4f}   {ft}    {fr}")
        print(
            f"  sum                      {' '.join(f'{v:6.3f}' for v in t.frac_t.sum(1))}"
            f"    {' '.join(f'{v:6.3f}' for v in t.frac_r.sum(1))}"
        )
    print(
        "coupled system modes (inertial hold"
        + (f", {args.hinge_angle}" if args.hinge_angle else "")
        + "):"
    )
    print("  mode   freq_hz    zeta   attitude participation x/y/z  dominant")
    groups = list(sm.energy_fractions)
    for k in range(sm.freq_hz.size):
        dom = max(groups, key=lambda g: sm.energy_fractions[g][k])
        tag = "rigid" if sm.rigid[k] else dom
        ap = " ".join(f"{v:6.3f}" for v in sm.attitude_participation[k])
        print(f"  {k + 1:4d} {sm.freq_hz[k]:9.4f} {sm.zeta[k]:7.4f}   {ap}          {tag}")
    for w in lin.warnings:
        print(f"warning: {w}")
    return 0
