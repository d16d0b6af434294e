"""The state-space output of ``acs linearise``: an ``.npz`` and a ``.mat`` with the same arrays.

Both files are written atomically and together (:class:`acs.io.atomic.ResultSet`): they
appear whole, side by side, or not at all.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from acs.io.atomic import ResultSet

__all__ = ["write_linear_model"]


def write_linear_model(npz: Path, mat: Path, arrays: dict[str, np.ndarray]) -> tuple[Path, Path]:
    """Write ``arrays`` to ``npz`` (numpy) and ``mat`` (MATLAB: ``load('file.mat')``).

    Parameters
    ----------
    npz, mat
        The final file names (checked by the caller before the computation).
    arrays
        Name -> array; string arrays become MATLAB cell arrays in the ``.mat``.

    Returns
    -------
    tuple of Path
        ``(npz, mat)``.
    """
    import scipy.io  # heavy: only when writing

    with ResultSet() as rs:  # the .npz and the .mat appear together or not at all
        np.savez(rs.path(npz), **arrays)
        scipy.io.savemat(
            rs.path(mat),
            {k: (v.astype(object) if v.dtype.kind == "U" else v) for k, v in arrays.items()},
        )
    return Path(npz), Path(mat)
