"""Import an appendage from Nastran files: pick the results, build acs data, summarise.

>>> imp = import_nastran(["beam_modes.f06", "beam_modes.dat"],
...                      ImportOptions(units=UnitSystem.IN_LBF_S))      # doctest: +SKIP
>>> imp.modes          # NodalModes (SI), or imp.interface from MEFFMASS alone

Files are recognised by suffix: ``.f06``; ``.pch``/``.punch``; ``.op2``; bulk data
``.bdf``/``.dat``/``.nas``/``.blk``/``.bulk``/``.inc`` (one deck; it may INCLUDE others).
Without a deck, grids and CONM2 masses come from the f06 sorted bulk data echo.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TypeVar

import numpy as np

from acs.errors import AcsInputError, DataFileError
from acs.io.nastran.bulk import BulkModel, bulk_from_lines, read_bulk
from acs.io.nastran.bulk_cards import nastran_real
from acs.io.nastran.f06 import read_f06
from acs.io.nastran.mapping import interface_modes, nodal_modes
from acs.io.nastran.op2 import read_op2
from acs.io.nastran.options import ImportOptions, UnitSystem
from acs.io.nastran.punch import read_punch
from acs.io.nastran.results import (
    EffectiveMassTables,
    EigenvalueTable,
    Eigenvectors,
    MassProperties,
    ResultKey,
    SolverResults,
)
from acs.io.nastran.summary import ImportSummary, interface_fractions, nodal_fractions
from acs.model.spec import InterfaceModes, NodalModes

T = TypeVar("T")
_RESULT_SUFFIXES = {".f06": "f06", ".pch": "pch", ".punch": "pch", ".op2": "op2"}
_DECK_SUFFIXES = {".bdf", ".dat", ".nas", ".blk", ".bulk", ".inc"}
#: Agreement asked of the same eigenvectors read from two files (7 printed digits).
_CROSS_FILE_ATOL = 1e-5


@dataclass(frozen=True, kw_only=True)
class NastranImport:
    """Result of :func:`import_nastran`: one of ``modes`` / ``interface``, and the summary."""

    modes: NodalModes | None
    interface: InterfaceModes | None
    summary: ImportSummary


def import_from_table(table: Mapping[str, object], *, base: Path, where: str) -> NastranImport:
    """Import from a model-file table: ``files`` (relative to ``base``) + :class:`ImportOptions`.

    ``where`` (e.g. ``"models/sat.toml: appendage 'boom': modal_data.nastran"``) prefixes
    every error that is about the table itself.
    """
    options = dict(table)
    files = options.pop("files", None)
    if (
        not isinstance(files, list | tuple)
        or not files
        or not all(isinstance(f, str) and f for f in files)
    ):
        raise AcsInputError(f"files must be a non-empty list of paths, got {files!r}", where=where)
    paths = [Path(f) if Path(f).is_absolute() else Path(base) / f for f in files]
    return import_nastran(paths, ImportOptions.from_mapping(options, where=where))


def read_results(path: Path | str) -> SolverResults:
    """Read one f06, punch or OP2 file by its suffix."""
    kind = _RESULT_SUFFIXES.get(Path(path).suffix.lower())
    if kind is None:
        raise DataFileError(
            f"unknown file type {Path(path).suffix!r}: expected one of "
            f"{sorted(_RESULT_SUFFIXES) + sorted(_DECK_SUFFIXES)}",
            where=str(path),
        )
    return {"f06": read_f06, "pch": read_punch, "op2": read_op2}[kind](path)


def import_nastran(
    paths: Sequence[Path | str], options: ImportOptions | None = None
) -> NastranImport:
    """Read the files and build the appendage data (see the module docstring)."""
    options = options or ImportOptions()
    results, deck = _read_files(paths)
    key = _choose_key(results, options)
    f06s = [r for r in results if r.source.lower().endswith(".f06")]
    for r in f06s:
        if key not in r.eigenvalues and (key in r.eigenvectors or not r.eigenvalues):
            raise _no_table(r)
    table = _first(r.eigenvalues.get(key) for r in _by_preference(results))
    vectors = _vectors(results, key)
    bulk = deck if deck is not None else _echo_bulk(f06s)
    units = _units(options, bulk, paths)
    wtmass = _wtmass(options, bulk)
    meff = _first(r.effective_mass.get(key) for r in _by_preference(results))
    job = _Job(
        results=results, key=key, table=table, bulk=bulk, units=units, wtmass=wtmass,
        options=options, files=tuple(str(p) for p in paths),
        solver=_first(r.solver or None for r in results) or "",
        n_in_file=table.n_modes if table is not None else (vectors.n_modes if vectors else 0),
    )  # fmt: skip
    if vectors is not None and bulk is None and meff is not None:
        vectors = None  # no grid positions: the interface model from MEFFMASS instead
    if vectors is not None:
        return _nodal_import(job, vectors, meff)
    return _interface_import(job, meff)


@dataclass(frozen=True, kw_only=True)
class _Job:
    """What both import routes share: the files read and the unit choices."""

    results: list[SolverResults]
    key: ResultKey
    table: EigenvalueTable | None  # if any file printed one
    bulk: BulkModel | None
    units: UnitSystem
    wtmass: float
    options: ImportOptions
    files: tuple[str, ...]
    solver: str
    n_in_file: int


def _read_files(paths: Sequence[Path | str]) -> tuple[list[SolverResults], BulkModel | None]:
    """The solver results files and the (at most one) bulk data deck among ``paths``."""
    if not paths:
        raise AcsInputError("no Nastran files given")
    results: list[SolverResults] = []
    decks: list[BulkModel] = []
    for path in paths:
        if Path(path).suffix.lower() in _DECK_SUFFIXES:
            decks.append(read_bulk(path))
        else:
            results.append(read_results(path))
    if len(decks) > 1:
        raise AcsInputError(
            f"give one bulk data deck (INCLUDE the others), got {[d.source for d in decks]}"
        )
    if not results:
        raise AcsInputError("no results file (.f06, .pch or .op2) among the files given")
    return results, (decks[0] if decks else None)


def _nodal_import(
    job: _Job, vectors: Eigenvectors, meff: EffectiveMassTables | None
) -> NastranImport:
    """Nodal appendage data from the eigenvectors and the deck's grids and masses."""
    if job.bulk is None:
        raise DataFileError(
            "the node positions need the bulk data: give the .bdf/.dat deck, or an f06 "
            "run with ECHO = SORT",
            where=vectors.source,
        )
    nod = nodal_modes(
        table=job.table, vectors=vectors, bulk=job.bulk, units=job.units, wtmass=job.wtmass,
        options=job.options, gpwg=_mass_table(job.results, job.key),
    )  # fmt: skip
    exclude = nod.modes.node_ids == nod.interface_grid
    total, com, frac = nodal_fractions(nod.modes, exclude)
    summary = ImportSummary(
        files=job.files, kind="nodal", solver=job.solver, superelement=job.key.superelement,
        subcase=job.key.subcase, units=job.units.value, wtmass=job.wtmass,
        interface_grid=nod.interface_grid, interface_position_m=nod.interface_position_m,
        n_nodes=int(nod.modes.node_ids.size), nastran_modes=nod.nastran_modes,
        n_modes_in_file=job.n_in_file, frequencies_hz=nod.modes.Omega / (2 * np.pi),
        total_mass_kg=total, centre_of_mass_m=com, effective_mass_fraction=frac,
        solver_total_fraction=None if meff is None else meff.total_fraction,
        warnings=_file_warnings(job.results) + nod.warnings,
    )  # fmt: skip
    return NastranImport(modes=nod.modes, interface=None, summary=summary)


def _interface_import(job: _Job, meff: EffectiveMassTables | None) -> NastranImport:
    """Interface appendage data from the MEFFMASS tables (no eigenvectors or no grids)."""
    if meff is None:
        first = job.results[0]
        cut = "" if first.finished else "; the file stops before END OF JOB (truncated?)"
        raise DataFileError(
            "no eigenvectors and no MEFFMASS tables: request DISPLACEMENT(PRINT) or "
            f"MEFFMASS(PRINT,ALL) (docs/nastran.md){cut}",
            where=f"{first.source}:{first.n_lines}" if first.n_lines else first.source,
        )
    point, grid, point_note = _interface_point(job.options, job.bulk, meff)
    modes, kept, warnings = interface_modes(
        meff=meff, table=job.table, units=job.units, options=job.options,
        interface_point=point, reference_point=_reference_point(meff, job.bulk),
    )  # fmt: skip
    total, com, frac = interface_fractions(modes)
    summary = ImportSummary(
        files=job.files, kind="interface", solver=job.solver, superelement=job.key.superelement,
        subcase=job.key.subcase, units=job.units.value, wtmass=job.wtmass, interface_grid=grid,
        interface_position_m=point * job.units.length_m, n_nodes=0, nastran_modes=kept,
        n_modes_in_file=job.n_in_file, frequencies_hz=modes.Omega / (2 * np.pi),
        total_mass_kg=total, centre_of_mass_m=com, effective_mass_fraction=frac,
        solver_total_fraction=meff.total_fraction,
        warnings=_file_warnings(job.results) + point_note + tuple(warnings),
    )  # fmt: skip
    return NastranImport(modes=None, interface=modes, summary=summary)


def _by_preference(results: list[SolverResults]) -> list[SolverResults]:
    """f06 first (it prints generalised masses to 7 digits), then OP2, then punch."""
    rank = {"f06": 0, "op2": 1, "pch": 2}
    return sorted(
        results, key=lambda r: rank.get(_RESULT_SUFFIXES.get(Path(r.source).suffix.lower(), ""), 3)
    )


def _first(items: Iterable[T | None]) -> T | None:
    return next((x for x in items if x is not None), None)


def _no_table(r: SolverResults) -> DataFileError:
    end = "" if r.finished else " and the file stops before END OF JOB (truncated?)"
    fatal = f"; the solver printed: {r.fatal[0]}" if r.fatal else ""
    return DataFileError(
        f"no real eigenvalue table (R E A L   E I G E N V A L U E S){end}{fatal}",
        where=f"{r.source}:{max(r.n_lines, 1)}",
    )


def _choose_key(results: list[SolverResults], options: ImportOptions) -> ResultKey:
    keys: set[ResultKey] = set()
    for r in results:
        keys.update(k for k in (*r.eigenvalues, *r.eigenvectors, *r.effective_mass))
    keys = {k for k in keys if k.superelement == options.superelement}
    if options.subcase is not None:
        key = ResultKey(options.superelement, options.subcase)
        if key not in keys:
            raise AcsInputError(
                f"no results for superelement {key.superelement} subcase {key.subcase}; the "
                f"files have {sorted(tuple(k) for k in keys)}"
            )
        return key
    if len(keys) == 1:
        return next(iter(keys))
    if not keys:
        f06 = next((r for r in results if r.source.lower().endswith(".f06")), None)
        if f06 is not None:
            raise _no_table(f06)
        raise DataFileError(
            f"no real eigenvalues or eigenvectors for superelement {options.superelement}",
            where=results[0].source,
        )
    raise AcsInputError(
        f"several subcases have modes: {sorted(k.subcase for k in keys)}; choose one "
        "(--subcase / subcase)",
        where=", ".join(r.source for r in results),
    )


def _vectors(results: list[SolverResults], key: ResultKey) -> Eigenvectors | None:
    found = [(r, r.eigenvectors[key]) for r in _by_preference(results) if key in r.eigenvectors]
    if not found:
        return None
    ref = found[0][1]
    for _, other in found[1:]:
        if not np.array_equal(np.sort(other.mode), np.sort(ref.mode)):
            raise DataFileError(
                f"mismatched mode counts: {ref.source} has eigenvectors for {ref.n_modes} "
                f"modes, {other.source} for {other.n_modes}",
                where=other.source,
            )
    return ref


def _echo_bulk(f06s: list[SolverResults]) -> BulkModel | None:
    for r in f06s:
        if r.bulk_echo:
            model = bulk_from_lines(((t, r.source, n) for t, n in r.bulk_echo), source=r.source)
            if model.grid_ids.size:
                return model
    return None


def _units(
    options: ImportOptions, bulk: BulkModel | None, paths: Sequence[Path | str]
) -> UnitSystem:
    param = bulk.param("UNITSYS") if bulk is not None else None
    if param is not None:
        found = UnitSystem.from_unitsys(param[0])
        if options.units is None:
            if found is None:
                raise DataFileError(
                    f"PARAM UNITSYS {param[0]!r} has no acs equivalent: state the units "
                    f"(one of {[u.value for u in UnitSystem]})",
                    where=param[1],
                )
            return found
    if options.units is None:
        names = ", ".join(str(p) for p in paths)
        raise AcsInputError(
            f"{names}: state the unit system of these Nastran files (units / --units: one of "
            f"{[u.value for u in UnitSystem]}); they carry no PARAM UNITSYS"
        )
    return options.units


def _wtmass(options: ImportOptions, bulk: BulkModel | None) -> float:
    if options.wtmass is not None:
        return options.wtmass
    param = bulk.param("WTMASS") if bulk is not None else None
    if param is None:
        return 1.0
    try:
        value = nastran_real(param[0])
    except ValueError:
        raise DataFileError(
            f"PARAM WTMASS must be a real number, got {param[0]!r}", where=param[1]
        ) from None
    if value <= 0.0:
        raise DataFileError(f"PARAM WTMASS must be > 0, got {value}", where=param[1])
    return value


def _mass_table(results: list[SolverResults], key: ResultKey) -> MassProperties | None:
    tables = [
        (k, t)
        for r in _by_preference(results)
        for k, t in r.mass_properties
        if k.superelement == key.superelement and (t.kind == "GPWG" or t.dof_set == "G")
    ]
    same = [t for k, t in tables if k == key]
    others = [t for _, t in tables]
    return same[0] if same else (others[0] if others else None)


def _interface_point(
    options: ImportOptions, bulk: BulkModel | None, meff: EffectiveMassTables
) -> tuple[np.ndarray, int | None, tuple[str, ...]]:
    """The interface point (file units, basic), its grid id, and a warning if it is a guess."""
    if options.interface_point is not None:
        return np.array(options.interface_point), options.interface_grid, ()
    if options.interface_grid is None:
        note = (
            f"{meff.source}: no interface point given and no bulk data: the basic origin is "
            "taken as the interface (clamp/hinge) point; give --interface-point X,Y,Z (or "
            "--interface-grid ID with the deck) if it is elsewhere"
        )
        return np.zeros(3), None, (note,)
    if bulk is None:
        raise DataFileError(
            f"interface grid {options.interface_grid} needs the grid positions: give the deck "
            "or the position with --interface-point X,Y,Z",
            where=meff.source,
        )
    index = bulk.index()
    if options.interface_grid not in index:
        raise DataFileError(
            f"interface grid {options.interface_grid} does not exist in the bulk data",
            where=bulk.source,
        )
    return bulk.positions[index[options.interface_grid]], options.interface_grid, ()


def _reference_point(meff: EffectiveMassTables, bulk: BulkModel | None) -> np.ndarray:
    text = (meff.reference or "ORIGIN OF BASIC").upper()
    if "ORIGIN" in text and "BASIC" in text:
        return np.zeros(3)
    m = re.search(r"(\d+)", text)
    if m is None or bulk is None or int(m.group(1)) not in bulk.index():
        raise DataFileError(
            f"cannot place the MEFFMASS reference point {text!r}", where=meff.source
        )
    return bulk.positions[bulk.index()[int(m.group(1))]]


def _file_warnings(results: list[SolverResults]) -> tuple[str, ...]:
    out = []
    for r in results:
        if not r.finished:
            out.append(f"{r.source}: no END OF JOB line (truncated file?)")
        out.extend(f"{r.source}: {line}" for line in r.fatal)
    return tuple(out)
