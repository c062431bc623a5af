"""The paper's bodies can move with their own action sets: an open-loop mirrored pair carries each forward upright.

The full survey is `benchmarks/open_loop_gait.py`; this runs three of its holds, so a change to the body, the
ground or the actuators that leaves a body unable to move forward (as the old 100-degree hip range did) fails here.
"""

from __future__ import annotations

import pytest
from presets_sim import simulation

from embody.check.open_loop import mirrored_pairs, run_gait


@pytest.mark.parametrize("name", ["passive_walk", "torque_walk"])
def test_an_open_loop_pair_moves_two_metres_forward_upright(name: str) -> None:
    sim = simulation(name, ["control.reset_noise=0", "control.terminate_on_fall=false"])
    try:
        gaits = [run_gait(sim, pair, hold) for pair in mirrored_pairs(sim) for hold in (0.2, 0.3, 0.45)]
    finally:
        sim.close()
    moving = [g for g in gaits if g.upright >= 0.8 and g.distance >= 2.0]
    assert moving, max(gaits, key=lambda g: (g.upright >= 0.8, g.distance))
