"""A series-elastic actuator (SEA): a torque motor whose rotor drives a joint mount through a torsional spring.

Construction, per side, for a hinge mount joint J (angle θ_j) between a link and its parent:

- a *rotor* body is added to the link, on J's anchor and axis, with a hinge D: the spring's deflection
  δ = θ_m − θ_j, the rotor's angle relative to the link. D carries the spring as joint `stiffness` k and
  `damping` b about 0, so the rotor pulls the link with τ_s = k·δ + b·δ̇;
- the motor is a fixed tendon of length θ_m = θ_j + δ, the rotor's angle relative to the parent, where the
  stator sits. Its `armature` is the rotor inertia (MuJoCo's reflected-inertia model, as for a joint motor on
  θ_m) and its `damping` the motor's own friction. The actuator on that tendon applies the motor torque (the
  action level, N·m) to the rotor against the parent: generalised forces τ on J and τ on D, which at rest
  accelerate the rotor alone (τ/I_m) and the link not at all. The torque reaches the link through the spring.

Why D rides on the link rather than the rotor sitting beside the link with a spring tendon θ_m − θ_j: MuJoCo's
`implicitfast` integrator keeps the damping derivative only inside the mass matrix's sparsity, which has no entry
between sibling joints, so a spring damper between siblings leaks momentum (on the test rig, 2.4 % of the motor's
impulse in 0.2 s at a 1 ms step; see the README). With D on the link the damper is diagonal and the implicit step
is exact. The rotor body weighs a token gram.
"""

from __future__ import annotations

from typing import Literal

import mujoco
import numpy as np
from pydantic import Field

import embody

HINGE = mujoco.mjtJoint.mjJNT_HINGE
ROTOR_MASS = 1e-3  # [kg] on the axis: a moving body needs mass; the rotor's inertia is the motor tendon's armature
ROTOR_INERTIA = 1e-7  # [kg·m²] the body's own, negligible next to any armature


class SeriesElasticConfig(embody.ActuatorConfig):
    """Levels are motor torques [N·m] (right leg); the defaults put the paper's hip motor behind a 200 N·m/rad
    spring."""

    type: Literal["series_elastic"] = "series_elastic"
    mount: str = Field("hip", description="hinge joint mount the spring drives")
    armature: float = Field(1.22e-2, ge=0, description="reflected rotor inertia at the spring's input [kg·m²]")
    stiffness: float = Field(200.0, gt=0, description="series spring [N·m/rad]")
    damping: float = Field(1.0, ge=0, description="series spring damping [N·m·s/rad]")
    motor_damping: float = Field(0.0, ge=0, description="viscous friction of the rotor against the frame [N·m·s/rad]")
    levels: list[float] = Field([24.0, 18.0, -18.0, -24.0], min_length=1)


class SeriesElastic(embody.Actuator):
    """Adds a rotor with its spring joint, a motor tendon and its actuator per side."""

    def __init__(self, name: str, config: SeriesElasticConfig) -> None:
        self.name, self.config = name, config

    def spring_joint(self, side: str) -> str:
        """The spring's deflection joint δ = θ_m − θ_j of one side."""
        return f"{self.name}_spring_{side}"

    def motor_tendon(self, side: str) -> str:
        """The motor's tendon θ_m = θ_j + δ (rotor angle against the parent) of one side."""
        return f"{self.name}_motor_{side}"

    def describe(self, level: float) -> str:
        """A motor torque towards the joint's positive or negative angle, in the body's own convention."""
        return "off" if level == 0 else f"motor toward {'+' if level > 0 else '−'}{self.config.mount}"

    def build(self, ctx: embody.BuildContext) -> list[str]:
        """Add rotors, springs and motors on both sides; return the actuator names, right side first."""
        c = self.config
        names = []
        for side in embody.SIDES:
            output = ctx.spec.joint(ctx.mounts.get(side, c.mount))
            spring = self._rotor(output, side)
            motor = ctx.spec.add_tendon(
                name=self.motor_tendon(side), armature=c.armature, damping=[c.motor_damping, 0.0, 0.0]
            )
            motor.wrap_joint(output.name, 1.0)
            motor.wrap_joint(spring.name, 1.0)
            names.append(f"{self.name}_{side}")
            ctx.spec.add_actuator(
                name=names[-1],
                target=motor.name,
                trntype=mujoco.mjtTrn.mjTRN_TENDON,
                gear=[1, 0, 0, 0, 0, 0],
                ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
                ctrlrange=[min(c.levels), max(c.levels)],
            )
        return names

    def _rotor(self, output: mujoco.MjsJoint, side: str) -> mujoco.MjsJoint:
        """A rotor body in the output link, on the output joint's anchor and axis, with the spring hinge."""
        if output.type != HINGE:
            raise embody.UserError(
                f"actuator '{self.name}': series_elastic needs a hinge mount; '{self.config.mount}' is "
                f"{mujoco.mjtJoint(output.type).name}"
            )
        link = output.parent
        rotor = link.add_body(name=f"{self.name}_rotor_{side}", pos=list(output.pos))
        rotor.explicitinertial = True
        rotor.mass = ROTOR_MASS
        rotor.inertia = [ROTOR_INERTIA] * 3
        rotor.ipos = [0, 0, 0]
        disc = np.zeros(4)  # a small disc on the axis shows the motor; it never collides
        mujoco.mju_quatZ2Vec(disc, np.asarray(output.axis, dtype=float))
        rotor.add_geom(
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[0.03, 0.012, 0],
            quat=disc.tolist(),
            contype=0,
            conaffinity=0,
            rgba=[0.2, 0.7, 0.5, 1],
        )
        c = self.config
        return rotor.add_joint(
            name=self.spring_joint(side),
            type=HINGE,
            axis=list(output.axis),
            stiffness=[c.stiffness, 0.0, 0.0],
            damping=[c.damping, 0.0, 0.0],
            springref=0.0,
        )
