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
    # Joint mount -> (what a positive angle is, what a negative one is), e.g. "knee": ("flexion", "extension").
    directions: dict[str, tuple[str, str]] = field(default_factory=dict)

    def get(self, side: str, mount: str) -> str:
        """The element name of `mount` on `side`, or a KeyError naming the available mounts."""
        try:
            return self.sides[side][mount]
        except KeyError:
            known = ", ".join(sorted(self.sides.get(side, {})))
            raise KeyError(f"body has no mount '{mount}' on side '{side}'; mounts: {known}") from None


@dataclass
class BuildContext:
    """What a component may edit while the model is assembled."""

    spec: mujoco.MjSpec
    mounts: Mounts
