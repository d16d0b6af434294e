"""Error hierarchy of acs.

Every error a user can provoke with bad input is an :class:`AcsInputError`; the CLI turns it
into a one-line message and exit code 2. Messages name the file, the field and the offending
value, e.g. ``models/sat.toml: appendage 'panel': mass must be > 0, got -1.0``.

A computation that fails on input that passed every check (a Riccati solve without a
stabilising solution, an eigen-solver that does not converge, a non-finite result) is an
:class:`AcsNumericalError`: not bad input, so the CLI names the cause and exits with code 1.
"""

from __future__ import annotations


class AcsError(Exception):
    """Base class of all acs errors."""


class AcsInputError(AcsError, ValueError):
    """Bad user input (model file, data file, command-line value).

    Parameters
    ----------
    message
        What is wrong, naming the field and echoing the value.
    where
        Optional location prefix (file, section), prepended as ``where: message``.
    """

    def __init__(self, message: str, *, where: str | None = None) -> None:
        self.detail = message
        self.where = where
        super().__init__(f"{where}: {message}" if where else message)

    def located(self, where: str) -> AcsInputError:
        """Return a copy of this error with ``where`` prepended to its location."""
        new_where = f"{where}: {self.where}" if self.where else where
        return type(self)(self.detail, where=new_where)


class ModelError(AcsInputError):
    """Inconsistent or invalid spacecraft model data."""


class DataFileError(AcsInputError):
    """A data file (NPZ, CSV, Nastran output) is missing, unreadable or malformed."""


class AcsNumericalError(AcsError, ArithmeticError):
    """A numerical computation failed on checked input (exit code 1, not 2).

    Parameters
    ----------
    message
        What failed and why (the solver, the quantity, the non-finite entry).
    where
        Optional location prefix (file, model, operation), prepended as ``where: message``.
    """

    def __init__(self, message: str, *, where: str | None = None) -> None:
        self.detail = message
        self.where = where
        super().__init__(f"{where}: {message}" if where else message)
