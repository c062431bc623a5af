"""The simulation a physics diagnostic starts from: the recipe as written, but every reset the exact standing
pose (no reset noise) and state observations (no renderer is made)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from embody.recipe import load
from embody.sim.simulation import Simulation


def diagnostic_simulation(path: Path, sets: Sequence[str] = ()) -> Simulation:
    """The recipe at `path` with the overrides `sets` (applied last, so they may set anything, the noise too)."""
    return Simulation(load(path, ["control.reset_noise=0", "observation={type: state}", *sets]))
