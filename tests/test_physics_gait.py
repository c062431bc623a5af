"""The paper's bodies can walk with their own action sets: an open-loop mirrored pair moves each forward upright.

The full survey is `benchmarks/open_loop_gait.py`; this runs its two middle holds, so a change to the body, the
ground or the actuators that leaves a body unable to walk (as the old 100-degree hip range did) fails here.
"""

from __future__ import annotations

import open_loop_gait as olg
import pytest


@pytest.mark.parametrize("name", ["passive_walk", "torque_walk"])
def test_an_open_loop_pair_walks_two_metres_forward_upright(name: str) -> None:
    sim = olg.state_simulation(name)
    try:
        gaits = [
            olg.run_gait(sim, pair, hold) for pair in olg.mirrored_pairs(sim) for hold in (0.2, 0.3, 0.45)
        ]
    finally:
        sim.close()
    walking = [g for g in gaits if g.upright >= olg.UPRIGHT and g.distance >= 2.0]
    assert walking, max(gaits, key=lambda g: (g.upright >= olg.UPRIGHT, g.distance))
