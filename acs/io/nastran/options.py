"""Import options: unit system, interface grid, mode selection, extra mass.

The same options serve the command line (``acs import-nastran``) and a model file
(``modal_data = { nastran = { files = [...], units = "mm-kg-s", ... } }``, read with
:meth:`ImportOptions.from_mapping`).
"""

from __future__ import annotations

import difflib
import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass, fields

from acs.errors import AcsInputError
from acs.model.spec import DEFAULT_ZETA

#: One pound-force in newton (exact, NIST SP 811) and one inch in metre (exact).
_LBF_N = 4.4482216152605
_INCH_M = 0.0254


class UnitSystem(enum.Enum):
    """Consistent unit system of a Nastran model (time always in seconds).

    ``mass_kg`` is the consistent mass unit (after ``PARAM WTMASS``) in kg:
    ``in-lbf-s`` has mass in lbf s^2/in = 175.126835... kg.
    """

    M_KG_S = "m-kg-s"
    MM_KG_S = "mm-kg-s"
    MM_T_S = "mm-t-s"
    IN_LBF_S = "in-lbf-s"

    @property
    def length_m(self) -> float:
        return {"m-kg-s": 1.0, "mm-kg-s": 1e-3, "mm-t-s": 1e-3, "in-lbf-s": _INCH_M}[self.value]

    @property
    def mass_kg(self) -> float:
        return {"m-kg-s": 1.0, "mm-kg-s": 1.0, "mm-t-s": 1e3, "in-lbf-s": _LBF_N / _INCH_M}[
            self.value
        ]

    @classmethod
    def parse(cls, text: object, *, where: str | None = None) -> UnitSystem:
        """The unit system named ``text``; an error listing the choices otherwise."""
        choices = [u.value for u in cls]
        if isinstance(text, UnitSystem):
            return text
        value = str(text).strip().lower()
        for unit in cls:
            if unit.value == value:
                return unit
        close = difflib.get_close_matches(value, choices, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise AcsInputError(f"unknown units {text!r}{hint}; choose one of {choices}", where=where)

    @classmethod
    def from_unitsys(cls, value: str) -> UnitSystem | None:
        """The system of an NX ``PARAM UNITSYS`` value, None if acs has no equivalent."""
        return {
            "N-M": cls.M_KG_S,
            "MN-MM": cls.MM_KG_S,
            "N-MM": cls.MM_T_S,
            "LBF-IN": cls.IN_LBF_S,
        }.get(value.strip().upper())


@dataclass(frozen=True, kw_only=True)
class ImportOptions:
    """How Nastran results become acs appendage data.

    Attributes
    ----------
    units : unit system of the files; None = from ``PARAM UNITSYS`` (else an error).
    wtmass : ``PARAM WTMASS`` override; None = from the deck or f06 echo (default 1.0).
    interface_grid : grid id of the clamp/hinge point; None = the one grid with zero
        eigenvectors that an element connects (else an error listing candidates).
    interface_point : (x, y, z) of the clamp/hinge point in the files' length unit, basic
        axes: for MEFFMASS-only imports without bulk data (with ``interface_grid``, the
        position of that grid). None and no grid: the basic origin, with a warning.
    n_modes : keep at most this many elastic modes (lowest first).
    max_freq_hz : keep only modes at or below this frequency.
    rigid_body_hz : modes below this frequency, or with a negative eigenvalue, are rigid-body
        modes and are dropped (with a warning).
    distributed_mass_kg : extra mass (kg) spread evenly over the structural grids, for mass
        the deck gives no element data for.
    zeta : modal damping ratio given to every mode.
    bar_rotary_inertia : lump the bending rotary inertia ``rho I L / 2`` of CBAR/CBEAM on
        their grids (Simcenter 2022.1 does, MSC 2005 and Simcenter 2019.2 do not); None =
        whichever reproduces the printed generalised masses better.
    subcase, superelement : which results to use (None subcase = the only one).
    """

    units: UnitSystem | None = None
    wtmass: float | None = None
    interface_grid: int | None = None
    interface_point: tuple[float, float, float] | None = None
    n_modes: int | None = None
    max_freq_hz: float | None = None
    rigid_body_hz: float = 0.01
    distributed_mass_kg: float = 0.0
    zeta: float = DEFAULT_ZETA
    bar_rotary_inertia: bool | None = None
    subcase: int | None = None
    superelement: int = 0

    def __post_init__(self) -> None:
        if self.units is not None and not isinstance(self.units, UnitSystem):
            object.__setattr__(self, "units", UnitSystem.parse(self.units))
        _check(self.wtmass is None or _positive(self.wtmass), "wtmass must be > 0", self.wtmass)
        _check(
            self.n_modes is None or (isinstance(self.n_modes, int) and self.n_modes >= 1),
            "n_modes must be an integer >= 1",
            self.n_modes,
        )
        _check(
            self.max_freq_hz is None or _positive(self.max_freq_hz),
            "max_freq_hz must be > 0",
            self.max_freq_hz,
        )
        _check(
            _finite(self.rigid_body_hz) and self.rigid_body_hz >= 0.0,
            "rigid_body_hz must be >= 0",
            self.rigid_body_hz,
        )
        _check(
            _finite(self.distributed_mass_kg) and self.distributed_mass_kg >= 0.0,
            "distributed_mass_kg must be >= 0",
            self.distributed_mass_kg,
        )
        _check(_finite(self.zeta) and 0.0 <= self.zeta < 1.0, "zeta must be in [0, 1)", self.zeta)
        _check(
            self.bar_rotary_inertia in (None, True, False),
            "bar_rotary_inertia must be true, false or absent",
            self.bar_rotary_inertia,
        )
        if self.interface_point is not None:
            pt = self.interface_point
            _check(
                isinstance(pt, list | tuple) and len(pt) == 3 and all(_finite(v) for v in pt)
                and all(abs(v) <= 1e100 for v in pt),
                "interface_point must be three finite numbers (x, y, z)",
                pt,
            )  # fmt: skip
            object.__setattr__(self, "interface_point", tuple(float(v) for v in pt))
        for name in ("interface_grid", "subcase", "superelement"):
            value = getattr(self, name)
            _check(
                value is None or (isinstance(value, int) and value >= 0),
                f"{name} must be an integer >= 0",
                value,
            )

    @classmethod
    def from_mapping(cls, table: Mapping[str, object], *, where: str) -> ImportOptions:
        """Options from a model-file table; unknown keys are errors (with a did-you-mean)."""
        known = {f.name for f in fields(cls)}
        for key in table:
            if key not in known:
                close = difflib.get_close_matches(str(key), sorted(known), n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                raise AcsInputError(
                    f"unknown key {key!r}{hint}; allowed {sorted(known)}", where=where
                )
        kwargs = dict(table)
        if "units" in kwargs:
            kwargs["units"] = UnitSystem.parse(kwargs["units"], where=f"{where}: units")
        try:
            return cls(**kwargs)  # type: ignore[arg-type]
        except AcsInputError as exc:
            raise exc.located(where) from None


def _finite(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _positive(value: object) -> bool:
    return _finite(value) and value > 0.0  # type: ignore[operator]


def _check(ok: bool, message: str, value: object) -> None:
    if not ok:
        raise AcsInputError(f"{message}, got {value!r}")
