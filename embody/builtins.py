"""The built-in components, registered through the same hooks as third-party plugins."""

from __future__ import annotations

from embody.actuators.pneumatic_spring import PneumaticSpringConfig, make_pneumatic_spring
from embody.actuators.quasi_direct_drive import QuasiDirectDriveConfig, make_quasi_direct_drive
from embody.actuators.servo import ServoConfig, make_servo
from embody.bodies.planar_biped import PlanarBipedConfig, make_planar_biped
from embody.hookspecs import Register, hookimpl
from embody.passive.joint_spring import JointSpringConfig, make_joint_spring
from embody.passive.sole_pad import SolePadConfig, make_sole_pad
from embody.rewards.forward_velocity import ForwardVelocityConfig, make_forward_velocity
from embody.rewards.pelvis_height import PelvisHeightConfig, make_pelvis_height
from embody.terrains.slope import SlopeConfig, make_slope


@hookimpl
def embody_register_bodies(register: Register) -> None:
    """Bodies: the paper's planar biped."""
    register("planar_biped", PlanarBipedConfig, make_planar_biped)


@hookimpl
def embody_register_actuators(register: Register) -> None:
    """Actuators: pneumatic muscle with series spring, quasi-direct-drive and high-reduction servo."""
    register("pneumatic_spring", PneumaticSpringConfig, make_pneumatic_spring)
    register("quasi_direct_drive", QuasiDirectDriveConfig, make_quasi_direct_drive)
    register("servo", ServoConfig, make_servo)


@hookimpl
def embody_register_passive(register: Register) -> None:
    """Passive elements: joint springs and sole pads."""
    register("joint_spring", JointSpringConfig, make_joint_spring)
    register("sole_pad", SolePadConfig, make_sole_pad)


@hookimpl
def embody_register_terrains(register: Register) -> None:
    """Terrains: a planar slope (0° is level)."""
    register("slope", SlopeConfig, make_slope)


@hookimpl
def embody_register_rewards(register: Register) -> None:
    """Reward terms of the paper."""
    register("forward_velocity", ForwardVelocityConfig, make_forward_velocity)
    register("pelvis_height", PelvisHeightConfig, make_pelvis_height)
