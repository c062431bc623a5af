"""An example third-party embody plugin: two shaping terms against the hop that the paper's reward (r_v + r_h)
alone lets an agent learn. `impact_penalty` charges hard landings, −(peak vertical ground force above a
threshold); `flight_penalty` charges the time with no foot on the ground, which a walk never has."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from embody.hookspecs import Register, hookimpl
from embody.rewards.base import StepState


class ImpactPenaltyConfig(BaseModel):
    """Threshold [body weights] and the reward lost per body weight above it, per control step."""

    model_config = ConfigDict(extra="forbid")
    type: Literal["impact_penalty"] = "impact_penalty"
    threshold: float = Field(2.0, ge=0, le=100, description="[BW] the step's peak 10 ms vGRF not penalised")
    weight: float = Field(0.1, ge=0, le=1e3, description="reward lost per body weight above the threshold")


class ImpactPenalty:
    """r_i = −max(0, peak 10 ms vGRF − threshold); the recipe's weight scales it."""

    def __init__(self, name: str, config: ImpactPenaltyConfig) -> None:
        self.name, self.weight, self.threshold = name, config.weight, config.threshold

    def __call__(self, state: StepState) -> float:
        return -max(0.0, state.peak_grf - self.threshold)


class FlightPenaltyConfig(BaseModel):
    """The reward lost by a control step spent wholly in the air."""

    model_config = ConfigDict(extra="forbid")
    type: Literal["flight_penalty"] = "flight_penalty"
    weight: float = Field(1.0, ge=0, le=1e3, description="reward lost per control step with no foot loaded")


class FlightPenalty:
    """r_f = −(the step's share of physics substeps with no foot loaded); the recipe's weight scales it."""

    def __init__(self, name: str, config: FlightPenaltyConfig) -> None:
        self.name, self.weight = name, config.weight

    def __call__(self, state: StepState) -> float:
        return -state.flight


@hookimpl
def embody_register_rewards(register: Register) -> None:
    """Register `impact_penalty` and `flight_penalty`."""
    register("impact_penalty", ImpactPenaltyConfig, ImpactPenalty)
    register("flight_penalty", FlightPenaltyConfig, FlightPenalty)
