"""Campaign files (TOML, ``schema_version = 1``) -> :class:`acs.campaign.spec.CampaignSpec`.

Format in ``docs/campaigns.md``. The design path is relative to the campaign file's folder.
Every error names the file, the table and the field and echoes the value (unknown keys
with a did-you-mean). Parameter names are checked against the design's model and the
requirement ids against the design by :func:`check_against_design`.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

from acs.campaign.distributions import Choice, LogUniform, Normal, Sampler, Uniform
from acs.campaign.perturb import parameter_kind
from acs.campaign.spec import CampaignSpec, Parameter, Statistics, WorstCaseSettings
from acs.design.spec import DesignSpec
from acs.errors import AcsInputError
from acs.io.toml_schema import Table, show, type_name
from acs.model.spec import Spacecraft

SCHEMA_VERSION = 1
_TOP = (
    "schema_version",
    "name",
    "description",
    "design",
    "seed",
    "sampler",
    "samples",
    "requirements",
    "analysis",
    "flights",
    "statistics",
    "worst_case",
    "parameter",
)
_DIST_KEYS = {
    "uniform": ("low", "high"),
    "normal": ("mean", "std", "low", "high"),
    "log_uniform": ("low", "high"),
    "choice": ("values",),
}


def load_campaign(path: Path) -> CampaignSpec:
    """Read a campaign TOML file and parse it with :func:`parse_campaign`.

    The format is in ``docs/campaigns.md``; the design file it names (relative to the
    campaign file's folder) must exist.

    Raises
    ------
    AcsInputError
        The file is missing or unreadable, not TOML, or its content is invalid.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise AcsInputError(f"campaign file not found: {path}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise AcsInputError(f"cannot read the campaign file ({exc})", where=str(path)) from None
    try:
        doc = tomllib.loads(text)
    except ValueError as exc:
        raise AcsInputError(f"not valid TOML ({exc})", where=str(path)) from None
    return parse_campaign(doc, path=path)


def _distribution(t: Table) -> Uniform | Normal | LogUniform | Choice:
    kind = t.string("distribution", choices=tuple(_DIST_KEYS))
    t.check_keys(("name", "distribution", *_DIST_KEYS[kind]), required=("name",))
    try:
        if kind == "uniform":
            return Uniform(low=t.number("low"), high=t.number("high"))
        if kind == "log_uniform":
            return LogUniform(low=t.number("low"), high=t.number("high"))
        if kind == "normal":
            lo = t.number("low") if t.has("low") else None
            hi = t.number("high") if t.has("high") else None
            return Normal(mean=t.number("mean"), std=t.number("std"), low=lo, high=hi)
        values = t.array("values", (None,))
        return Choice(values=tuple(float(v) for v in values))
    except AcsInputError as exc:
        if exc.where:
            raise
        raise t.error(exc.detail) from None


def _parameters(top: Table) -> tuple[Parameter, ...]:
    out, seen = [], set()
    for i, raw in enumerate(top.table_list("parameter")):
        t = Table.of(raw, where=top.where, name=f"parameter[{i}]", prefix=f"parameter[{i}].")
        name = t.string("name")
        t = Table(t.data, top.where, f"parameter {name!r}: ")
        if name in seen:
            raise t.error(f"parameter {name!r} given twice")
        seen.add(name)
        out.append(Parameter(name=name, distribution=_distribution(t)))
    if not out:
        raise top.error("no [[parameter]] tables: nothing is uncertain")
    return tuple(out)


def _statistics(top: Table) -> Statistics:
    if not top.has("statistics"):
        return Statistics()
    t = top.table("statistics")
    t.check_keys(("max_failure_probability", "confidence", "probability", "percentiles"))
    mfp = t.number("max_failure_probability") if t.has("max_failure_probability") else None
    if mfp is not None and not 0.0 <= mfp < 1.0:
        raise t.error(f"{t.name('max_failure_probability')} must be in [0, 1), got {mfp}")
    out = {}
    for key in ("confidence", "probability"):
        x = t.number(key, default=getattr(Statistics(), key))
        if not 0.0 < x < 1.0:
            raise t.error(f"{t.name(key)} must be in (0, 1), got {x}")
        out[key] = x
    pct = t.array("percentiles", (None,), default=list(Statistics().percentiles))
    if any(not 0.0 <= p <= 100.0 for p in pct):
        raise t.error(f"{t.name('percentiles')} must be in [0, 100], got {show(pct)}")
    return Statistics(max_failure_probability=mfp, percentiles=tuple(pct.tolist()), **out)


def _worst_case(top: Table) -> WorstCaseSettings | None:
    if not top.has("worst_case"):
        return None
    t = top.table("worst_case")
    t.check_keys(
        ("requirements", "starts", "corners", "max_evaluations", "global_evaluations", "population")
    )
    reqs = _strings(t, "requirements")
    corners = t.data.get("corners", True)
    if not isinstance(corners, bool):
        raise t.error(f"{t.name('corners')} must be true or false, got {show(corners)}")
    return WorstCaseSettings(
        requirements=reqs,
        starts=t.integer("starts", default=3, low=0),
        corners=corners,
        max_evaluations=t.integer("max_evaluations", default=60, low=1),
        global_evaluations=t.integer("global_evaluations", default=1000, low=0, high=10_000_000),
        population=_population(t),
    )


def _population(t: Table) -> int:
    """``population``: 0 (automatic) or the members of the differential evolution, >= 5
    (its mutation draws 3 others) and within ``global_evaluations``."""
    n = t.integer("population", default=0, low=0)
    budget = t.integer("global_evaluations", default=1000, low=0, high=10_000_000)
    if 0 < n < 5:
        raise t.error(f"{t.name('population')} must be 0 (automatic) or >= 5, got {n}")
    if budget and n > budget:
        raise t.error(
            f"{t.name('population')} must be <= {t.name('global_evaluations')} ({budget}), got {n}"
        )
    return n


def _flag(t: Table, key: str) -> bool:
    v = t.data.get(key, False)
    if not isinstance(v, bool):
        raise t.error(f"{t.name(key)} must be true or false, got {show(v)}")
    return v


def _strings(t: Table, key: str) -> tuple[str, ...]:
    v = t.data.get(key, [])
    if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
        raise t.error(f"{t.name(key)} must be an array of strings, got {type_name(v)} {show(v)}")
    return tuple(v)


def parse_campaign(doc: dict, *, path: Path) -> CampaignSpec:
    """Build a :class:`CampaignSpec` from a parsed document (see :func:`load_campaign`)."""
    top = Table.of(doc, where=str(path), name="the campaign file")
    top.check_keys(_TOP, required=("schema_version", "design", "parameter"))
    if top.integer("schema_version") != SCHEMA_VERSION:
        raise top.error(f"schema_version must be {SCHEMA_VERSION}, got {doc['schema_version']}")
    design = path.parent / top.string("design")
    if not design.is_file():
        raise top.error(f"design: file not found: {design}")
    sampler = Sampler(
        top.string("sampler", default="monte_carlo", choices=[s.value for s in Sampler])
    )
    return CampaignSpec(
        name=top.string("name", default=path.stem),
        description=top.string("description", default=""),
        path=path,
        design_path=design,
        parameters=_parameters(top),
        sampler=sampler,
        samples=top.integer("samples", default=100, low=1, high=10_000_000),
        seed=top.integer("seed", default=0, low=0),
        requirements=_strings(top, "requirements"),
        analysis=top.string("analysis", default="fast", choices=("fast", "full")),
        flights=_flag(top, "flights"),
        statistics=_statistics(top),
        worst_case=_worst_case(top),
    )


def check_against_design(c: CampaignSpec, spec: DesignSpec, sc: Spacecraft) -> None:
    """Parameter names against the model, requirement ids against the design's loop
    requirements; factors must stay > 0 and delays >= 0 over their whole range."""
    where = str(c.path)
    for p in c.parameters:
        try:
            kind = parameter_kind(p.name, sc)
        except AcsInputError as exc:
            raise AcsInputError(exc.detail, where=where) from None
        lo, hi = p.distribution.bounds()
        if isinstance(p.distribution, Normal) and kind != "value":
            lo = p.distribution.low if p.distribution.low is not None else -float("inf")
        if kind == "factor" and lo <= 0.0:
            raise AcsInputError(
                f"parameter {p.name!r}: a factor must stay > 0, its range reaches {lo}"
                + (
                    " (truncate the normal with low = ...)"
                    if isinstance(p.distribution, Normal)
                    else ""
                ),
                where=where,
            )
        if kind == "nonnegative" and lo < 0.0:
            raise AcsInputError(
                f"parameter {p.name!r}: must stay >= 0, its range reaches {lo}", where=where
            )
    loop_ids = [r.id for r in spec.requirements if r.quantity.context == "loop"]
    flown = [r.id for r in spec.requirements if r.quantity.context == "scenario"] * c.flights
    for rid in c.requirements:
        if rid not in loop_ids + flown:
            have = "loop" + " or (flights = true) scenario" * c.flights
            raise AcsInputError(
                f"requirements: {rid!r} is not a {have} requirement of {spec.name}; have "
                f"{loop_ids + flown}",
                where=where,
            )
    for rid in c.worst_case.requirements if c.worst_case else ():
        if rid not in loop_ids:
            raise AcsInputError(
                f"worst_case.requirements: {rid!r} is not a loop requirement of {spec.name}; "
                f"have {loop_ids}",
                where=where,
            )
    if not loop_ids and not flown:
        raise AcsInputError(f"design {spec.name} has no loop requirement to evaluate", where=where)


__all__ = ["SCHEMA_VERSION", "check_against_design", "load_campaign", "parse_campaign"]
