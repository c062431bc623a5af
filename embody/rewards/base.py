"""The step state that reward terms read, and the weighted sum of terms."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol


@dataclass(frozen=True)
class StepState:
    """Pelvis state after one control step.

    x and xdot are along the world horizontal; xdot is the step's mean velocity (Δx / control dt), and z is the
    pelvis height above the ground directly below it, so the same threshold works on a slope. work is the
    actuators' Σ|P|·dt over the step [J], for energy-aware terms; peak_grf the step's largest 10 ms moving
    average of the vertical ground force on the body [body weights], flight the share of its substeps with no
    foot loaded and foot_load each foot's loaded share (right first), for gait-aware terms (the same figures the
    gait record keeps). step counts the episode's control steps (1 for the first), so a term with memory of
    earlier steps knows when an episode begins.
    """

    x: float
    z: float
    xdot: float
    work: float = 0.0
    peak_grf: float = 0.0
    flight: float = 0.0
    foot_load: tuple[float, ...] = ()
    step: int = 0


class RewardTerm(Protocol):
    """A named, weighted reward term."""

    name: str
    weight: float

    def __call__(self, state: StepState) -> float:
        """The unweighted term value."""


def weighted_sum(terms: list[RewardTerm], state: StepState) -> tuple[float, dict[str, float]]:
    """Total reward and each unweighted term by name."""
    values = {t.name: t(state) for t in terms}
    return sum(t.weight * values[t.name] for t in terms), values
