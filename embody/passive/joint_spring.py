"""A rotational spring and damper on a joint mount of both legs (the paper's ankle and foot springs)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from embody.components import SIDES, BuildContext, Component, ComponentConfig


class JointSpringConfig(ComponentConfig):
    """Linear torsional spring about `rest` [rad] with viscous damping."""

    type: Literal["joint_spring"] = "joint_spring"
    mount: str
    stiffness: float = Field(ge=0, le=1e4, description="[N·m/rad]")
    damping: float = Field(0.0, ge=0, le=1e3, description="[N·m·s/rad]")
    rest: float = Field(0.0, ge=-3.1416, le=3.1416, description="spring reference angle [rad]")


class JointSpring(Component):
    """Adds stiffness and damping to the mount joint on each side."""

    def __init__(self, name: str, config: JointSpringConfig) -> None:
        self.name, self.config = name, config

    def build(self, ctx: BuildContext) -> None:
        """Edit the joints in place; additive so that a motor's damping on the same joint is kept."""
        c = self.config
        for side in SIDES:
            jnt = ctx.spec.joint(ctx.mounts.get(side, c.mount))
            # MuJoCo 4 joint stiffness is a polynomial [k1, k2, k3]; the paper's springs are linear.
            jnt.stiffness = jnt.stiffness + [c.stiffness, 0.0, 0.0]
            jnt.damping = jnt.damping + [c.damping, 0.0, 0.0]
            jnt.springref = c.rest


def make_joint_spring(name: str, config: JointSpringConfig) -> JointSpring:
    """Factory registered under `joint_spring`."""
    return JointSpring(name, config)
