"""A planar slope: the ground plane tilted about the y axis; gravity stays along -z.

A negative angle descends as x grows; 0 is level ground.

The slope also owns the contact law, MuJoCo's own soft contact with a positive `solref`: every ground contact
follows a spring-damper of time constant `timeconst` and damping ratio `dampratio` in acceleration space, so the
ground is critically damped (or more) for whatever touches it, a 83 g toe or a 6.4 kg robot on 22.83 kg·m²
rotors alike. An impedance close to 1 (`solimp`) makes the solver meet that reference almost exactly, so
neither the body's mass nor how many contacts share a foot changes it. The ground geom has priority, so its
values and friction decide every ground contact. docs/physics.md has the drop figures behind the defaults.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

import mujoco
from pydantic import Field

from embody.components import ComponentConfig, Terrain

TIMECONST = 0.0015  # [s]: 3 physics steps of 0.5 ms (docs/physics.md)
DAMPRATIO = 2.0  # over-damped: a rigid drop comes back at about 0.05 of its touchdown speed
SOLIMP = (0.95, 0.99, 0.001)  # impedance 0.95 at first touch, 0.99 from 1 mm deep


class SlopeConfig(ComponentConfig):
    """Slope angle in degrees (negative descends), the ground's sliding friction and its contact law."""

    type: Literal["slope"] = "slope"
    angle: float = Field(0.0, ge=-30, le=30, description="[deg], negative descends")
    friction: float = Field(1.0, gt=0, le=10)
    timeconst: float = Field(
        TIMECONST, gt=0, le=0.1, description="[s] the ground's time constant, at least 2 physics steps"
    )
    dampratio: float = Field(DAMPRATIO, ge=0.5, le=10, description="the ground's damping ratio; 1 is critical")
    solimp: tuple[
        Annotated[float, Field(ge=0.5, lt=1)],
        Annotated[float, Field(ge=0.5, lt=1)],
        Annotated[float, Field(gt=0, le=0.1)],
    ] = Field(SOLIMP, description="MuJoCo's impedance at first touch, from `width` [m] deep, and that width")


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
        """Add the ground plane, with the contact law, to the worldbody."""
        c = self.config
        if c.timeconst < 2 * spec.option.timestep:
            raise ValueError(
                f"timeconst: {c.timeconst:g} s is shorter than 2 physics steps ({spec.option.timestep:g} s each); "
                f"use at least {2 * spec.option.timestep:g}"
            )
        half = -math.radians(c.angle) / 2  # rotating the normal by -angle about y gives z = tan(angle)·x
        spec.worldbody.add_geom(
            name="ground",
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[0, 0, 0.05],
            quat=[math.cos(half), 0, math.sin(half), 0],
            friction=[c.friction, 0.005, 0.0001],
            contype=1,
            conaffinity=1,
            material="grid",
            priority=1,
            condim=3,
            solref=[c.timeconst, c.dampratio],
            solimp=[*c.solimp, 0.5, 2.0],
        )


def make_slope(config: SlopeConfig) -> Slope:
    """Factory registered under `slope`."""
    return Slope(config)
