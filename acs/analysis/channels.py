"""Channel selection on a named ``control.StateSpace``: the subsystem between named
inputs and outputs, and the index lookup every frequency-response evaluator shares (unknown
names are an :class:`~acs.errors.AcsInputError` listing the available ones)."""

from __future__ import annotations

import control as ct
import numpy as np

from acs.errors import AcsInputError

__all__ = ["select_channels"]


def select_channels(
    sys: ct.StateSpace, inputs: tuple[str, ...] | None, outputs: tuple[str, ...] | None
) -> ct.StateSpace:
    """The subsystem from the named ``inputs`` to the named ``outputs`` (names kept).

    Raises
    ------
    AcsInputError
        A name is not a signal of ``sys`` (the message lists the available ones).
    """
    iu = _indices(sys.input_labels, inputs, "input", sys.name)
    iy = _indices(sys.output_labels, outputs, "output", sys.name)
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    return ct.ss(
        A,
        B[:, iu],
        C[iy, :],
        D[np.ix_(iy, iu)],
        sys.dt,
        states=list(sys.state_labels) if sys.nstates else None,
        inputs=[sys.input_labels[i] for i in iu],
        outputs=[sys.output_labels[i] for i in iy],
        name=sys.name,
    )


def _indices(
    labels: list[str], names: tuple[str, ...] | None, kind: str, sysname: str
) -> list[int]:
    if names is None:
        return list(range(len(labels)))
    idx = []
    for n in names:
        if n not in labels:
            raise AcsInputError(f"system {sysname!r} has no {kind} {n!r}; {kind}s: {labels}")
        idx.append(labels.index(n))
    return idx
