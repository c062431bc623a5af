"""The contracts every component honours: the config base, mounts, the body's declared parts, the build context
and the lifecycle hooks. The core reads a body only through `BodyParts`, never by element names."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import mujoco
import numpy as np

from embody.config import StrictModel
from embody.errors import did_you_mean

SIDES = ("r", "l")


class ComponentConfig(StrictModel):
    """Base of every component config: unknown keys are errors."""


class MountError(KeyError):
    """A mount the body does not have; the message lists the body's mounts. `mount` and `known` let compose
    restate it at the recipe field that names the mount."""

    def __init__(self, message: str, mount: str = "", known: tuple[str, ...] = ()) -> None:
        super().__init__(message)
        self.mount, self.known = mount, known

    def __str__(self) -> str:
        return str(self.args[0])


@dataclass
class Mounts:
    """Named attachment points of a body, per side: mount name -> MjSpec element name."""

    sides: dict[str, dict[str, str]] = field(default_factory=dict)
    # Joint mount -> (what a positive angle is, what a negative one is), e.g. "knee": ("flexion", "extension").
    directions: dict[str, tuple[str, str]] = field(default_factory=dict)

    def names(self) -> list[str]:
        """The mount names every side has."""
        return sorted(set.intersection(*(set(m) for m in self.sides.values()))) if self.sides else []

    def get(self, side: str, mount: str) -> str:
        """The element name of `mount` on `side`, or a MountError naming the available mounts."""
        try:
            return self.sides[side][mount]
        except KeyError:
            known = sorted(self.sides.get(side, {}))
            raise MountError(
                f"body has no mount '{mount}' on side '{side}'; mounts: {', '.join(known)}"
                + did_you_mean(mount, known),
                mount,
                tuple(known),
            ) from None


@dataclass(frozen=True)
class BodyParts:
    """What a body declares about itself, in MjSpec element names (dm_control's `Walker` in spirit).

    `joints` are the observable joint kinds of each side, in order; `angles` are the named angles compared with
    human gait data, each the sum of joints of one side (e.g. a foot angle = ankle + toe joint).
    """

    root: str
    root_x: str
    root_z: str
    joints: tuple[str, ...]
    angles: dict[str, tuple[str, ...]]
    feet: dict[str, tuple[str, ...]]
    mounts: Mounts
    standing_height: float


@dataclass
class BuildContext:
    """What a component may edit while the model is assembled."""

    spec: mujoco.MjSpec
    mounts: Mounts


class Component:
    """Lifecycle hooks a component may override; the defaults do nothing."""

    def after_compile(self, spec: mujoco.MjSpec, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Called once with the compiled model at the standing pose; edits to `spec` apply to the final model."""

    def bind(self, model: mujoco.MjModel) -> None:
        """Called once with the final compiled model, e.g. to look up the ids a step hook needs."""

    def before_substep(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Called before every physics substep (only when overridden); keep it cheap."""

    def on_reset(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Called at the start of every episode, after the standing pose is set and before it is observed."""


class Body(Component, ABC):
    """A body builds its kinematic tree and declares its parts."""

    @abstractmethod
    def build(self, spec: mujoco.MjSpec) -> BodyParts:
        """Add the body to `spec.worldbody` and declare its parts."""

    def standing_pose(self, model: mujoco.MjModel, qpos: np.ndarray, slope: float) -> None:
        """Set the joint angles of standing on ground of `slope` radians (positive ascends) into `qpos`.

        The root's height is set afterwards, so that the feet just touch the ground."""


class Actuator(Component, ABC):
    """An actuator adds one MuJoCo actuator per side at its mounts and says what each of its levels does."""

    @abstractmethod
    def build(self, ctx: BuildContext) -> list[str]:
        """Add the actuators; return their names, right side first."""

    def describe(self, level: float) -> str:
        """What `level` does, in words, for the action table (e.g. 'knee extension')."""
        return "push" if level > 0 else "pull" if level < 0 else "off"


class Terrain(Component, ABC):
    """A terrain adds the ground and knows its height and normal."""

    ground: str = "ground"

    @abstractmethod
    def build(self, spec: mujoco.MjSpec) -> None:
        """Add the ground geoms."""

    @abstractmethod
    def height(self, x: float) -> float:
        """Ground height below world position x."""

    @abstractmethod
    def normal(self) -> tuple[float, float, float]:
        """The ground's unit normal."""
