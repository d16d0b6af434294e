"""A named state-space realisation without python-control.

``import control`` costs seconds of CPU (it imports ``scipy.signal`` and ``matplotlib.pyplot``
unconditionally), so commands that only need the matrices (``acs modes``, ``acs linearise``)
work on :class:`NamedStateSpace` and convert to ``control.StateSpace`` only when a
python-control system is asked for (:meth:`NamedStateSpace.to_control`, what
:attr:`acs.model.linearise.LinearModel.sys` returns).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    import control as ct

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, kw_only=True, eq=False)
class NamedStateSpace:
    """Continuous ``x' = A x + B u``, ``y = C x + D u`` with signal names (the attribute names
    of ``control.StateSpace``: ``A, B, C, D``, ``state_labels``, ``input_labels``,
    ``output_labels``, ``nstates``, ``ninputs``, ``noutputs``, ``name``)."""

    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray
    state_labels: tuple[str, ...]
    input_labels: tuple[str, ...]
    output_labels: tuple[str, ...]
    name: str

    def __post_init__(self) -> None:
        n, nu, ny = len(self.state_labels), len(self.input_labels), len(self.output_labels)
        for what, m, shape in (
            ("A", self.A, (n, n)),
            ("B", self.B, (n, nu)),
            ("C", self.C, (ny, n)),
            ("D", self.D, (ny, nu)),
        ):
            if np.shape(m) != shape:
                raise ValueError(f"{self.name}: {what} has shape {np.shape(m)}, expected {shape}")

    @property
    def nstates(self) -> int:
        return len(self.state_labels)

    @property
    def ninputs(self) -> int:
        return len(self.input_labels)

    @property
    def noutputs(self) -> int:
        return len(self.output_labels)

    def with_output(self, C: FloatArray, D: FloatArray) -> NamedStateSpace:
        """The same system with new output matrices (same names)."""
        return NamedStateSpace(
            A=self.A,
            B=self.B,
            C=np.asarray(C, dtype=float),
            D=np.asarray(D, dtype=float),
            state_labels=self.state_labels,
            input_labels=self.input_labels,
            output_labels=self.output_labels,
            name=self.name,
        )

    def to_control(self) -> ct.StateSpace:
        """The python-control ``StateSpace`` (imports python-control)."""
        import control as ct

        return ct.ss(
            self.A,
            self.B,
            self.C,
            self.D,
            states=list(self.state_labels),
            inputs=list(self.input_labels),
            outputs=list(self.output_labels),
            name=self.name,
        )


__all__ = ["NamedStateSpace"]
