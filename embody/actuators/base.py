"""What actuator configs share: action levels, and the joint motor behind both motor types."""

from __future__ import annotations

from typing import Annotated, ClassVar

import mujoco
from pydantic import Field

from embody.components import SIDES, Actuator, BuildContext, ComponentConfig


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
    positive: str | None = Field(
        None,
        description="the direction a positive level drives the joint, in the body's words (e.g. 'extension'); "
        "None: the direction of a positive joint angle",
    )

    def driven_mounts(self) -> list[str]:
        """The joint the motor drives."""
        return [self.mount]


class JointMotor(Actuator):
    """One torque motor per side (gear ±1: ctrl is the output-shaft torque, its sign chosen by `positive`)."""

    def __init__(self, name: str, config: JointMotorConfig) -> None:
        self.name, self.config = name, config
        self.words: tuple[str, str] = ("+", "-")  # what a positive and a negative level do, set by build()

    def describe(self, level: float) -> str:
        """The direction `level` drives the right leg's joint, in words."""
        if level == 0:
            return "off"
        return f"{self.config.mount} {self.words[0] if level > 0 else self.words[1]}"

    def _gear(self, ctx: BuildContext) -> float:
        """+1 when a positive level drives the joint's positive angle, -1 when it drives the opposite one."""
        c = self.config
        ctx.mounts.get(SIDES[0], c.mount)  # an unknown mount is reported as such, before its directions
        words = ctx.mounts.directions.get(c.mount)
        if words is None:
            if c.positive is not None:
                raise ValueError(f"positive: the body names no directions for mount '{c.mount}'")
            return 1.0
        if c.positive is None or c.positive == words[0]:
            self.words = words
            return 1.0
        if c.positive == words[1]:
            self.words = (words[1], words[0])
            return -1.0
        raise ValueError(f"positive: '{c.positive}' is not a direction of '{c.mount}'; use {words[0]} or {words[1]}")

    def build(self, ctx: BuildContext) -> list[str]:
        """Add the motors; return their actuator names, right side first."""
        c = self.config
        gear = self._gear(ctx)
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
                gear=[gear, 0, 0, 0, 0, 0],
                ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
                ctrlrange=[min(c.levels), max(c.levels)],
            )
        return names
