"""r_h: −1 while the pelvis is below z0 above the ground (a fall), else 0."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from embody.components import ComponentConfig
from embody.rewards.base import StepState


class PelvisHeightConfig(ComponentConfig):
    """Threshold z0 [m] and weight w_h."""

    type: Literal["pelvis_height"] = "pelvis_height"
    z0: float = Field(0.7, ge=0, le=10, description="[m] above the ground")
    weight: float = Field(1.0, ge=0, le=1e3)


class PelvisHeight:
    """r_h = −1 if z < z0 else 0."""

    def __init__(self, name: str, config: PelvisHeightConfig) -> None:
        self.name, self.config = name, config
        self.weight = config.weight

    def __call__(self, state: StepState) -> float:
        """The unweighted r_h."""
        return -1.0 if state.z < self.config.z0 else 0.0


def make_pelvis_height(name: str, config: PelvisHeightConfig) -> PelvisHeight:
    """Factory registered under `pelvis_height`."""
    return PelvisHeight(name, config)
