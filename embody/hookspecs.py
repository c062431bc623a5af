"""Pluggy hook specifications: one hook per component kind.

Each hook receives ``register(name, config_model, factory)``. ``config_model`` is a pydantic model with
``type: Literal[name]`` and ``extra="forbid"``; ``factory(config)`` returns the component object.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pluggy

hookspec = pluggy.HookspecMarker("embody")
hookimpl = pluggy.HookimplMarker("embody")

Register = Callable[[str, type, Callable[..., Any]], None]


@hookspec
def embody_register_bodies(register: Register) -> None:
    """Register body types (kinematic trees that expose named mounts)."""


@hookspec
def embody_register_actuators(register: Register) -> None:
    """Register actuator types (they attach to a body's mounts and carry their action levels)."""


@hookspec
def embody_register_passive(register: Register) -> None:
    """Register passive element types (springs and dampers on mounts)."""


@hookspec
def embody_register_terrains(register: Register) -> None:
    """Register terrain types."""


@hookspec
def embody_register_rewards(register: Register) -> None:
    """Register reward terms."""


@hookspec
def embody_register_agents(register: Register) -> None:
    """Register agent types."""


KINDS: dict[str, str] = {
    "body": "embody_register_bodies",
    "actuator": "embody_register_actuators",
    "passive": "embody_register_passive",
    "terrain": "embody_register_terrains",
    "reward": "embody_register_rewards",
    "agent": "embody_register_agents",
}
