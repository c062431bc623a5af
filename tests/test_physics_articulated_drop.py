"""The articulated drop (embody.check.articulated_drop): both paper bodies, every actuator off, dropped flat. The legs
do not give within 10 ms, so the peak 10 ms vertical ground force is the whole touchdown momentum stopped
within the window: the reason a 2.5 BW bar asks any gait on these bodies for touchdowns under about 0.15 m/s."""

from __future__ import annotations

import numpy as np
import pytest
from presets_sim import simulation

from embody.check.articulated_drop import articulated_drops

HEIGHTS = [0.0, 0.002, 0.01, 0.03]


@pytest.mark.parametrize("name", ["passive_walk", "torque_walk"])
def test_each_body_stops_its_whole_touchdown_momentum_within_10_ms(name: str) -> None:
    sim = simulation(name, ["control.reset_noise=0"])
    rows = articulated_drops(sim, HEIGHTS)
    peaks = np.array([r.peak_bw for r in rows])
    assert np.all(np.diff(peaks) > 0.5), peaks  # a faster touchdown lands harder, every time
    assert 1.0 < peaks[0] < 2.0  # settling from the standing pose alone
    for row in rows[1:]:
        assert 0.95 < row.stopped < 1.15, (row, row.stopped)  # all of it, plus the small rebound
    assert 2.5 < rows[1].peak_bw < 3.5  # a 2 mm drop (0.2 m/s) already passes the walking bar's 2.5 BW


def test_an_actuator_off_landing_leaves_the_controls_at_zero() -> None:
    """`Simulation.hold` drives MuJoCo's ctrl directly: every actuator reads zero through the whole landing."""
    sim = simulation("torque_walk", ["control.reset_noise=0"])
    articulated_drops(sim, [0.005], seconds=0.1)
    assert np.all(sim.data.ctrl == 0.0) and np.allclose(sim.data.actuator_force, 0.0)
