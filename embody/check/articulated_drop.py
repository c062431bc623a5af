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


@dataclass(frozen=True)
class ArticulatedDrop:
    """One drop: its height, touchdown speed, the peak 10 ms vertical ground force, and the share of the
    touchdown momentum the ground takes back within that window (1 = all of it; NaN for a drop from rest)."""

    height: float  # [m] above the standing pose
    touchdown_speed: float  # [m/s] downward, sqrt(2 g h)
    peak_bw: float  # [body weights]
    stopped: float


def articulated_drops(sim: Simulation, heights: list[float], seconds: float = 0.3) -> list[ArticulatedDrop]:
    """Drop the robot from each height with every actuator's control at zero (no action-table level) and record
    the largest peak 10 ms vertical ground force over `seconds` of landing. Leaves `sim` in its last drop."""
    zero = np.zeros(sim.model.nu)
    z = sim.model.joint(sim.parts.root_z).qposadr[0]
    g = float(-sim.model.opt.gravity[2])
    out = []
    for h in heights:
        sim.reset()
        sim.data.qpos[z] += h
        mujoco.mj_forward(sim.model, sim.data)
        speed = float(np.sqrt(2 * g * h))
        steps = max(1, round((seconds + speed / g) / sim.control_dt))
        peak = max(float(sim.hold(zero).diagnostics["grf"][2]) for _ in range(steps))
        stopped = (peak - 1.0) * g * FORCE_WINDOW_S / speed if speed else float("nan")
        out.append(ArticulatedDrop(h, speed, peak, stopped))
    return out
