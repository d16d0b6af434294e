"""The ``[[requirement]]`` tables of design files -> :class:`acs.design.spec.Requirement`.

:func:`parse_requirement` reads one table (its keys: :data:`REQUIREMENT_KEYS`); loop
requirements take ``loops``, scenario requirements a ``scenario`` (``docs/design.md``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from acs.design.errors import DesignError
from acs.design.spec import LOOP_NAMES, Quantity, Requirement
from acs.io.design_table import DesignTable
from acs.io.toml_schema import show, type_name

if TYPE_CHECKING:
    from acs.hardware.actuators import ActuatorSet

__all__ = [
    "MULTILOOP_QUANTITIES",
    "PARAMETER_QUANTITIES",
    "REQUIREMENT_KEYS",
    "parse_requirement",
    "validate_requirements",
]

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


_Q = Quantity
#: Requirement parameters and the quantities whose evaluation reads them
#: (:mod:`acs.review.requirements`); on any other quantity they would be silently ignored.
PARAMETER_QUANTITIES: dict[str, tuple[Quantity, ...]] = {
    "frequency_dispersion": (_Q.FLEXIBLE_ATTENUATION_DB,),
    "stabilisation": (_Q.FLEXIBLE_ATTENUATION_DB,),
    "phase_margin_deg": (_Q.FLEXIBLE_ATTENUATION_DB,),
    "band_deg": (_Q.SETTLING_TIME_S, _Q.TRACKING_SETTLING_TIME_S),
    "metric": (_Q.POINTING_ERROR_DEG,),
    "signal": (_Q.POINTING_ERROR_DEG,),
    "window_s": (_Q.POINTING_ERROR_DEG,),
    "after_s": (_Q.POINTING_ERROR_DEG,),
}
#: The multiloop "loops" and the quantities that have a form there (``mimo``: multiloop
#: disk margins at the plant input and ``1/max sigma(S)``; ``mimo_io``: the input-output disk
#: margin); any other loop quantity has no such form and is refused there.
MULTILOOP_QUANTITIES: dict[str, tuple[Quantity, ...]] = {
    "mimo": (_Q.GAIN_MARGIN_DB, _Q.PHASE_MARGIN_DEG, _Q.MODULUS_MARGIN, _Q.DISK_MARGIN_DB),
    "mimo_io": (_Q.GAIN_MARGIN_DB, _Q.DISK_MARGIN_DB, _Q.PHASE_MARGIN_DEG),
}
_CHANNELS = ("T_x", "T_y", "T_z")


def validate_requirements(
    reqs: tuple[Requirement, ...], *, where: str, actuators: ActuatorSet | None
) -> None:
    """Refuse every requirement the evaluation (:mod:`acs.review.requirements`) cannot
    evaluate as written: the one validator of requirements, run when any command loads a
    design file. Messages name the file, the requirement, the field and its value.

    Rules: a parameter only on the quantities that read it (:data:`PARAMETER_QUANTITIES`);
    ``mimo``/``mimo_io`` only for quantities with that form (:data:`MULTILOOP_QUANTITIES`),
    ``mimo_io`` not ``over = "hinge_angles"``;
    ``flexible_attenuation_db`` assesses every input channel together, so its ``loops`` (if
    given) are ``T_x, T_y, T_z``; ``frequency_dispersion`` in ``[0, 1)``; ``band_deg`` and
    ``window_s`` > 0; no pointing window with ``metric = "final"`` (the last sample);
    ``momentum_peak_Nms`` needs reaction wheels when the design names its actuators.
    """

    def bad(r: Requirement, field: str, value: object, why: str) -> DesignError:
        return DesignError(f"requirement {r.id!r}: {field} = {show(value)}: {why}", where=where)

    for r in reqs:
        q = r.quantity
        for key, value in r.params.items():
            owners = PARAMETER_QUANTITIES.get(key)
            if owners is not None and q not in owners:
                raise bad(
                    r,
                    key,
                    value,
                    f"does not apply to {q.key} (it applies to {', '.join(o.key for o in owners)})",
                )
        for loop, owners in MULTILOOP_QUANTITIES.items():
            if loop in r.loops and q is not _Q.FLEXIBLE_ATTENUATION_DB and q not in owners:
                raise bad(
                    r,
                    "loops",
                    list(r.loops),
                    f"{q.key} has no {loop!r} form (loop {loop!r} takes "
                    f"{', '.join(o.key for o in owners)}); name the loops {', '.join(_CHANNELS)}",
                )
        if "mimo_io" in r.loops and r.params.get("over") == "hinge_angles":
            raise bad(
                r,
                "over",
                "hinge_angles",
                "the hinge sweep analyses the plant input only: loop 'mimo_io' is evaluated at "
                "the design point (drop over, or split the requirement)",
            )
        if q is _Q.FLEXIBLE_ATTENUATION_DB and sorted(r.loops) != sorted(_CHANNELS):
            raise bad(
                r,
                "loops",
                list(r.loops),
                f"{q.key} assesses every kept mode on all input channels together; omit "
                f"loops or give {', '.join(_CHANNELS)}",
            )
        d = r.params.get("frequency_dispersion")
        if d is not None and not 0.0 <= float(d) < 1.0:
            raise bad(r, "frequency_dispersion", d, "must be in [0, 1) (0.2 = +-20 %)")
        for key in ("band_deg", "window_s"):
            v = r.params.get(key)
            if v is not None and not float(v) > 0.0:
                raise bad(r, key, v, "must be > 0")
        if r.params.get("metric") == "final":
            for key in ("window_s", "after_s"):
                if key in r.params:
                    raise bad(
                        r, key, r.params[key], "metric = 'final' reads the last sample: no window"
                    )
        if q is _Q.MOMENTUM_PEAK_NMS and actuators is not None and actuators.wheels is None:
            raise bad(
                r,
                "quantity",
                q.key,
                "needs reaction wheels, but the design's [actuators] have none",
            )
