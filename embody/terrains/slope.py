"""A planar slope: the ground plane tilted about the y axis; gravity stays along -z.

A negative angle descends as x grows; 0 is level ground.

The slope also owns the contact model: a ground of absolute stiffness k [N/m] and damping c [N·s/m], the same
for every body, integrated implicitly. Each ground contact pushes f = max(0, k·p + c·ṗ') along its normal, with p
the depth at the start of the substep and ṗ' the sinking rate at its end, solved jointly with the whole body's
dynamics (backward Euler in the damper), so an 83 g toe and a 22.83 kg·m² servo leg meet the same ground. The
step is stable for every mass while k·h < 2·c (h the timestep; k·h/c = 0.625 at the default 0.5 ms).

MuJoCo's soft contact solves J·a + R·f = a_ref. Writing the law above in that form gives R = 1/(c·h) and
a_ref = k·p/(c·h) - v/h (h the timestep, v the normal velocity): both fixed numbers, independent of the body.
MuJoCo sets R = (1-d)/d times the contact's diagonal inverse weight, which is the touching body's inverse weight at
qpos0 (`body_invweight0`, w), and a_ref = -B·v - K·d·r with B = -solref[1]/d and K = -solref[0]/d² for a
constant impedance d. So each geom that can touch the ground gets d = x/(1+x) with x = w·c·h, and
solref = (-k·d/(c·h), -d/h). A static load F sinks every body F/k (the test measures it). The geoms get priority
over the ground, so these values and the ground's friction decide every ground contact.
"""

from __future__ import annotations

import math
from typing import Literal

import mujoco
from pydantic import Field

from embody.components import ComponentConfig, Terrain

STIFFNESS = 1e6  # [N/m]: a static load of 20 body weights on one toe sinks 1.2 mm (docs/physics.md)
DAMPING = 800.0  # [N·s/m]: chosen by the screening in docs/physics.md


class SlopeConfig(ComponentConfig):
    """Slope angle in degrees (negative descends) and the ground's sliding friction."""

    type: Literal["slope"] = "slope"
    angle: float = Field(0.0, ge=-30, le=30, description="[deg], negative descends")
    friction: float = Field(1.0, gt=0, le=10)
    stiffness: float = Field(
        STIFFNESS, gt=0, le=1e8, description="ground contact stiffness [N/m], every body"
    )
    damping: float = Field(
        DAMPING,
        gt=0,
        le=1e6,
        description="ground contact damping [N·s/m], on the end-of-substep sinking rate",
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
        ch = c.damping * model.opt.timestep  # [kg]: the damper's share of the contact's effective mass
        for g in range(model.ngeom):
            if g == ground or not (
                model.geom_contype[g] & model.geom_conaffinity[ground]
                or model.geom_conaffinity[g] & model.geom_contype[ground]
            ):
                continue
            x = float(model.body_invweight0[model.geom_bodyid[g], 0]) * ch  # translational w [1/kg] times c·h
            d = x / (1.0 + x)  # makes R = (1-d)/d·w equal 1/(c·h), whatever the body's w
            geom = spec.geom(model.geom(g).name)
            geom.priority = 1
            geom.condim = 3
            geom.friction = [c.friction, 0.005, 0.0001]
            geom.solimp = [d, d, 0.001, 0.5, 2.0]  # constant impedance
            geom.solref = [-c.stiffness * d / ch, -d / model.opt.timestep]


def make_slope(config: SlopeConfig) -> Slope:
    """Factory registered under `slope`."""
    return Slope(config)
