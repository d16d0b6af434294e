"""Flight evaluation of a campaign sample: the design's scenarios flown on the full
nonlinear model of the perturbed spacecraft, with the design's controller fixed.

For each scenario named by an evaluated scenario requirement, the sample's spacecraft
(:func:`acs.campaign.perturb.perturbed_spacecraft`: bus mass, inertia, centre of mass,
appendage masses, frequencies and damping) is flown by
:func:`acs.verify.simulator.simulate_closed_loop` as :func:`acs.review.review.fly` flies the
design (its hardware, its controller designed once on the nominal model), at the sample's
computational delay (``delay_s``, at most one controller period) and with the sensor noise
of the sample's own stream (:func:`acs.campaign.distributions.noise_seed` of the campaign
seed and the sample index: the same for any number of workers and any completion order).
Each requirement is then evaluated on its flight by
:func:`acs.review.requirements.evaluate_scenario_requirement`; a flight that fails (a
simulation failure) fails its requirements. Hinge angles, actuator/sensor scale factors
and misalignments and the star-tracker latency are loop parameters: flights keep the
scenario's and the design's hardware values.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace

from acs.campaign.distributions import noise_seed
from acs.campaign.perturb import perturbed_spacecraft
from acs.design.controller_design import ControllerDesign
from acs.design.spec import DesignSpec, Requirement
from acs.errors import AcsInputError
from acs.model.spec import Spacecraft
from acs.review.requirements import RequirementResult, evaluate_scenario_requirement
from acs.verify.scenario import Scenario
from acs.verify.simulator import SimulationFailure, simulate_closed_loop

#: Parameters a flight does not take (module docstring).
LOOP_ONLY = ("hinge", "actuator.", "sensor.", "star_tracker.")


@dataclass(frozen=True, kw_only=True)
class Flights:
    """The scenarios of a campaign's scenario requirements, and how to fly them."""

    sc: Spacecraft
    spec: DesignSpec
    design: ControllerDesign
    scenarios: tuple[Scenario, ...]
    requirements: tuple[Requirement, ...]
    seed: int = 0

    def __post_init__(self) -> None:
        have = {s.name for s in self.scenarios}
        for r in self.requirements:
            if r.scenario not in have:
                raise AcsInputError(
                    f"requirement {r.id!r}: scenario {r.scenario!r} is not among the design's "
                    f"verification scenarios {sorted(have)}"
                )

    def fly(self, values: Mapping[str, float], sample: int) -> list[RequirementResult]:
        """Every scenario requirement evaluated on the flights of sample ``sample``."""
        moved = perturbed_spacecraft(self.sc, values)
        dt = self.spec.sampling.dt
        delay_s = float(values.get("delay_s", self.spec.sampling.delay))
        if delay_s > dt * (1 + 1e-12):
            raise AcsInputError(
                f"delay_s = {delay_s} s: a flight takes at most one controller period ({dt} s)"
            )
        seed = noise_seed(self.seed, sample)
        out = []
        flown: dict[str, tuple[object, str]] = {}
        for r in self.requirements:
            if r.scenario not in flown:
                scn = next(s for s in self.scenarios if s.name == r.scenario)
                scn = replace(scn, controller=None)
                try:
                    res = simulate_closed_loop(
                        moved,
                        scn,
                        self.design.new_controller(),
                        actuators=self.spec.actuators or scn.actuators,
                        sensors=self.spec.sensors or scn.sensors,
                        delay=min(delay_s / dt, 1.0),
                        seed=seed,
                    )
                    flown[r.scenario] = (res, "")
                except SimulationFailure as exc:
                    flown[r.scenario] = (None, str(exc))
            res, why = flown[r.scenario]
            out.append(evaluate_scenario_requirement(r, res, why))  # type: ignore[arg-type]
        return out


__all__ = ["LOOP_ONLY", "Flights"]
