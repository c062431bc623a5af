"""The names under which an env's tensordicts hold their observation: one place for every stage to ask."""

from __future__ import annotations

from typing import Any

OBSERVATION_KEYS = ("pixels", "observation")  # an image, or a state vector


def observation_key(observation_spec: Any) -> str:
    """``pixels`` if the env renders images, else ``observation`` (the state vector)."""
    keys = list(observation_spec.keys())
    for key in OBSERVATION_KEYS:
        if key in keys:
            return key
    raise ValueError(f"expected a 'pixels' or 'observation' entry in the observation spec, got {keys}")
