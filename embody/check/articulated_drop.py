"""The articulated drop: the whole robot, every actuator off, dropped flat from its standing pose.

Unlike the rigid drop (embody.check.drop), the joints are free: the springs, wires, rotor armature and servo
damping all take part, so this measures how much the legs give in the first 10 ms of a touchdown. The figure
is the gait record's own peak 10 ms moving average of the vertical ground force, against the touchdown speed.
The peak's bound is the momentum: a body that stops its whole fall within the window lands at about
1 + v / (g · 10 ms) body weights, 10.2 per m/s.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from embody.sim.simulation import FORCE_WINDOW_S, Simulation

GRAVITY = 9.81


@dataclass(frozen=True)
class ArticulatedDrop:
    """One drop: its height, touchdown speed and the peak 10 ms vertical ground force."""

    height: float  # [m] above the standing pose
    touchdown_speed: float  # [m/s] downward, sqrt(2 g h)
    peak_bw: float  # [body weights]

    @property
    def stopped(self) -> float:
        """The share of the touchdown momentum the ground takes back within the peak window (1 = all of it)."""
        return (self.peak_bw - 1.0) * GRAVITY * FORCE_WINDOW_S / self.touchdown_speed


def articulated_drops(sim: Simulation, heights: list[float], seconds: float = 0.3) -> list[ArticulatedDrop]:
    """Drop the robot from each height with every actuator's control at zero (no action-table level) and record
    the largest peak 10 ms vertical ground force over `seconds` of landing. Leaves `sim` in its last drop."""
    zero = np.zeros(sim.model.nu)
    z = sim.model.joint(sim.parts.root_z).qposadr[0]
    out = []
    for h in heights:
        sim.reset()
        sim.data.qpos[z] += h
        mujoco.mj_forward(sim.model, sim.data)
        steps = round((seconds + np.sqrt(2 * h / GRAVITY)) / sim.control_dt)
        peak = max(float(sim.hold(zero).diagnostics["grf"][2]) for _ in range(max(1, steps)))
        out.append(ArticulatedDrop(h, float(np.sqrt(2 * GRAVITY * h)), peak))
    return out
