"""The ``[[requirement]]`` tables of design files -> :class:`acs.design.spec.Requirement`.

:func:`parse_requirement` reads one table (its keys: :data:`REQUIREMENT_KEYS`); loop
requirements take ``loops``, scenario requirements a ``scenario`` (``docs/design.md``).
"""

from __future__ import annotations

from acs.design.errors import DesignError
from acs.design.spec import LOOP_NAMES, Quantity, Requirement
from acs.io.design_table import DesignTable
from acs.io.toml_schema import show, type_name

__all__ = ["REQUIREMENT_KEYS", "parse_requirement"]

#: The keys a ``[[requirement]]`` table may have.
REQUIREMENT_KEYS = (
    "id",
    "quantity",
    "min",
    "max",
    "loops",
    "scenario",
    "description",
    "frequency_dispersion",
    "stabilisation",
    "band_deg",
    "metric",
    "signal",
    "window_s",
    "after_s",
    "phase_margin_deg",
    "over",
)


def parse_requirement(entry: object, k: int, where: str) -> Requirement:
    """The ``k``-th ``[[requirement]]`` table of the design file ``where``."""
    if not isinstance(entry, dict):
        raise DesignError(f"requirement[{k}] must be a table, got {type_name(entry)}", where=where)
    t = DesignTable(entry, where, f"requirement[{k}].")
    t.check_keys(REQUIREMENT_KEYS, required=("id", "quantity"))
    rid = t.string("id")
    keys = [q.key for q in Quantity]
    qty = Quantity.from_key(t.string("quantity", choices=keys))
    t = DesignTable(entry, where, f"requirement {rid!r}: ")
    sense = t.exactly_one(("min", "max"))
    if sense != qty.sense:
        raise t.error(
            f"{qty.key} is a {qty.sense}imum requirement: give {qty.sense!r}, not {sense!r}"
        )
    limit = t.number(sense)
    loops: tuple[str, ...] = ()
    scenario = None
    if qty.context == "loop":
        v = t.data.get("loops", ["T_x", "T_y", "T_z"])
        if not isinstance(v, list) or not v or any(not isinstance(s, str) for s in v):
            raise t.error(f"loops must be a list of loop names, got {show(v)}")
        for s in v:
            if s not in LOOP_NAMES:
                raise t.error(f"unknown loop {s!r}; loops: {', '.join(LOOP_NAMES)}")
        loops = tuple(v)
        if t.has("scenario"):
            raise t.error(f"{qty.key} is a loop requirement: it takes loops, not a scenario")
    else:
        scenario = t.string("scenario")
        if t.has("loops"):
            raise t.error(f"{qty.key} is a scenario requirement: it takes a scenario, not loops")
    params: dict[str, float | str] = {}
    for key in ("frequency_dispersion", "band_deg", "window_s", "after_s", "phase_margin_deg"):
        if t.has(key):
            params[key] = t.number(key, nonnegative=True)
    if t.has("stabilisation"):
        params["stabilisation"] = t.string("stabilisation", choices=("gain", "gain_or_phase"))
    if t.has("phase_margin_deg") and (
        qty is not Quantity.FLEXIBLE_ATTENUATION_DB
        or params.get("stabilisation") != "gain_or_phase"
    ):
        raise t.error(
            "phase_margin_deg applies to flexible_attenuation_db with "
            "stabilisation = 'gain_or_phase' only"
        )
    if t.has("over"):
        params["over"] = t.string("over", choices=("hinge_angles",))
        if qty.context != "loop" or qty is Quantity.FLEXIBLE_ATTENUATION_DB:
            raise t.error(
                "over = 'hinge_angles' applies to gain, phase, modulus, delay and disk margins"
            )
    if t.has("metric"):
        params["metric"] = t.string("metric", choices=("peak", "rms", "ape", "rpe", "final"))
    if t.has("signal"):
        params["signal"] = t.string("signal")
    return Requirement(
        id=rid,
        quantity=qty,
        limit=limit,
        loops=loops,
        scenario=scenario,
        params=params,
        description=t.string("description", default=""),
    )
