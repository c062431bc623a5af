"""Wiring: the reward the simulation hands out is the paper's r = w_v·r_v + w_h·r_h of the pelvis it simulated.

The displacement and the height are read by the test straight from MuJoCo (the pelvis slide joint and the
ground plane's own frame), and the paper's formula is written out here by hand, so a wrong time step, a wrong
height reference or a wrong weight between the simulation and the reward terms fails these tests.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from conftest import preset

from embody.sim.simulation import Simulation

STATE = "observation={type: state}"
CONTROL_DT = 0.05  # the paper's learning step, 50 ms


def paper_reward(xdot: float, z: float, v_d: float) -> float:
    """The paper's equations 1–3 with v0 = 0.2 m/s, z0 = 0.7 m, w_h = 1 and w_v = 1/(v_d − 0.2)."""
    r_v = xdot - 0.2 if xdot <= v_d else 2 * v_d - xdot - 0.2
    r_h = -1.0 if z < 0.7 else 0.0
    return r_v / (v_d - 0.2) + 1.0 * r_h


def ground_height_below(m: mujoco.MjModel, d: mujoco.MjData, x: float) -> float:
    """Height of the ground plane at horizontal position x, from the plane geom's frame (point and normal)."""
    g = m.geom("ground").id
    p, n = d.geom_xpos[g], d.geom_xmat[g].reshape(3, 3)[:, 2]
    return float(p[2] - n[0] * (x - p[0]) / n[2])


@pytest.mark.parametrize(
    "name,angle,v_d", [("passive_walk", 0.0, 1.5), ("passive_walk", -3.0, 1.5), ("torque_run", 4.0, 2.5)]
)
def test_simulation_reward_is_the_paper_formula_of_the_simulated_pelvis(name: str, angle: float, v_d: float):
    sim = Simulation(preset(name, STATE, f"terrain.angle={angle}", "control.reset_noise=0"))
    sim.reset()
    m, d = sim.model, sim.data
    qx = m.jnt_qposadr[m.joint("pelvis_x").id]
    pelvis = m.body("pelvis").id
    d.qvel[m.jnt_dofadr[m.joint("pelvis_x").id]] = v_d + 1.5  # thrown forward faster than the target
    mujoco.mj_forward(m, d)
    seen_fast = seen_slow = seen_low = seen_high = False
    for _ in range(16):  # thrown and left alone, the pelvis slows and drops below z0
        x0 = float(d.qpos[qx])
        step = sim.step(0)
        x1 = float(d.qpos[qx])
        xdot = (x1 - x0) / CONTROL_DT
        z = float(d.xpos[pelvis, 2]) - ground_height_below(m, d, x1)
        assert step.reward == pytest.approx(paper_reward(xdot, z, v_d), abs=1e-9)
        assert step.terms["pelvis_height"] == (-1.0 if z < 0.7 else 0.0)
        assert step.diagnostics["root"][:2] == pytest.approx([x1, z], abs=1e-12)
        seen_fast |= xdot > v_d
        seen_slow |= xdot <= v_d
        seen_low |= z < 0.7
        seen_high |= z >= 0.7
    assert seen_fast and seen_slow and seen_low and seen_high  # both branches of both terms were exercised


def test_height_is_measured_above_the_slope_not_above_the_origin() -> None:
    # Standing 2 m down a 10 degree descent, the pelvis is 0.81 m above the ground under it, ~0.35 m below z = 0.
    sim = Simulation(preset("passive_walk", STATE, "terrain.angle=-10", "control.reset_noise=0"))
    sim.reset()
    m, d = sim.model, sim.data
    d.qpos[m.jnt_qposadr[m.joint("pelvis_x").id]] += 2.0
    d.qpos[m.jnt_qposadr[m.joint("pelvis_z").id]] -= 2.0 * np.tan(np.radians(10.0))
    mujoco.mj_forward(m, d)
    step = sim.step(0)
    x = float(d.qpos[m.jnt_qposadr[m.joint("pelvis_x").id]])
    z = float(d.xpos[m.body("pelvis").id, 2]) - ground_height_below(m, d, x)
    assert z > 0.7 and float(d.xpos[m.body("pelvis").id, 2]) < 0.7  # above z0 over the slope, below it in world z
    assert step.terms["pelvis_height"] == 0.0
