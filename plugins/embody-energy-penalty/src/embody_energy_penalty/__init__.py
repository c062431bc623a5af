"""An example third-party embody plugin: the reward term `energy_penalty`, −(actuator work per step)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from embody.hookspecs import Register, hookimpl
from embody.rewards.base import StepState


class EnergyPenaltyConfig(BaseModel):
    """Weight per joule of Σ|P|·dt in one control step."""

    model_config = ConfigDict(extra="forbid")
    type: Literal["energy_penalty"] = "energy_penalty"
    weight: float = Field(1e-3, ge=0, description="reward lost per joule of actuator work")


class EnergyPenalty:
    """r_e = −work [J]; the recipe's weight scales it."""

    def __init__(self, name: str, config: EnergyPenaltyConfig) -> None:
        self.name, self.weight = name, config.weight

    def __call__(self, state: StepState) -> float:
        return -state.work


@hookimpl
def embody_register_rewards(register: Register) -> None:
    """Register `energy_penalty`."""
    register("energy_penalty", EnergyPenaltyConfig, EnergyPenalty)
