"""embody: embodiment ablations in model-based reinforcement learning.

The public plugin API is exported here, so a plugin needs nothing deeper than ``import embody``:
``hookimpl`` marks hook functions; ``ComponentConfig`` is the base of every component's config; a component
subclasses ``Component`` (or ``Body``/``Terrain``) and edits the model through ``BuildContext`` at ``Mounts``;
a body declares its ``BodyParts``. Names load lazily, so ``import embody`` stays cheap.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_API = {
    "hookimpl": "embody.hookspecs",
    "Register": "embody.hookspecs",
    "SIDES": "embody.components",
    "ComponentConfig": "embody.components",
    "Component": "embody.components",
    "Actuator": "embody.components",
    "Body": "embody.components",
    "BodyParts": "embody.components",
    "Terrain": "embody.components",
    "BuildContext": "embody.components",
    "Mounts": "embody.components",
    "ActuatorConfig": "embody.actuators.base",
    "JointMotorConfig": "embody.actuators.base",
    "JointMotor": "embody.actuators.base",
    "UserError": "embody.errors",
}
__all__ = ["__version__", *_API]


def __getattr__(name: str) -> Any:
    """Import a public API name from its home module on first use."""
    if name not in _API:
        raise AttributeError(f"module 'embody' has no attribute {name!r}")
    return getattr(importlib.import_module(_API[name]), name)
