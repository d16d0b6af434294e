"""Choices of the model layer that the command line needs before any heavy import.

The enums live here, free of casadi/control/scipy, so that building the ``acs`` argument
parser (``acs --help``) does not import the numerical stack. :mod:`acs.model.linearise`
and :mod:`acs.model.nonlinear` re-export them under their usual names.
"""

from __future__ import annotations

import enum


class Reference(enum.Enum):
    """Operating point of the linearisation: inertial hold or LVLH (nadir) pointing."""

    INERTIAL = "inertial"
    LVLH = "lvlh"


class Method(enum.Enum):
    """How the linear model is obtained."""

    AD = "ad"  #: Jacobian of the nonlinear model (casadi automatic differentiation)
    ANALYTIC = "analytic"  #: docs/dynamics.md §5 in numpy


class Formulation(enum.Enum):
    """Which reference point the reduced equations use (docs/dynamics.md §4)."""

    EXACT = "exact"  #: translation eliminated exactly about the system centre of mass
    SMALL_MASS = "small_mass"  #: appendage masses small: everything about the bus CoM
