"""Up-front bounds on the work and memory of a time simulation.

A run is refused before anything is built when it would take more integrator steps or
output rows than :data:`MAX_STEPS` / :data:`MAX_ROWS` (a 1e-300 s step would otherwise run
forever). The limits are far above any sensible attitude run (a 24 h run at 10 ms output is
8.6e6 steps) and keep a simulation within minutes and its results within ~1 GB.
"""

from __future__ import annotations

import math

from acs.errors import AcsInputError

#: Largest number of integrator steps of one run.
MAX_STEPS = 5.0e7
#: Largest number of output rows (time samples) of one run.
MAX_ROWS = 5.0e6


def check_budget(
    *,
    duration: float,
    step: float,
    step_field: str,
    output_step: float | None = None,
    output_field: str = "output_step_s",
    where: str | None = None,
) -> None:
    """Raise :class:`AcsInputError` naming the field when a run would exceed the limits.

    ``step`` is the integrator step (s) named ``step_field`` in messages; ``output_step``
    (if given) the output grid. Arithmetic is in floats, so absurd values (1e-300) are
    reported, not overflowed.
    """
    if not all(math.isfinite(v) and v > 0.0 for v in (duration, step)):
        return  # the callers' own checks name non-positive or non-finite values
    steps = duration / step
    if output_step is not None and math.isfinite(output_step) and output_step > 0.0:
        rows = duration / output_step + 1.0
        if rows > MAX_ROWS:
            raise AcsInputError(
                f"{output_field} = {output_step:g} s gives {rows:.3g} output rows over "
                f"duration_s = {duration:g} s (limit {MAX_ROWS:.3g}): use a value "
                f">= {duration / MAX_ROWS:.3g} s",
                where=where,
            )
        steps = (duration / output_step) * math.ceil(min(output_step / step, 1e300) - 1e-9)
    if steps > MAX_STEPS:
        raise AcsInputError(
            f"{step_field} = {step:g} s would take {steps:.3g} integrator steps over "
            f"duration_s = {duration:g} s (limit {MAX_STEPS:.3g}): use a step >= "
            f"{duration / MAX_STEPS:.3g} s",
            where=where,
        )
