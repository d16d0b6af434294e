"""Evaluate a casadi function at every sample of a run, compiled once per function object.

The compiled map is kept in :mod:`acs.memo` (``verify.rowwise_blocks``, owned by the function
object) in front of the disk tier of :mod:`acs.sim.compile`.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from acs.memo import Memo
from acs.model.attitude import FloatArray

__all__ = ["BLOCK", "rowwise"]

#: rows per call of :func:`rowwise`
BLOCK = 500
#: ``f.map(BLOCK)`` compiled, per casadi function object (:mod:`acs.memo`)
_BLOCKS: Memo[ca.Function] = Memo("verify.rowwise_blocks", maxsize=16)


def rowwise(f: ca.Function, *args: FloatArray) -> FloatArray:
    """``f`` (first output, a column) at every row of ``args`` (each ``(n, size)``).

    ``f`` mapped over :data:`BLOCK` rows is compiled to C once (:mod:`acs.sim.compile`, cached
    on disk; in casadi's virtual machine without a compiler) and called per block, the last
    block padded: evaluating the plant's momentum at every sample costs milliseconds."""

    def make() -> ca.Function:
        from acs.sim.compile import compile_function

        return compile_function(f.map(BLOCK), opt="-O2")[0]

    fm = _BLOCKS.get(BLOCK, make, owner=f)
    n = args[0].shape[0]
    n_pad = -(-n // BLOCK) * BLOCK
    ins = []
    for a in args:
        a_pad = np.zeros((n_pad, a.shape[1]))
        a_pad[:n] = a
        if n_pad > n and n:
            a_pad[n:] = a[-1]
        ins.append(a_pad)
    out = np.zeros((n_pad, f.size1_out(0)))
    buf, ev = fm.buffer()
    for j in range(0, n_pad, BLOCK):
        for i, a in enumerate(ins):
            buf.set_arg(i, memoryview(a[j : j + BLOCK]))
        buf.set_res(0, memoryview(out[j : j + BLOCK]))
        ev()
    return out[:n]
