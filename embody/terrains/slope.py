"""A planar slope: the ground plane tilted about the y axis; gravity stays along -z.

A negative angle descends as x grows; 0 is level ground.
"""

from __future__ import annotations

import math
from typing import Literal

import mujoco
from pydantic import Field

from embody.components import ComponentConfig, Terrain


class SlopeConfig(ComponentConfig):
    """Slope angle in degrees (negative descends) and the ground's sliding friction."""

    type: Literal["slope"] = "slope"
    angle: float = Field(0.0, ge=-30, le=30, description="[deg], negative descends")
    friction: float = Field(1.0, gt=0, le=10)


class Slope(Terrain):
    """Adds the tilted ground plane, and knows its height under any x."""

    def __init__(self, config: SlopeConfig) -> None:
        self.config = config
        self._tan = math.tan(math.radians(config.angle))

    def height(self, x: float) -> float:
        """Ground height below world position x."""
        return self._tan * x

    def normal(self) -> tuple[float, float, float]:
        """The ground's unit normal."""
        a = math.radians(self.config.angle)
        return (-math.sin(a), 0.0, math.cos(a))

    def build(self, spec: mujoco.MjSpec) -> None:
        """Add the ground plane to the worldbody."""
        half = (
            -math.radians(self.config.angle) / 2
        )  # rotating the normal by -angle about y gives z = tan(angle)·x
        spec.worldbody.add_geom(
            name="ground",
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[0, 0, 0.05],
            quat=[math.cos(half), 0, math.sin(half), 0],
            friction=[self.config.friction, 0.005, 0.0001],
            contype=1,
            conaffinity=1,
            material="grid",
        )


def make_slope(config: SlopeConfig) -> Slope:
    """Factory registered under `slope`."""
    return Slope(config)
