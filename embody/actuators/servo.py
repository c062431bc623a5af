"""A high-reduction servo (Dynamixel PM54-060, 251:1): huge reflected rotor inertia and high joint damping."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from embody.actuators.base import JointMotor, JointMotorConfig, Solref


class ServoConfig(JointMotorConfig):
    """The paper gives the armature (22.83 kg·m²) but not the damping, so a recipe must set it (see README)."""

    type: Literal["servo"] = "servo"
    armature: float = Field(22.83, ge=0, le=100, description="reflected rotor inertia [kg·m²]")
    damping: float = Field(ge=0, le=1e4, description="joint viscous damping [N·m·s/rad]; required")
    # MuJoCo scales a limit's stiffness by the joint's inertia: with a 22.83 kg·m² rotor a 20 ms limit still
    # stops 753 N·m within a degree, while a stiffer one turns each stop into a torque spike of thousands N·m.
    limit_solref: Solref | None = Field((0.02, 1.0), description="joint-limit (time constant, damping ratio)")


def make_servo(name: str, config: ServoConfig) -> JointMotor:
    """Factory registered under `servo`."""
    return JointMotor(name, config)
