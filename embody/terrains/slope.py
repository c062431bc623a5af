"""A planar slope: the ground plane tilted about the y axis; gravity stays along -z.

A negative angle descends as x grows; 0 is level ground.

The slope also owns the contact model: a ground of absolute stiffness [N/m] and damping [N·s/m], the same for
every body. MuJoCo's soft contact is defined per unit mass: the constraint's regulariser is R = (1-d)/d times the
touching body's inverse weight at qpos0 (`body_invweight0`), so one `solref` is stiff under a heavy servo leg and
soft under a light foot. Giving each geom that can touch the ground the reference acceleration k·(1-d)·w and
b·(1-d)·w, with w its body's inverse weight, cancels that factor: a static load F sinks every body F/k into the
ground (the test measures it). The geoms get priority over the ground, so these values and the ground's friction
decide every ground contact.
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
    stiffness: float = Field(2e5, gt=0, le=1e8, description="ground contact stiffness [N/m], the same for every body")
    damping: float = Field(300.0, ge=0, le=1e6, description="ground contact damping [N·s/m]")
    impedance: float = Field(
        0.2, gt=0, lt=1, description="MuJoCo solimp d (constant): the share of a contact solved as a hard one"
    )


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

    def after_compile(self, spec: mujoco.MjSpec, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Give every geom that can touch the ground the absolute contact law (see the module docstring)."""
        c = self.config
        ground = model.geom("ground").id
        k_scale, d = 1.0 - c.impedance, c.impedance
        for g in range(model.ngeom):
            if g == ground or not (
                model.geom_contype[g] & model.geom_conaffinity[ground]
                or model.geom_conaffinity[g] & model.geom_contype[ground]
            ):
                continue
            weight = float(model.body_invweight0[model.geom_bodyid[g], 0])  # translational [1/kg]
            geom = spec.geom(model.geom(g).name)
            geom.priority = 1
            geom.condim = 3
            geom.friction = [c.friction, 0.005, 0.0001]
            geom.solimp = [d, d, 0.001, 0.5, 2.0]
            geom.solref = [-c.stiffness * k_scale * weight, -c.damping * k_scale * weight]


def make_slope(config: SlopeConfig) -> Slope:
    """Factory registered under `slope`."""
    return Slope(config)
