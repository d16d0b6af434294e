"""Nastran SOL 103 import: readers for f06, punch, OP2 and bulk data, and the mapping to acs.

Public API (see docs/nastran.md):

* :func:`import_nastran` with :class:`ImportOptions` / :class:`UnitSystem` ->
  :class:`NastranImport` (``.modes`` :class:`~acs.model.spec.NodalModes` or ``.interface``
  :class:`~acs.model.spec.InterfaceModes`, and ``.summary``); :func:`import_from_table` for a
  model-file table;
* readers returning the solver's numbers in file units: :func:`read_f06`, :func:`parse_f06`,
  :func:`read_punch`, :func:`read_op2`, :func:`read_bulk`;
* :func:`write_interface_json` / :func:`read_interface_json` for MEFFMASS-only imports (the
  model file's ``interface_file`` layout).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

#: Public name -> the submodule defining it. The submodules are imported on first use
#: (PEP 562), so ``acs --help`` does not pay for the readers.
_WHERE = {
    "BulkModel": "bulk",
    "ConcentratedMass": "bulk",
    "bulk_from_lines": "bulk",
    "read_bulk": "bulk",
    "nastran_real": "bulk_cards",
    "parse_f06": "f06",
    "read_f06": "f06",
    "NastranImport": "importer",
    "import_from_table": "importer",
    "import_nastran": "importer",
    "read_results": "importer",
    "read_interface_json": "interface_file",
    "write_interface_json": "interface_file",
    "parse_op2": "op2",
    "read_op2": "op2",
    "ImportOptions": "options",
    "UnitSystem": "options",
    "parse_punch": "punch",
    "read_punch": "punch",
    "DIRECTIONS": "results",
    "EffectiveMassTables": "results",
    "EigenvalueTable": "results",
    "Eigenvectors": "results",
    "MassProperties": "results",
    "ResultKey": "results",
    "SolverResults": "results",
    "ImportSummary": "summary",
}


def __getattr__(name: str) -> Any:
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_WHERE))


if TYPE_CHECKING:
    from acs.io.nastran.bulk import BulkModel, ConcentratedMass, bulk_from_lines, read_bulk
    from acs.io.nastran.bulk_cards import nastran_real
    from acs.io.nastran.f06 import parse_f06, read_f06
    from acs.io.nastran.importer import (
        NastranImport,
        import_from_table,
        import_nastran,
        read_results,
    )
    from acs.io.nastran.interface_file import read_interface_json, write_interface_json
    from acs.io.nastran.op2 import parse_op2, read_op2
    from acs.io.nastran.options import ImportOptions, UnitSystem
    from acs.io.nastran.punch import parse_punch, read_punch
    from acs.io.nastran.results import (
        DIRECTIONS,
        EffectiveMassTables,
        EigenvalueTable,
        Eigenvectors,
        MassProperties,
        ResultKey,
        SolverResults,
    )
    from acs.io.nastran.summary import ImportSummary

__all__ = [
    "DIRECTIONS",
    "BulkModel",
    "ConcentratedMass",
    "EffectiveMassTables",
    "EigenvalueTable",
    "Eigenvectors",
    "ImportOptions",
    "ImportSummary",
    "MassProperties",
    "NastranImport",
    "ResultKey",
    "SolverResults",
    "UnitSystem",
    "bulk_from_lines",
    "import_from_table",
    "import_nastran",
    "nastran_real",
    "parse_f06",
    "parse_op2",
    "parse_punch",
    "read_bulk",
    "read_f06",
    "read_interface_json",
    "read_op2",
    "read_punch",
    "read_results",
    "write_interface_json",
]
