"""An example third-party embody plugin: the reward term `impact_penalty`, −(peak vertical ground force above a
threshold), a shaping term against the hop that the paper's reward (r_v + r_h) alone lets an agent learn."""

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


@hookimpl
def embody_register_rewards(register: Register) -> None:
    """Register `impact_penalty`."""
    register("impact_penalty", ImpactPenaltyConfig, ImpactPenalty)
