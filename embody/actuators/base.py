"""What actuator configs share: action levels, and the joint motor behind both motor types."""

from __future__ import annotations

from typing import Annotated, ClassVar

import mujoco
from pydantic import Field

from embody.components import SIDES, BuildContext, Component, ComponentConfig


class ActuatorConfig(ComponentConfig):
    """Levels are the discrete forces [N] or output-shaft torques [N·m] the policy chooses from (right leg)."""

    levels: list[Annotated[float, Field(ge=-1e4, le=1e4)]] = Field(min_length=1, max_length=16)
    # Whether two actuators of this type may drive the same mount on one side; most cannot.
    shares_mount: ClassVar[bool] = False

    def driven_mounts(self) -> list[str]:
        """The mounts this actuator drives; the recipe allows one actuator per mount and side."""
        return []


# A joint limit's or end stop's (time constant [s], damping ratio), as MuJoCo's solref.
Solref = tuple[Annotated[float, Field(gt=0, le=1)], Annotated[float, Field(gt=0, le=10)]]


class JointMotorConfig(ActuatorConfig):
    """A torque motor on a joint mount, with its reflected rotor inertia and joint damping."""

    mount: str
    armature: float = Field(ge=0, le=100, description="reflected rotor inertia [kg·m²]")
    damping: float = Field(0.0, ge=0, le=1e4, description="joint viscous damping [N·m·s/rad]")
    limit_solref: Solref | None = Field(
        None, description="joint-limit (time constant, damping ratio); None keeps the body's"
    )

    def driven_mounts(self) -> list[str]:
        """The joint the motor drives."""
        return [self.mount]


class JointMotor(Component):
    """One torque motor per side (gear 1: ctrl is the output-shaft torque)."""

    def __init__(self, name: str, config: JointMotorConfig) -> None:
        self.name, self.config = name, config

    def build(self, ctx: BuildContext) -> list[str]:
        """Add the motors; return their actuator names, right side first."""
        c = self.config
        names = []
        for side in SIDES:
            names.append(f"{self.name}_{side}")
            joint = ctx.mounts.get(side, c.mount)
            jnt = ctx.spec.joint(joint)
            # Additive, so a passive element on the same joint keeps its own inertia and damping.
            jnt.armature += c.armature
            jnt.damping = jnt.damping + [c.damping, 0.0, 0.0]
            if c.limit_solref is not None:
                jnt.solref_limit = list(c.limit_solref)
            ctx.spec.add_actuator(
                name=names[-1],
                target=joint,
                trntype=mujoco.mjtTrn.mjTRN_JOINT,
                gear=[1, 0, 0, 0, 0, 0],
                ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
                ctrlrange=[min(c.levels), max(c.levels)],
            )
        return names
