"""Contract over every preset file: it builds, compiles, steps 500 control steps of random actions, and renders."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import PRESETS

from embody.recipe import load
from embody.sim.simulation import Simulation

ALL = sorted(p.relative_to(PRESETS).as_posix() for p in PRESETS.rglob("*.yaml") if p.parent.name != "sweeps")


@pytest.mark.parametrize("path", ALL)
def test_preset_builds_steps_and_renders(path: str) -> None:
    recipe = load(PRESETS / path, ["observation={type: state}"])
    sim = Simulation(recipe)
    sim.seed(0)
    sim.reset()
    rng = np.random.default_rng(0)
    for _ in range(500):  # a PhysicsError names the step if anything diverges
        step = sim.step(int(rng.integers(sim.num_actions)))
        assert np.isfinite(step.reward)
    assert step.truncated
    frame = sim.render(80, 60)
    assert frame.shape == (60, 80, 3) and frame.std() > 5
