"""Evaluate a design's requirements: loop requirements on a :class:`LoopAnalysis`, scenario
requirements on the metrics of a nonlinear flight.

Loop requirements (loop broken at the plant input, loop-at-a-time, the other loops closed;
the requirement's value is the worst over its loops):

============================  =============================================  =================
quantity                      per channel ``T_x, T_y, T_z``                  loop ``mimo``
============================  =============================================  =================
``gain_margin_db``            classical, both directions: ``min(GM up,       multiloop disk
                              |GM down|)`` (a conditionally stable loop      gain margin
                              fails on the smaller one)
``phase_margin_deg``          classical, ``min |PM|`` over all crossings     multiloop disk
                                                                             phase margin
``modulus_margin``            ``min |1 + l|``                                ``1/max sigma(S)``
``delay_margin_s``            smallest destabilising delay                   (not defined)
``disk_gain_margin_db``       loop-at-a-time disk (``sigma = 0``)            multiloop disk
``flexible_attenuation_db``   every kept flexible mode, all input channels   (same)
============================  =============================================  =================

Loop ``mimo_io`` (``gain_margin_db``, ``disk_gain_margin_db``, ``phase_margin_deg`` only):
the disk-based gain/phase margin of the input-output disk margin, every plant input *and*
output perturbed at once (:func:`acs.analysis.disk.io_disk_margin`, MATLAB's ``MMIO``).

Every requirement row (value, worst item, verdict) comes from one binding item (the worst
failing one, else the one with the least margin; :class:`RequirementResult`), and says why.

``flexible_attenuation_db`` assesses each lightly damped mode of the plant over
``frequency_dispersion`` (default 0.2) and the damping range of
:class:`acs.analysis.ModeUncertainty`: with ``stabilisation = "gain"`` (default) every mode
must be gain-stabilised by ``min`` dB; with ``"gain_or_phase"`` a mode may instead be
phase-stabilised with every local 0 dB crossing's ``|PM|`` >= ``phase_margin_deg``
(default 30 deg); a phase-stabilised mode with no local crossing lies inside the bandwidth and
is covered by the rigid-body margins (reported as such); a mode below 0 dB but short of
``min`` dB must then be phase-stabilised at its peak (``arg l`` there at least
``phase_margin_deg`` from -180 deg in every case: the PM it would have were the peak to reach
0 dB). A passing row shows the smallest
attenuation of the gain-stabilised modes (dB); a failing one its binding mode: a
phase-stabilised mode with its PM in deg ("phase-stabilised, PM x deg < y"), or a mode
short of ``min`` dB, whichever falls shortest relative to its own limit.

``over = "hinge_angles"`` (gain, phase, modulus, delay and disk margins): the requirement
must hold at the design's operating point and at every angle of the hinge sweep (every hinged
appendage at once, controller fixed); the worst item is named with its angle.

Scenario requirements read :class:`acs.verify.result.Metrics` of the named scenario's flight.
An unstable closed loop fails every loop requirement (no margins are reported for it); a
failed flight fails its scenario's requirements.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from acs.analysis.analyse import LoopAnalysis
from acs.analysis.flexible import ModeStabilisation, Stabilisation
from acs.analysis.results import Result
from acs.design.spec import Quantity, Requirement
from acs.errors import AcsInputError
from acs.verify.metrics import pointing_stats, settling_time
from acs.verify.result import SimulationResult

DEG = math.pi / 180.0

#: default frequency dispersion of a flexible requirement without ``frequency_dispersion``.
DEFAULT_DISPERSION = 0.2
#: default phase margin a phase-stabilised mode needs under ``"gain_or_phase"``.
DEFAULT_FLEX_PHASE_MARGIN_DEG = 30.0

UNITS = {
    Quantity.GAIN_MARGIN_DB: "dB",
    Quantity.PHASE_MARGIN_DEG: "deg",
    Quantity.MODULUS_MARGIN: "",
    Quantity.DELAY_MARGIN_S: "s",
    Quantity.DISK_MARGIN_DB: "dB",
    Quantity.FLEXIBLE_ATTENUATION_DB: "dB",
    Quantity.SETTLING_TIME_S: "s",
    Quantity.TRACKING_SETTLING_TIME_S: "s",
    Quantity.OVERSHOOT_PERCENT: "%",
    Quantity.RISE_TIME_S: "s",
    Quantity.PEAK_TIME_S: "s",
    Quantity.POINTING_ERROR_DEG: "deg",
    Quantity.TORQUE_PEAK_NM: "N m",
    Quantity.TORQUE_RMS_NM: "N m",
    Quantity.MOMENTUM_PEAK_NMS: "N m s",
    Quantity.SATURATION_TIME_S: "s",
}


@dataclass(frozen=True, kw_only=True)
class ItemValue(Result):
    """The value of a requirement on one item (a loop, a mode, the scenario).

    ``unit`` and ``limit`` are set when the item is judged on another criterion than the
    requirement's own (a phase-stabilised mode: its PM in deg against ``phase_margin_deg``);
    ``None`` means the requirement's unit and limit. ``note`` says how the item was judged.
    """

    item: str
    value: float | None
    passed: bool
    note: str = ""
    unit: str | None = None
    limit: float | None = None


@dataclass(frozen=True, kw_only=True)
class RequirementResult(Result):
    """One requirement evaluated.

    ``value``, ``unit``, ``worst`` (its item) and ``passed`` all come from one **binding**
    item: the worst failing item when one fails (an unevaluated item first, then the largest
    shortfall relative to the item's limit), else the item with the least margin in the
    requirement's own unit (any item when none has it). ``binding_limit`` is the binding
    item's own limit when it is judged on another criterion (``None``: ``limit``); ``why``
    says why the row is what it is (the binding item's note, or its shortfall when failing).
    ``items`` holds every item; ``value`` is ``None`` when nothing could be evaluated
    (unstable loop, failed flight), and ``passed`` is then false. ``message`` is the one-line
    verdict.
    """

    id: str
    quantity: str
    sense: str
    limit: float
    unit: str
    context: str  #: "loop" or "scenario:<name>"
    value: float | None
    worst: str
    passed: bool
    message: str
    items: tuple[ItemValue, ...]
    description: str = ""
    binding_limit: float | None = None
    why: str = ""


def _ok(value: float, r: Requirement) -> bool:
    if math.isnan(value):
        return False
    return value >= r.limit if r.sense == "min" else value <= r.limit


def format_value(v: float | None, digits: int = 4) -> str:
    """A value for a message: ``n/a`` for None, ``inf``/``-inf``, else ``digits`` significant."""
    if v is None:
        return "n/a"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return f"{v:.{digits}g}"


def _op(r: Requirement, passed: bool = True) -> str:
    if r.sense == "min":
        return ">=" if passed else "<"
    return "<=" if passed else ">"


def _verdict(
    r: Requirement,
    value: float | None,
    worst: str,
    passed: bool,
    why: str = "",
    *,
    unit: str | None = None,
    limit: float | None = None,
) -> str:
    """``<id>: <quantity> = <value> <unit> (<worst>), required <op> <limit>[; <why>]``, with
    the binding item's unit and, when it has its own, limit."""
    unit = UNITS[r.quantity] if unit is None else unit
    where = f" ({worst})" if worst else ""
    head = f"{r.id}: {r.quantity.key} = {format_value(value)}{' ' + unit if unit else ''}{where}"
    if limit is None:
        tail = f", required {_op(r)} {r.limit:g}"
    else:  # judged on the item's own criterion
        tail = f", required {_op(r)} {limit:g}{' ' + unit if unit else ''} for this item"
    return head + tail + (f"; {why}" if why else "")


def _shortfall(r: Requirement, i: ItemValue) -> float:
    """How far ``i`` is on the wrong side of its limit, relative to it (``inf``: no value)."""
    if i.value is None or math.isnan(i.value):
        return math.inf
    lim = r.limit if i.limit is None else i.limit
    d = (lim - i.value) if r.sense == "min" else (i.value - lim)
    if math.isinf(d):
        return d
    return d / (abs(lim) if lim else 1.0)


def _binding(r: Requirement, items: Sequence[ItemValue]) -> ItemValue:
    """The item a requirement row shows (see :class:`RequirementResult`)."""
    failing = [i for i in items if not i.passed]
    if failing:
        return max(failing, key=lambda i: _shortfall(r, i))  # first of equals
    valued = [i for i in items if i.value is not None]
    own = [i for i in valued if i.unit is None]
    pool = own or valued or list(items)
    return max(pool, key=lambda i: _shortfall(r, i))


def _why(r: Requirement, b: ItemValue, unit: str) -> str:
    if b.note or b.passed:
        return b.note
    lim = r.limit if b.limit is None else b.limit
    if b.value is None:
        return "not evaluated"
    return f"{format_value(b.value)}{' ' + unit if unit else ''} {_op(r, False)} {lim:g}"


def _result(
    r: Requirement, items: Sequence[ItemValue], *, context: str, why: str = ""
) -> RequirementResult:
    value: float | None = None
    unit = UNITS[r.quantity]
    limit: float | None = None
    if not items:  # unstable loop, failed flight: nothing evaluated
        passed, worst = False, ""
        why = why or "not evaluated"
        message = _verdict(r, None, "", False, why)
    else:
        b = _binding(r, items)
        value, worst, limit = b.value, b.item, b.limit
        unit = unit if b.unit is None else b.unit
        passed = all(i.passed for i in items)
        why = why or _why(r, b, unit)
        if value is None:  # e.g. every mode phase-stabilised inside the bandwidth
            message = f"{r.id}: {'met' if passed else 'not met'} ({worst}: {why})"
        else:
            message = _verdict(r, value, worst, passed, why, unit=b.unit, limit=limit)
    return RequirementResult(
        id=r.id,
        quantity=r.quantity.key,
        sense=r.sense,
        limit=r.limit,
        unit=unit,
        context=context,
        value=value,
        worst=worst,
        passed=passed,
        message=message,
        items=tuple(items),
        description=r.description,
        binding_limit=limit,
        why=why,
    )


def _channel_value(r: Requirement, analysis: LoopAnalysis, loop: str) -> float:
    q = r.quantity
    if loop == "mimo_io":
        io = analysis.io_disk
        if q not in (Quantity.GAIN_MARGIN_DB, Quantity.DISK_MARGIN_DB, Quantity.PHASE_MARGIN_DEG):
            raise AcsInputError(
                f"requirement {r.id!r}: {q.key} has no input-output form; loop 'mimo_io' "
                "takes gain_margin_db, disk_gain_margin_db and phase_margin_deg"
            )
        if io is None:
            raise AcsInputError(
                f"requirement {r.id!r}: loop 'mimo_io' needs the loop analysed at both the "
                "plant input and output (not available over the hinge angle)"
            )
        if q is Quantity.PHASE_MARGIN_DEG:
            return io.phase_margin_deg
        return min(-io.gain_margin_db[0], io.gain_margin_db[1])
    pa = analysis.input
    assert pa is not None
    if loop == "mimo":
        d = pa.multiloop_disk
        if q in (Quantity.GAIN_MARGIN_DB, Quantity.DISK_MARGIN_DB):
            return min(-d.gain_margin_db[0], d.gain_margin_db[1])
        if q is Quantity.PHASE_MARGIN_DEG:
            return d.phase_margin_deg
        if q is Quantity.MODULUS_MARGIN:
            return 1.0 / pa.sensitivity_peak
        raise AcsInputError(
            f"requirement {r.id!r}: {q.key} has no multiloop form; name the loops T_x, T_y, T_z"
        )
    c = pa.channel(loop)
    cl = c.classical
    if q is Quantity.GAIN_MARGIN_DB:
        return min(cl.gain_margin_db, -cl.gain_reduction_margin_db)
    if q is Quantity.PHASE_MARGIN_DEG:
        return abs(cl.phase_margin_deg)
    if q is Quantity.MODULUS_MARGIN:
        return cl.modulus_margin
    if q is Quantity.DELAY_MARGIN_S:
        return cl.delay_margin
    if q is Quantity.DISK_MARGIN_DB:
        return min(-c.disk.gain_margin_db[0], c.disk.gain_margin_db[1])
    raise AssertionError(q)


def dispersion_of(r: Requirement) -> float:
    """The frequency dispersion a flexible requirement asks for."""
    return float(r.params.get("frequency_dispersion", DEFAULT_DISPERSION))


def _flexible_items(r: Requirement, modes: Sequence[ModeStabilisation]) -> list[ItemValue]:
    """One item per mode: a gain-stabilised mode's attenuation (dB, against ``min``); a
    phase-stabilised one's worst PM (deg, against ``phase_margin_deg``) under
    ``"gain_or_phase"``, or its (negative) attenuation, failing, under ``"gain"``."""
    rule = str(r.params.get("stabilisation", "gain"))
    pm_min = float(r.params.get("phase_margin_deg", DEFAULT_FLEX_PHASE_MARGIN_DEG))
    items = []
    for m in modes:
        label = f"{m.mode.name} {m.mode.freq_hz:.3g} Hz"
        att = m.attenuation_db
        if m.kind is Stabilisation.GAIN and not _ok(att, r) and rule == "gain_or_phase":
            # below 0 dB but by less than the required attenuation: it must then be
            # phase-stabilised at its peak (the PM it would have, were the peak at 0 dB)
            pm = m.peak_phase_margin_deg
            ok = bool(pm >= pm_min)
            rel = ">=" if ok else "<"
            note = (
                f"attenuation {format_value(att)} dB < {r.limit:g}: phase-stabilised at its "
                f"peak, phase {format_value(pm, 3)} deg from -180 {rel} {pm_min:g}"
            )
            items.append(
                ItemValue(item=label, value=pm, passed=ok, note=note, unit="deg", limit=pm_min)
            )
        elif m.kind is Stabilisation.GAIN:
            ok = _ok(att, r)
            note = "gain-stabilised" + (
                "" if ok else f", attenuation {format_value(att)} dB {_op(r, False)} {r.limit:g}"
            )
            items.append(ItemValue(item=label, value=att, passed=ok, note=note))
        elif rule == "gain":
            items.append(
                ItemValue(
                    item=label,
                    value=att,
                    passed=False,
                    note=f"not gain-stabilised: peak {m.worst_peak_db:+.3g} dB "
                    f"(worst case x{m.worst_case.freq_scale:.3g}, {m.worst_case.channel})"
                    + (", inside the bandwidth: the loop without the mode" if m.in_band else ""),
                )
            )
        else:
            pm = m.worst_phase_margin_deg
            if pm is None:
                note = "phase-stabilised inside the bandwidth (rigid-body margins apply)"
                items.append(ItemValue(item=label, value=None, passed=True, note=note))
            else:
                ok = pm >= pm_min
                rel = ">=" if ok else "<"
                note = f"phase-stabilised, PM {format_value(pm, 3)} deg {rel} {pm_min:g}"
                items.append(
                    ItemValue(item=label, value=pm, passed=ok, note=note, unit="deg", limit=pm_min)
                )
    return items


def evaluate_loop_requirement(
    r: Requirement,
    analysis: LoopAnalysis,
    flexible: Mapping[float, Sequence[ModeStabilisation]] | None = None,
    over: Sequence[tuple[str, LoopAnalysis]] | None = None,
) -> RequirementResult:
    """Evaluate the loop requirement ``r`` on ``analysis``: its value per loop (or per
    flexible mode for ``flexible_attenuation_db``), the worst one binding, as the
    quantities are defined in the module docstring; an unstable closed loop fails it.

    ``flexible`` maps a frequency
    dispersion to the per-mode assessment at that dispersion (default: ``analysis.flexible``
    whatever its dispersion). ``over``: further (label, analysis) points — the hinge sweep
    of an ``over = "hinge_angles"`` requirement — whose loops count as items too.

    Raises
    ------
    AcsInputError
        ``r`` is not a loop requirement, or a flexible requirement has no flexible-mode
        assessment.
    """
    if r.quantity.context != "loop":
        raise AcsInputError(f"requirement {r.id!r}: {r.quantity.key} is not a loop requirement")
    if not analysis.stability.stable:
        return _result(r, [], context="loop", why=analysis.message or "closed loop unstable")
    if r.quantity is Quantity.FLEXIBLE_ATTENUATION_DB:
        d = dispersion_of(r)
        modes = (flexible or {}).get(d, analysis.flexible)
        if modes is None:
            raise AcsInputError(f"requirement {r.id!r}: no flexible-mode assessment")
        if not modes:
            item = ItemValue(item="no flexible mode", value=math.inf, passed=True)
            return _result(r, [item], context="loop")
        return _result(r, _flexible_items(r, modes), context="loop")
    items = []
    for loop in r.loops:
        v = _channel_value(r, analysis, loop)
        items.append(ItemValue(item=loop, value=v, passed=_ok(v, r)))
    if over is not None:
        context = "loop over the hinge angle"
        for label, a in over:
            if not a.stability.stable:
                items.append(ItemValue(item=label, value=None, passed=False, note="unstable"))
                continue
            for loop in r.loops:
                v = _channel_value(r, a, loop)
                items.append(ItemValue(item=f"{loop} at {label}", value=v, passed=_ok(v, r)))
        return _result(r, items, context=context)
    return _result(r, items, context="loop")


def scenario_value(r: Requirement, res: SimulationResult) -> float:
    """The value of a scenario requirement in a flight's metrics."""
    m = res.metrics
    q = r.quantity
    if q in (Quantity.SETTLING_TIME_S, Quantity.TRACKING_SETTLING_TIME_S):
        tracking = q is Quantity.TRACKING_SETTLING_TIME_S
        if "band_deg" in r.params:  # the requirement's band, not the scenario's
            return _settling(res, float(r.params["band_deg"]) * DEG, tracking=tracking)
        v = m.tracking_settling_time if tracking else m.settling_time
        return _or_inf(v)
    if q is Quantity.OVERSHOOT_PERCENT:
        return 100.0 * (m.overshoot or 0.0)
    if q in (Quantity.RISE_TIME_S, Quantity.PEAK_TIME_S):
        if m.manoeuvre_axis is None:
            raise AcsInputError(
                f"requirement {r.id!r}: {q.key} needs a manoeuvre (slew or an "
                f"initial error) in scenario {r.scenario!r}"
            )
        return _or_inf(m.rise_time if q is Quantity.RISE_TIME_S else m.peak_time)
    if q is Quantity.TORQUE_PEAK_NM:
        return max(m.torque_peak)
    if q is Quantity.TORQUE_RMS_NM:
        return max(m.torque_rms)
    if q is Quantity.MOMENTUM_PEAK_NMS:
        if m.wheel_momentum_peak is None:
            raise AcsInputError(f"requirement {r.id!r}: {q.key} needs reaction wheels")
        return m.wheel_momentum_peak
    if q is Quantity.SATURATION_TIME_S:
        return m.torque_saturation_time + m.momentum_saturation_time
    if q is Quantity.POINTING_ERROR_DEG:
        signal = str(r.params.get("signal", "bus"))
        if signal == "bus":
            stats = m.bus
        elif signal in m.nodes:
            stats = m.nodes[signal]
        else:
            raise AcsInputError(
                f"requirement {r.id!r}: unknown pointing signal {signal!r}; "
                f"have bus, {', '.join(m.nodes) or '(no nodes)'}"
            )
        metric = str(r.params.get("metric", "peak"))
        prefix = "theta_" if signal == "bus" else f"{signal}_"
        if metric == "final":  # the error norm at the last sample
            return float(np.linalg.norm(_xyz(res, prefix)[-1])) / DEG
        if "after_s" in r.params or "window_s" in r.params:  # the requirement's window
            w0, _, rw = m.window
            stats = pointing_stats(
                res.t,
                _xyz(res, prefix),
                float(r.params.get("after_s", w0)),
                float(r.params.get("window_s", rw)),
            )
        return float(getattr(stats, metric)) / DEG
    raise AssertionError(q)


def _xyz(res: SimulationResult, prefix: str) -> np.ndarray:
    """The three columns ``<prefix>x, <prefix>y, <prefix>z`` (by exact name: a prefix
    match would also take e.g. a hinge named ``theta_arm``)."""
    return np.column_stack([res.column(f"{prefix}{a}") for a in "xyz"])


def _or_inf(v: float | None) -> float:
    return math.inf if v is None else v


def _settling(res: SimulationResult, band: float, *, tracking: bool) -> float:
    """Settling time into ``band`` (rad) on the flight's time series, as
    :func:`acs.verify.metrics.compute_metrics` defines it (``inf``: not settled): of the
    error to the final target from the manoeuvre start, or (``tracking``) of the tracking
    error from the manoeuvre end."""
    m = res.metrics
    if tracking:
        v = settling_time(res.t, _xyz(res, "theta_"), band, m.manoeuvre_end)
    else:
        v = settling_time(res.t, _xyz(res, "target_error_"), band, m.manoeuvre_start)
    return _or_inf(v)


def evaluate_scenario_requirement(
    r: Requirement, flight: SimulationResult | None, failure: str = ""
) -> RequirementResult:
    """Evaluate a scenario requirement on its flight (``None``: the flight failed)."""
    context = f"scenario:{r.scenario}"
    if flight is None:
        return _result(r, [], context=context, why=f"flight failed: {failure}")
    v = scenario_value(r, flight)
    return _result(r, [ItemValue(item=str(r.scenario), value=v, passed=_ok(v, r))], context=context)


__all__ = [
    "DEFAULT_DISPERSION",
    "DEFAULT_FLEX_PHASE_MARGIN_DEG",
    "ItemValue",
    "RequirementResult",
    "dispersion_of",
    "evaluate_loop_requirement",
    "evaluate_scenario_requirement",
    "format_value",
    "scenario_value",
]
