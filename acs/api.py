"""The Python entry points: load a model or a design, design it, analyse and review it.

One object path, each step one line (``docs/tutorial.md`` walks it)::

    import acs
    d = acs.load_design("designs/seed_pd_notch.toml")   # the design file and its model
    d.controller                                         # designed on first use
    loop = d.loop()                                      # FeedbackLoop: plant, controller, delays
    a = acs.analyse(d)                                   # LoopAnalysis: margins, flexible modes
    acs.plot(a, "bode")                                  # a matplotlib Figure

The objects underneath are the same the command-line tools use, so every number equals the
one ``acs design``, ``acs report`` and ``acs check`` print.
"""

from __future__ import annotations

from collections.abc import Sequence
from os import PathLike
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from acs.analysis.analyse import AnalysisSettings, LoopAnalysis
    from acs.analysis.loop import FeedbackLoop
    from acs.design.controller_design import ControllerDesign
    from acs.design.spec import DesignSpec
    from acs.model.spec import Spacecraft
    from acs.review.review import DesignReview, ReviewSettings
    from acs.verify.scenario import Scenario

PathText = str | PathLike[str]


def load_model(path: PathText) -> Spacecraft:
    """The spacecraft of a model file (``docs/model-format.md``)."""
    from acs.io.model_file import load_model as _load

    return _load(Path(path))


def load_scenario(path: PathText, *, model: Spacecraft | None = None) -> Scenario:
    """A scenario file (``docs/verification.md``); ``model`` supplies the orbit that LVLH
    references need."""
    from acs.io.scenario_file import load_scenario as _load

    return _load(Path(path), orbit=None if model is None else model.orbit)


class Design:
    """A design file with its spacecraft model.

    Attributes
    ----------
    spec : the design file's content (:class:`acs.design.spec.DesignSpec`).
    model : the spacecraft it designs for (its ``model`` field, or the one given).
    controller : the designed controller (:class:`acs.design.controller_design.ControllerDesign`),
        computed on first use and kept.
    """

    def __init__(self, spec: DesignSpec, model: Spacecraft) -> None:
        self.spec = spec
        self.model = model
        self._controller: ControllerDesign | None = None

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def controller(self) -> ControllerDesign:
        if self._controller is None:
            from acs.design.controller_design import design

            self._controller = design(self.spec, self.model)
        return self._controller

    def loop(self, *, full: bool = False) -> FeedbackLoop:
        """The feedback loop the review analyses: the continuous design plant (every mode
        of the model with ``full=True``), the discrete compensator, the computational delay
        and the star tracker's latency, sampled exactly (:class:`acs.analysis.FeedbackLoop`;
        ``loop.closed_loop()`` is a python-control ``StateSpace``)."""
        from acs.review.review import design_loop

        d = self.controller
        return design_loop(d, d.continuous_loop_plant_at(self.model, full=True) if full else None)

    def analyse(self, settings: AnalysisSettings | None = None) -> LoopAnalysis:
        """The nominal loop analysis the report shows (``settings`` to change it)."""
        if settings is not None:
            from acs.analysis.analyse import analyse_loop

            return analyse_loop(self.loop(), settings=settings)
        from acs.review.review import analyse_design

        return analyse_design(self.controller)

    def review(self, *, fly: bool = True, settings: ReviewSettings | None = None) -> DesignReview:
        """Every requirement of the design evaluated, as ``acs check`` does (``fly=False``:
        loop requirements only, no verification flights)."""
        import dataclasses

        from acs.review.review import ReviewSettings, review_design

        s = dataclasses.replace(settings or ReviewSettings(), fly=fly)
        scenarios: Sequence[Scenario] = (
            [load_scenario(p, model=self.model) for p in self.spec.scenario_paths] if fly else []
        )
        return review_design(self.spec, self.model, scenarios, settings=s, designed=self.controller)

    def __repr__(self) -> str:
        state = "designed" if self._controller is not None else "not designed yet"
        rate = 1 / self.spec.sampling.dt
        return (
            f"Design {self.spec.name!r} ({self.spec.family.value}, {rate:g} Hz, model "
            f"{self.model.name!r}, {len(self.spec.requirements)} requirements; {state})"
        )


def load_design(path: PathText, *, model: Spacecraft | None = None) -> Design:
    """A design file (``docs/design.md``) and the model it names (or ``model``)."""
    from acs.io.design_file import load_design as _load

    spec = _load(Path(path))
    return Design(spec, model if model is not None else load_model(spec.model_path))


def analyse(
    target: Design | FeedbackLoop, settings: AnalysisSettings | None = None
) -> LoopAnalysis:
    """Margins, disk margins and flexible-mode stabilisation of a design's loop (as the
    report computes them) or of any :class:`acs.analysis.FeedbackLoop`."""
    if isinstance(target, Design):
        return target.analyse(settings)
    from acs.analysis.analyse import analyse_loop

    return analyse_loop(target, settings=settings)


PLOT_KINDS = ("bode", "nichols", "nyquist", "sensitivity", "singular_values", "disk_margins")


def plot(analysis: LoopAnalysis, kind: str = "bode", **options: Any) -> Any:
    """A figure of a loop analysis: ``kind`` one of :data:`PLOT_KINDS`, drawn by the
    ``plot_<kind>`` function of :mod:`acs.plotting` (which takes the same ``options``).
    Returns a :class:`matplotlib.figure.Figure` (``fig.savefig(path)`` writes it). The
    results themselves have no ``plot`` method: the numerical core never imports
    matplotlib."""
    if kind not in PLOT_KINDS:
        from acs.errors import AcsInputError

        raise AcsInputError(f"no plot kind {kind!r} of a loop analysis; have {list(PLOT_KINDS)}")
    import acs.plotting

    return getattr(acs.plotting, f"plot_{kind}")(analysis, **options)


__all__ = ["PLOT_KINDS", "Design", "analyse", "load_design", "load_model", "load_scenario", "plot"]
