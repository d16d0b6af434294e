"""Design files (TOML, ``schema_version = 1``) -> :class:`acs.design.spec.DesignSpec`.

The format is documented in ``docs/design.md``. Units are in the field names and converted
to SI here (``rate_hz``, ``noise_arcsec``, ``theta_max_deg``...). Paths (the model, the
scenarios) are relative to the design file's folder. Every error is a
:class:`acs.design.errors.DesignError` naming the file, the section and the field and
echoing the value, e.g. ``designs/seed_lqg.toml: controller.lqr: unknown key 'theta_mx_deg'
(did you mean 'theta_max_deg'?)``; a missing model file is named as such.

Public API: :func:`load_design`, :func:`parse_design`, :data:`SCHEMA_VERSION`. The
``[actuators]``/``[sensors]`` tables are read by :mod:`acs.io.hardware_file`, the
``[[requirement]]`` tables by :mod:`acs.io.requirement_file`; :func:`write_design_outputs`
(:mod:`acs.io.design_output`) is re-exported here.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from pathlib import Path

from acs.design.errors import DesignError
from acs.design.filters import Notch
from acs.design.hardware import torque_capacity
from acs.design.kalman import ProcessNoise
from acs.design.lqg import LqrWeights
from acs.design.mpc import MpcSettings
from acs.design.mpc_qp import QpFormulation, StateBounds
from acs.design.placement import NotchPolicy
from acs.design.spec import (
    CheckSpec,
    ControllerFamily,
    Decoupling,
    DesignSpec,
    EstimatorOptions,
    LqgSpec,
    MpcSpec,
    NotchSpec,
    PdNotchSpec,
    PlantSpec,
    SamplingSpec,
)
from acs.errors import AcsInputError
from acs.hardware.actuators import ActuatorSet
from acs.hardware.sensors import SensorSuite
from acs.io.design_output import write_design_outputs
from acs.io.design_table import DesignTable
from acs.io.hardware_file import parse_actuators, parse_sensors
from acs.io.requirement_file import parse_requirement, validate_requirements
from acs.io.toml_schema import Table, show, type_name
from acs.model.linearise import Reference
from acs.model.truncated_model import Truncation
from acs.model.truncation import TruncationRule
from acs.review.baseline import DEFAULT_TOLERANCES

__all__ = [
    "SCHEMA_VERSION",
    "load_design",
    "parse_design",
    "validate_requirements",
    "write_design_outputs",
]

#: The design-file schema this version of acs reads.
SCHEMA_VERSION = 1

DEG = math.pi / 180.0

_TOP = (
    "schema_version",
    "name",
    "description",
    "model",
    "plant",
    "sampling",
    "actuators",
    "sensors",
    "controller",
    "requirement",
    "verification",
    "check",
    "campaign",
)
_PLANT = (
    "reference",
    "truncation",
    "truncation_per_appendage",
    "hinge_angles_deg",
    "static_correction",
)
_SAMPLING = ("rate_hz", "delay_s")
_CTRL = ("family", "pd", "rolloff", "notch_auto", "notch", "lqr", "kalman", "mpc")
_PD = ("bandwidth_hz", "phase_margin_deg", "zeta", "integral_ratio", "decoupling", "feedforward")
_ROLL = ("freq_hz", "order")
_AUTO = (
    "enabled",
    "uncertainty",
    "margin_db",
    "depth_db",
    "min_participation",
    "min_freq_ratio",
    "max_nyquist_fraction",
    "max_notches",
    "damping_scale",
    "min_q",
    "max_q",
    "max_phase_cost_deg",
)
_NOTCH = ("freq_hz", "depth_db", "q", "zeta_z", "zeta_p", "axes", "label")
_LQR = (
    "theta_max_deg",
    "omega_max_deg_s",
    "torque_max_Nm",
    "elastic_energy_max_J",
    "integral_time_s",
)
_KAL = ("torque_noise_Nm", "modal_noise", "estimate_gyro_bias", "use_encoders")
_MPC = (
    "horizon",
    "formulation",
    "torque_max_Nm",
    "rate_max_deg_s",
    "momentum_max_Nms",
    "soft",
    "eps_abs",
    "eps_rel",
    "max_iter",
    "time_limit_s",
    "polishing",
    "slack_weight",
    "slack_quadratic",
)
_VER = ("scenarios",)


def load_design(path: Path) -> DesignSpec:
    """Read a design TOML file and parse it with :func:`parse_design`.

    Units in the field names are converted to SI and paths are taken relative to the
    file's folder (the module docstring and ``docs/design.md`` describe the format).

    Raises
    ------
    DesignError
        Invalid content, or the model file it names does not exist.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise DesignError(f"design file not found: {path}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DesignError(f"cannot read design file {path}: {exc}") from None
    try:
        doc = tomllib.loads(text)
    except ValueError as exc:
        raise DesignError(f"not valid TOML ({exc})", where=str(path)) from None
    return parse_design(doc, where=str(path), base_dir=path.parent, source=path)


def parse_design(
    doc: Mapping[str, object], *, where: str, base_dir: Path, source: Path | None = None
) -> DesignSpec:
    """Build a :class:`DesignSpec` from a parsed document (paths relative to ``base_dir``)."""
    if not isinstance(doc, dict):
        raise DesignError("a design file must be a TOML table", where=where)
    top = DesignTable(doc, where)
    _schema(top)
    top.check_keys(_TOP, required=("name", "model", "sampling", "controller"))
    name = top.string("name")
    if not name.strip():
        raise top.error(f"name must be a non-empty string, got {name!r}")
    model_path = (Path(base_dir) / top.string("model")).resolve()
    if not model_path.is_file():
        raise top.error(
            f"model: file not found: {top.string('model')!r} (resolved to {model_path})"
        )
    try:
        plant = _plant(top.sub("plant", _PLANT), _hinge_names(model_path))
        sampling = _sampling(top.sub("sampling", _SAMPLING))
        actuators, sensors = _hardware(top)
        family, controller = _controller(top.sub("controller", _CTRL), actuators, sampling)
        scenarios = _scenarios(top.sub("verification", _VER), base_dir)
        reqs = tuple(
            parse_requirement(e, k, where) for k, e in enumerate(top.table_list("requirement"))
        )
        validate_requirements(reqs, where=where, actuators=actuators)
        check = _check(top.sub("check", ("baseline", "tolerances")), base_dir)
        return DesignSpec(
            name=name,
            description=top.string("description", default=""),
            model_path=model_path,
            plant=plant,
            sampling=sampling,
            actuators=actuators,
            sensors=sensors,
            family=family,
            controller=controller,
            requirements=reqs,
            scenarios=scenarios,
            check=check,
            campaign=_campaign(top, base_dir),
            source=source,
        )
    except DesignError as exc:
        if exc.where and exc.where.startswith(where):
            raise
        raise exc.located(where) from None
    except AcsInputError as exc:  # the scenario-format hardware tables, truncation rules
        loc = (
            exc.where
            if exc.where and exc.where.startswith(where)
            else (f"{where}: {exc.where}" if exc.where else where)
        )
        raise DesignError(exc.detail, where=loc) from None


def _campaign(top: DesignTable, base_dir: Path) -> Path | None:
    """``campaign = "campaigns/x.toml"``: the robustness campaign ``acs report`` includes
    (docs/campaigns.md), relative to the design file."""
    if not top.has("campaign"):
        return None
    p = (Path(base_dir) / top.string("campaign")).resolve()
    if not p.is_file():
        raise top.error(f"campaign: file not found: {top.string('campaign')!r} (resolved to {p})")
    return p


def _schema(top: DesignTable) -> None:
    if not top.has("schema_version"):
        raise top.error(f"missing required key 'schema_version' (this acs reads {SCHEMA_VERSION})")
    v = top.data["schema_version"]
    if isinstance(v, bool) or not isinstance(v, int) or v != SCHEMA_VERSION:
        raise top.error(f"unsupported schema_version {show(v)} (this acs reads {SCHEMA_VERSION})")


def _hinge_names(model_path: Path) -> tuple[str, ...] | None:
    """Names of the model's hinged appendages (None: the model file does not parse; its
    own reading then says why)."""
    try:
        doc = tomllib.loads(model_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    apps = doc.get("appendage", [])
    if not isinstance(apps, list):
        return None
    return tuple(
        str(a.get("name")) for a in apps if isinstance(a, dict) and a.get("kind") == "hinged"
    )


def _plant(t: DesignTable, hinges: tuple[str, ...] | None = None) -> PlantSpec:
    ref = t.string("reference", default="inertial", choices=[r.value for r in Reference])
    trunc = None
    default = t.optional_string("truncation")
    per: dict[str, TruncationRule] = {}
    if t.has("truncation_per_appendage"):
        pt = t.table("truncation_per_appendage")
        for app in pt.data:
            per[app] = _rule(pt, app)
    if default is not None or per:
        trunc = Truncation(
            default=_rule(t, "truncation") if default else None, per_appendage=per or None
        )
    angles: dict[str, float] = {}
    if t.has("hinge_angles_deg"):
        ht = t.table("hinge_angles_deg")
        for h in ht.data:
            if hinges is not None and h not in hinges:
                raise ht.error(
                    f"{ht.name(h)}: no hinged appendage {h!r} in the model; hinged: {list(hinges)}"
                )
            angles[h] = ht.number(h) * DEG
    return PlantSpec(
        truncation=trunc,
        reference=Reference(ref),
        hinge_angles=angles,
        static_correction=t.flag("static_correction", False),
    )


def _rule(t: DesignTable, key: str) -> TruncationRule:
    text = t.string(key)
    try:
        return TruncationRule.parse(text)
    except AcsInputError as exc:
        raise t.error(f"{t.name(key)}: {exc.detail}") from None


def _sampling(t: DesignTable) -> SamplingSpec:
    rate = t.number("rate_hz", positive=True)
    # An attitude controller runs between once a day-ish and a MHz; outside, the design's
    # root-finding on the sampled loop has nothing to work with (1e-300 Hz gave NaN).
    if not 1e-5 <= rate <= 1e6:
        raise t.error(f"{t.name('rate_hz')} must be in [1e-5, 1e6] Hz, got {rate:g}")
    delay = t.number("delay_s", default=0.0, nonnegative=True)
    if delay > 1.0 / rate * (1 + 1e-12):
        raise t.error(
            f"{t.name('delay_s')} must be at most one sample (1/rate_hz = "
            f"{1 / rate:g} s), got {delay}"
        )
    return SamplingSpec(dt=1.0 / rate, delay=delay)


def _hardware(top: DesignTable) -> tuple[ActuatorSet | None, SensorSuite | None]:
    """``[actuators]`` and ``[sensors]`` in the scenario-file format (docs/verification.md),
    parsed by the scenario files' own reader (:mod:`acs.io.hardware_file`) so both files mean
    the same."""
    act = sens = None
    if top.has("actuators"):
        act = parse_actuators(
            Table.of(top.data["actuators"], where=f"{top.where}: actuators", name="actuators")
        )
    if top.has("sensors"):
        sens = parse_sensors(
            Table.of(top.data["sensors"], where=f"{top.where}: sensors", name="sensors")
        )
    return act, sens


def _controller(
    t: DesignTable, act: ActuatorSet | None, sampling: SamplingSpec
) -> tuple[ControllerFamily, PdNotchSpec | LqgSpec | MpcSpec]:
    fam = ControllerFamily(t.string("family", choices=[f.value for f in ControllerFamily]))
    own = {
        ControllerFamily.PD_NOTCH: {"pd", "rolloff", "notch_auto", "notch"},
        ControllerFamily.LQG: {"lqr", "kalman"},
        ControllerFamily.MPC: {"lqr", "kalman", "mpc"},
    }[fam]
    for key in t.data:
        if key != "family" and key not in own:
            raise t.error(
                f"{t.name(key)} does not apply to family {fam.value!r} (allowed: "
                f"{', '.join(sorted(own))})"
            )
    if fam is ControllerFamily.PD_NOTCH:
        return fam, _pd(t, sampling)
    capacity = torque_capacity(act)
    weights = _lqr(t.sub("lqr", _LQR), capacity)
    kal = t.sub("kalman", _KAL)
    est = EstimatorOptions(
        noise=ProcessNoise(
            torque=kal.triple("torque_noise_Nm", default=(1e-3, 1e-3, 1e-3)),
            modal=kal.number("modal_noise", default=0.0, nonnegative=True),
        ),
        estimate_gyro_bias=kal.flag("estimate_gyro_bias", False),
        use_encoders=kal.flag("use_encoders", False),
    )
    if fam is ControllerFamily.LQG:
        return fam, LqgSpec(weights=weights, estimator=est)
    m = t.sub("mpc", _MPC)
    if m.has("torque_max_Nm"):
        tmax = m.triple("torque_max_Nm")
    elif capacity is not None:
        tmax = capacity
    else:
        raise m.error(
            "the MPC needs a torque bound: give controller.mpc.torque_max_Nm or "
            "actuators with a torque limit"
        )
    bounds = StateBounds(
        rate_max=m.triple("rate_max_deg_s", scale=DEG) if m.has("rate_max_deg_s") else None,
        momentum_max=m.triple("momentum_max_Nms") if m.has("momentum_max_Nms") else None,
        soft=m.flag("soft", True),
    )
    horizon = m.integer("horizon", default=20, low=1, high=500)
    settings = MpcSettings(
        horizon=horizon,
        torque_max=tmax,
        bounds=bounds,
        formulation=QpFormulation(
            m.string("formulation", default="condensed", choices=[f.value for f in QpFormulation])
        ),
        eps_abs=m.number("eps_abs", default=1e-6, positive=True),
        eps_rel=m.number("eps_rel", default=1e-6, positive=True),
        max_iter=m.integer("max_iter", default=4000, low=1),
        time_limit=m.number("time_limit_s", default=0.0, nonnegative=True),
        polishing=m.flag("polishing", False),
        slack_weight=m.number("slack_weight", default=1.0, positive=True),
        slack_quadratic=m.number("slack_quadratic", default=100.0, nonnegative=True),
    )
    return fam, MpcSpec(weights=weights, estimator=est, settings=settings)


def _lqr(t: DesignTable, capacity: tuple[float, float, float] | None) -> LqrWeights:
    t.check_keys(_LQR, required=("theta_max_deg", "omega_max_deg_s"))
    energy = (
        t.number("elastic_energy_max_J", positive=True)
        if t.has("elastic_energy_max_J")
        else math.inf
    )
    return LqrWeights(
        theta_max=t.triple("theta_max_deg", scale=DEG),
        omega_max=t.triple("omega_max_deg_s", scale=DEG),
        torque_max=_torque_weight(t, capacity),
        elastic_energy_max=energy,
        integral_time=t.number("integral_time_s", positive=True)
        if t.has("integral_time_s")
        else None,
    )


def _torque_weight(
    t: DesignTable, capacity: tuple[float, float, float] | None
) -> tuple[float, float, float]:
    if t.has("torque_max_Nm"):
        return t.triple("torque_max_Nm")
    if capacity is None:
        raise t.error("give torque_max_Nm (the actuators set no torque limit)")
    return capacity


def _pd(t: DesignTable, sampling: SamplingSpec) -> PdNotchSpec:
    pd = t.sub("pd", _PD)
    which = pd.exactly_one(("bandwidth_hz", "phase_margin_deg"))
    roll = t.sub("rolloff", _ROLL)
    auto = t.sub("notch_auto", _AUTO)
    policy = None
    if auto.flag("enabled", True):
        d = NotchPolicy()
        policy = NotchPolicy(
            uncertainty=auto.number("uncertainty", default=d.uncertainty, nonnegative=True),
            margin_db=auto.number("margin_db", default=d.margin_db, positive=True),
            depth_db=auto.number("depth_db", default=d.depth_db, positive=True),
            min_participation=auto.number(
                "min_participation", default=d.min_participation, nonnegative=True
            ),
            min_freq_ratio=auto.number("min_freq_ratio", default=d.min_freq_ratio, positive=True),
            max_nyquist_fraction=auto.number(
                "max_nyquist_fraction", default=d.max_nyquist_fraction, positive=True
            ),
            max_notches=auto.integer("max_notches", default=d.max_notches, low=0, high=20),
            damping_scale=auto.number("damping_scale", default=d.damping_scale, positive=True),
            min_q=auto.number("min_q", default=d.min_q, positive=True),
            max_q=auto.number("max_q", default=d.max_q, positive=True),
            max_phase_cost_deg=auto.number(
                "max_phase_cost_deg", default=d.max_phase_cost_deg, positive=True
            ),
        )
    notches = []
    for k, entry in enumerate(t.table_list("notch")):
        nt = (
            DesignTable(entry, t.where, f"controller.notch[{k}].")
            if isinstance(entry, dict)
            else None
        )
        if nt is None:
            raise t.error(f"controller.notch[{k}] must be a table, got {type_name(entry)}")
        notches.append(_notch(nt, sampling))
    rolloff = roll.number("freq_hz", positive=True) if roll.has("freq_hz") else None
    if rolloff is not None and rolloff >= sampling.nyquist_hz:
        raise roll.error(
            f"{roll.name('freq_hz')} = {rolloff:g} Hz must be below the Nyquist "
            f"frequency {sampling.nyquist_hz:g} Hz"
        )
    return PdNotchSpec(
        bandwidth_hz=pd.number("bandwidth_hz", positive=True) if which == "bandwidth_hz" else None,
        phase_margin_deg=pd.number("phase_margin_deg", positive=True)
        if which != "bandwidth_hz"
        else None,
        zeta=pd.number("zeta", default=0.7, positive=True),
        integral_ratio=pd.number("integral_ratio") if pd.has("integral_ratio") else None,
        decoupling=Decoupling(
            pd.string("decoupling", default="inertia", choices=[d.value for d in Decoupling])
        ),
        feedforward=pd.flag("feedforward", True),
        rolloff_hz=rolloff,
        rolloff_order=roll.integer("order", default=2, low=2, high=8),
        notch_policy=policy,
        notches=tuple(notches),
    )


def _notch(t: DesignTable, sampling: SamplingSpec) -> NotchSpec:
    t.check_keys(_NOTCH, required=("freq_hz",))
    f = t.number("freq_hz", positive=True)
    if f >= sampling.nyquist_hz:
        raise t.error(
            f"{t.name('freq_hz')} = {f:g} Hz must be below the Nyquist frequency "
            f"{sampling.nyquist_hz:g} Hz (sample rate {1 / sampling.dt:g} Hz)"
        )
    label = t.string("label", default=f"notch {f:g} Hz")
    if t.has("zeta_z") or t.has("zeta_p"):
        if t.has("q") or t.has("depth_db"):
            raise t.error("give either zeta_z and zeta_p, or depth_db and q")
        notch = Notch.from_damping(
            f,
            zeta_z=t.number("zeta_z", nonnegative=True),
            zeta_p=t.number("zeta_p", positive=True),
            label=label,
        )
    else:
        notch = Notch.from_q(
            f,
            depth_db=t.number("depth_db", positive=True),
            q=t.number("q", positive=True),
            label=label,
        )
    axes: tuple[int, ...] = (0, 1, 2)
    if t.has("axes"):
        v = t.data["axes"]
        if not isinstance(v, list) or not v or any(a not in ("x", "y", "z") for a in v):
            raise t.error(f"{t.name('axes')} must be a list of 'x', 'y', 'z', got {show(v)}")
        axes = tuple("xyz".index(a) for a in v)
    return NotchSpec(notch=notch, axes=axes)


def _scenarios(t: DesignTable, base_dir: Path) -> tuple[Path, ...]:
    if not t.has("scenarios"):
        return ()
    v = t.data["scenarios"]
    if not isinstance(v, list) or any(not isinstance(s, str) for s in v):
        raise t.error(f"{t.name('scenarios')} must be a list of file names, got {show(v)}")
    return tuple((Path(base_dir) / s).resolve() for s in v)


#: Quantities a ``[check.tolerances]`` entry may name (those with a default tolerance).
TOLERANCE_NAMES = tuple(DEFAULT_TOLERANCES)


def _check(t: DesignTable, base_dir: Path) -> CheckSpec:
    """``[check]``: ``baseline`` (path, relative to the design file) and ``tolerances``
    (quantity = abs number, or ``{ abs = .., rel = .. }``)."""
    baseline = (Path(base_dir) / t.string("baseline")).resolve() if t.has("baseline") else None
    tols: dict[str, tuple[float, float]] = {}
    if t.has("tolerances"):
        tt = t.table("tolerances")
        tt.check_keys(TOLERANCE_NAMES)
        for q in tt.data:
            v = tt.data[q]
            if isinstance(v, dict):
                sub = tt.table(q)
                sub.check_keys(("abs", "rel"))
                tols[q] = (
                    sub.number("abs", default=0.0, nonnegative=True),
                    sub.number("rel", default=0.0, nonnegative=True),
                )
            else:
                tols[q] = (tt.number(q, nonnegative=True), 0.0)
    return CheckSpec(baseline=baseline, tolerances=tols)
