"""Solver results as read from Nastran files, in the file's own units (no conversion).

These are plain containers filled by the f06, punch and OP2 readers; :mod:`.mapping` turns
them into acs appendage data. Arrays are read-only. Component order is always
``T1 T2 T3 R1 R2 R3``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

#: Component names, in the order of the last axis of every 6-wide array here.
DIRECTIONS = ("T1", "T2", "T3", "R1", "R2", "R3")


class ResultKey(NamedTuple):
    """Where a table belongs: superelement (0 = residual) and subcase (1 if not printed)."""

    superelement: int
    subcase: int


def _frozen(arr: object, dtype: type) -> NDArray:
    out: NDArray = np.array(arr, dtype=dtype)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, kw_only=True)
class EigenvalueTable:
    """A real eigenvalue table (f06 ``R E A L   E I G E N V A L U E S``, OP2 LAMA, punch).

    Attributes
    ----------
    mode, extraction_order : (n,) int
    eigenvalue : (n,) (rad/s)^2 — ``lambda = omega^2``; negative for rigid-body modes.
    radians : (n,) rad/s — ``sqrt(|lambda|)`` as printed.
    cycles : (n,) Hz — as printed.
    generalised_mass : (n,) or None — ``phi^T M phi`` (None if the file does not give it).
    generalised_stiffness : (n,) or None
    source : ``file:line`` of the table title.
    row_sources : ``file:line`` of each row.
    """

    mode: IntArray
    extraction_order: IntArray
    eigenvalue: FloatArray
    radians: FloatArray
    cycles: FloatArray
    generalised_mass: FloatArray | None
    generalised_stiffness: FloatArray | None
    source: str
    row_sources: tuple[str, ...]

    def __post_init__(self) -> None:
        for name in ("mode", "extraction_order"):
            object.__setattr__(self, name, _frozen(getattr(self, name), np.int64))
        for name in (
            "eigenvalue",
            "radians",
            "cycles",
            "generalised_mass",
            "generalised_stiffness",
        ):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, _frozen(value, np.float64))

    @property
    def n_modes(self) -> int:
        return int(self.mode.size)


@dataclass(frozen=True, kw_only=True)
class Eigenvectors:
    """Real eigenvectors of one (superelement, subcase), all modes on one point list.

    Attributes
    ----------
    mode : (n,) int — mode numbers, in the order printed.
    eigenvalue : (n,) (rad/s)^2 — from each block header (NaN if not given).
    point_id : (p,) int
    point_type : (p,) str — ``G`` grid, ``S`` scalar point, ``E`` extra point, ...
    values : (n, p, 6) — components T1..R3 in the output system of each point (for a scalar
        point only column 0 is used). Packed f06 SPOINT lines are unpacked: one point each.
    source : ``file:line`` of the first block title.
    mode_sources : ``file:line`` of each mode's first block title.
    """

    mode: IntArray
    eigenvalue: FloatArray
    point_id: IntArray
    point_type: NDArray[np.str_]
    values: FloatArray
    source: str
    mode_sources: tuple[str, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "mode", _frozen(self.mode, np.int64))
        object.__setattr__(self, "eigenvalue", _frozen(self.eigenvalue, np.float64))
        object.__setattr__(self, "point_id", _frozen(self.point_id, np.int64))
        object.__setattr__(self, "point_type", _frozen(self.point_type, np.str_))
        object.__setattr__(self, "values", _frozen(self.values, np.float64))

    @property
    def n_modes(self) -> int:
        return int(self.mode.size)

    def grids(self) -> tuple[IntArray, FloatArray]:
        """Grid ids ``(g,)`` and their values ``(n, g, 6)`` (scalar/extra points dropped)."""
        keep = self.point_type == "G"
        return self.point_id[keep], self.values[:, keep, :]


@dataclass(frozen=True, kw_only=True)
class MassProperties:
    """Grid point weight generator (``PARAM GRDPNT``) or WEIGHTCHECK output.

    Attributes
    ----------
    kind : ``"GPWG"`` or ``"WEIGHTCHECK"``
    dof_set : degrees-of-freedom set of a weight check (``G``, ``J``, ``A``), else None.
    reference_point : grid id of the reference point (0 = basic origin).
    MO : (6, 6) rigid-body mass matrix about the reference point, basic axes.
    S : (3, 3) transformation to the mass axes.
    mass : (3,) mass seen by each direction X, Y, Z of S.
    cg : (3, 3) centre-of-mass coordinates printed per direction row (X-C.G., Y-C.G., Z-C.G.).
    IS : (3, 3) inertia about the centre of mass, S axes.
    IQ : (3,) principal inertias.
    Q : (3, 3) principal axes.
    source : ``file:line`` of the title.

    An NX weight check of a reduced set (N, F, A) prints only MO: S, mass, cg, IS, IQ and
    Q are then NaN (guide §5).
    """

    kind: str
    dof_set: str | None
    reference_point: int
    MO: FloatArray
    S: FloatArray
    mass: FloatArray
    cg: FloatArray
    IS: FloatArray
    IQ: FloatArray
    Q: FloatArray
    source: str

    def __post_init__(self) -> None:
        for name in ("MO", "S", "mass", "cg", "IS", "IQ", "Q"):
            object.__setattr__(self, name, _frozen(getattr(self, name), np.float64))

    @property
    def total_mass(self) -> float:
        return float(self.mass[0])

    @property
    def centre_of_mass(self) -> FloatArray:
        """(3,) from the reference point: x from the Y row, y and z from the X row."""
        return np.array([self.cg[1, 0], self.cg[0, 1], self.cg[0, 2]])


@dataclass(frozen=True, kw_only=True)
class EffectiveMassTables:
    """MEFFMASS output of one (superelement, subcase); NaN where a direction is not given.

    Attributes
    ----------
    reference : the printed reference-point line (e.g. ``ORIGIN OF BASIC COORDINATE SYSTEM``)
        or None.
    total_fraction : (6,) or None — total effective-mass fraction per direction.
    effective_mass_matrix : (6, 6) or None — sum of the modal effective masses.
    rigid_body_mass : (6, 6) or None — A-set rigid-body mass about the reference point.
    mode, frequency_hz : (n,) or None — modes of the per-mode tables.
    participation : (n, 6) or None — participation factors ``Gamma = phi^T M D / m_gen``.
    effective_mass, effective_weight : (n, 6) or None — ``Gamma^2 m_gen`` (and / WTMASS).
    effective_mass_total : (6,) or None — the printed TOTAL row.
    fraction, fraction_sum : (n, 6) or None — effective mass / rigid-body mass, cumulative.
    source : ``file:line`` of the first MEFFMASS title.
    """

    reference: str | None = None
    total_fraction: FloatArray | None = None
    effective_mass_matrix: FloatArray | None = None
    rigid_body_mass: FloatArray | None = None
    mode: IntArray | None = None
    frequency_hz: FloatArray | None = None
    participation: FloatArray | None = None
    effective_mass: FloatArray | None = None
    effective_mass_total: FloatArray | None = None
    effective_weight: FloatArray | None = None
    fraction: FloatArray | None = None
    fraction_sum: FloatArray | None = None
    source: str = ""

    def __post_init__(self) -> None:
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            if isinstance(value, np.ndarray | list):
                dtype = np.int64 if name == "mode" else np.float64
                object.__setattr__(self, name, _frozen(value, dtype))


@dataclass(frozen=True, kw_only=True)
class SolverResults:
    """Everything one results file (f06, punch or OP2) provided.

    Attributes
    ----------
    source : the file path.
    solver : the solver named in the file (``"MSC Nastran"``, ``"Simcenter Nastran"``, ...) or
        ``""`` if not recognised.
    eigenvalues, eigenvectors, effective_mass : per :class:`ResultKey`.
    mass_properties : (key, table) pairs in file order.
    bulk_echo : the sorted bulk data echo of the residual (f06 only): (card text, line).
    finished : the f06 reached ``END OF JOB`` (True for other formats).
    fatal : lines of fatal messages printed by the solver.
    n_lines : number of text lines (0 for binary files).
    """

    source: str
    solver: str = ""
    eigenvalues: Mapping[ResultKey, EigenvalueTable]
    eigenvectors: Mapping[ResultKey, Eigenvectors]
    effective_mass: Mapping[ResultKey, EffectiveMassTables]
    mass_properties: tuple[tuple[ResultKey, MassProperties], ...] = ()
    bulk_echo: tuple[tuple[str, int], ...] = ()
    finished: bool = True
    fatal: tuple[str, ...] = ()
    n_lines: int = 0
