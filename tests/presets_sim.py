"""The shipped presets by name, and their simulations with state observations (the same physics, no rendering)."""

from __future__ import annotations

from conftest import PAPER_PRESETS, PRESETS
from pydantic import BaseModel

from embody.recipe import load
from embody.sim.simulation import Simulation

ALL_PRESETS = [*PAPER_PRESETS, *(f"ablations/{p.stem}" for p in sorted((PRESETS / "ablations").glob("*.yaml")))]


def state_recipe(name: str, sets: tuple[str, ...] | list[str] = ()) -> BaseModel:
    """The preset with state observations and `a.b=value` overrides."""
    return load(PRESETS / f"{name}.yaml", ["observation.type=state", *sets])


def simulation(name: str, sets: tuple[str, ...] | list[str] = ()) -> Simulation:
    """The preset's simulation with state observations."""
    return Simulation(state_recipe(name, sets))
