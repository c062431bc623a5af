"""Shared types for components: the config base class, mounts and the build context."""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
from pydantic import BaseModel, ConfigDict

SIDES = ("r", "l")


class ComponentConfig(BaseModel):
    """Base of every component config: unknown keys are errors."""

    model_config = ConfigDict(extra="forbid")


@dataclass
class Mounts:
    """Named attachment points of a body, per side: mount name -> MjSpec element name."""

    sides: dict[str, dict[str, str]] = field(default_factory=dict)

    def get(self, side: str, mount: str) -> str:
        """The element name of `mount` on `side`, or a MountError (a KeyError) naming the available mounts."""
        try:
            return self.sides[side][mount]
        except KeyError:
            from embody.errors import MountError

            raise MountError(mount, side, sorted(self.sides.get(side, {}))) from None


@dataclass
class BuildContext:
    """What a component may edit while the model is assembled."""

    spec: mujoco.MjSpec
    mounts: Mounts
