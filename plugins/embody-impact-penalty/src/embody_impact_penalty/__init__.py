"""An example third-party embody plugin: three shaping terms against the hop that the paper's reward (r_v + r_h)
alone lets an agent learn. `impact_penalty` charges hard landings, −(peak vertical ground force above a
threshold); `flight_penalty` charges the time with no foot on the ground, which a walk never has;
`support_balance` charges a gait that stands on one foot, which any walk or run shares between the two."""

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


class SupportBalanceConfig(BaseModel):
    """How many control steps the feet's loaded shares are averaged over, and the reward lost by a one-foot gait."""

    model_config = ConfigDict(extra="forbid")
    type: Literal["support_balance"] = "support_balance"
    window_steps: int = Field(20, ge=1, le=10_000, description="control steps of the moving averages (20: 1 s)")
    weight: float = Field(0.5, ge=0, le=1e3, description="reward lost per control step by a gait on one foot")


class SupportBalance:
    """r_b = −|ē_r − ē_l| / max(ē_r + ē_l, 0.1), where ē is each foot's loaded share in exponential moving averages
    over ``window_steps`` (reset to the episode's first step): −1 for a hop on one foot, 0 for a gait that loads both
    feet alike, and little while neither foot carries much (the floor keeps a fall or a flight from counting)."""

    def __init__(self, name: str, config: SupportBalanceConfig) -> None:
        self.name, self.weight, self.rate = name, config.weight, 1.0 / config.window_steps
        self.mean: list[float] = []

    def __call__(self, state: StepState) -> float:
        if state.step <= 1 or not self.mean:
            self.mean = list(state.foot_load)
        else:
            self.mean = [m + self.rate * (load - m) for m, load in zip(self.mean, state.foot_load, strict=True)]
        right, left = self.mean
        return -abs(right - left) / max(right + left, 0.1)


@hookimpl
def embody_register_rewards(register: Register) -> None:
    """Register `impact_penalty`, `flight_penalty` and `support_balance`."""
    register("impact_penalty", ImpactPenaltyConfig, ImpactPenalty)
    register("flight_penalty", FlightPenaltyConfig, FlightPenalty)
    register("support_balance", SupportBalanceConfig, SupportBalance)
