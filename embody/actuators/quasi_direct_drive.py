"""A back-drivable quasi-direct-drive motor (RMD-X8, 6:1): a joint torque motor with a small rotor inertia."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from embody.actuators.base import JointMotor, JointMotorConfig


class QuasiDirectDriveConfig(JointMotorConfig):
    """Defaults: the paper's hip motor (armature 1.22e-2 kg·m², Table 3 levels)."""

    type: Literal["quasi_direct_drive"] = "quasi_direct_drive"
    mount: str = "hip"
    armature: float = Field(1.22e-2, ge=0, le=100, description="reflected rotor inertia [kg·m²]")
    levels: list[Annotated[float, Field(ge=-1e4, le=1e4)]] = Field(
        [24.0, 18.0, -18.0, -24.0], min_length=1, max_length=16
    )


def make_quasi_direct_drive(name: str, config: QuasiDirectDriveConfig) -> JointMotor:
    """Factory registered under `quasi_direct_drive`."""
    return JointMotor(name, config)
