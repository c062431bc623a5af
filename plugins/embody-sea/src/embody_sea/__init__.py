"""embody plugin: the actuator type `series_elastic`, a motor with rotor inertia behind a torsional spring.

Uses only the public plugin API of `import embody`.
"""

from __future__ import annotations

import embody
from embody_sea.actuator import SeriesElastic, SeriesElasticConfig

__all__ = ["SeriesElastic", "SeriesElasticConfig", "embody_register_actuators"]


@embody.hookimpl
def embody_register_actuators(register: embody.Register) -> None:
    """Register `series_elastic`."""
    register("series_elastic", SeriesElasticConfig, SeriesElastic)
