"""r_v: rewards forward speed up to the target v_d, then penalises overshoot; below v0 it is negative."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from embody.components import ComponentConfig
from embody.rewards.base import StepState


class ForwardVelocityConfig(ComponentConfig):
    """`weight: auto` is 1 / (target - v0), so that a step at the target earns exactly 1."""

    type: Literal["forward_velocity"] = "forward_velocity"
    target: float = Field(gt=0, le=20, description="target speed v_d [m/s]")
    v0: float = Field(0.2, ge=-20, le=20, description="speed below which the term is negative [m/s]")
    weight: Annotated[float, Field(ge=-1e3, le=1e3)] | Literal["auto"] = "auto"

    @model_validator(mode="after")
    def _target_above_v0(self) -> ForwardVelocityConfig:
        if self.weight == "auto" and self.target <= self.v0:
            raise ValueError(f"target ({self.target}) must exceed v0 ({self.v0}) when weight is auto")
        return self


class ForwardVelocity:
    """r_v = ẋ − v0 for ẋ ≤ v_d, 2·v_d − ẋ − v0 otherwise."""

    def __init__(self, name: str, config: ForwardVelocityConfig) -> None:
        self.name, self.config = name, config
        self.weight = 1.0 / (config.target - config.v0) if config.weight == "auto" else float(config.weight)

    def __call__(self, state: StepState) -> float:
        """The unweighted r_v."""
        vd, v0 = self.config.target, self.config.v0
        return state.xdot - v0 if state.xdot <= vd else 2 * vd - state.xdot - v0


def make_forward_velocity(name: str, config: ForwardVelocityConfig) -> ForwardVelocity:
    """Factory registered under `forward_velocity`."""
    return ForwardVelocity(name, config)
