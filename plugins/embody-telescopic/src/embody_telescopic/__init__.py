"""embody plugin: the body type `telescopic_biped`, a torso on two telescopic legs with point feet.

Uses only the public plugin API of `import embody`.
"""

from __future__ import annotations

import embody
from embody_telescopic.body import TelescopicBiped, TelescopicBipedConfig

__all__ = ["TelescopicBiped", "TelescopicBipedConfig", "embody_register_bodies"]


@embody.hookimpl
def embody_register_bodies(register: embody.Register) -> None:
    """Register `telescopic_biped`."""
    register("telescopic_biped", TelescopicBipedConfig, TelescopicBiped)
