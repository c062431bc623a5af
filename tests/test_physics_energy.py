"""The damper diagnostic closes MuJoCo's energy balance: in the air, the change of mechanical energy over a
control step is the actuators' signed work minus what the joint and wire dampers dissipated."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from presets_sim import simulation

from embody.analysis.energy import damping_share


# Actions chosen so that no joint and no piston presses on its limit (a soft limit stores and returns energy):
# passive 9 is VAS 0/0, GAS 0/-400 and hip 18/-18.
@pytest.mark.parametrize("name,action", [("torque_walk", 0), ("torque_walk", 17), ("passive_walk", 9)])
def test_energy_change_is_actuator_work_minus_damping(name: str, action: int) -> None:
    sim = simulation(name)
    m, d = sim.model, sim.data
    m.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    sim.reset()
    d.qpos[m.jnt_qposadr[m.joint("pelvis_z").id]] += 0.5  # no ground contact: no contact work
    for side in "rl":  # bent knees, away from the straight knee's limit
        d.qpos[m.jnt_qposadr[m.joint(f"knee_{side}").id]] = 0.6
    d.qvel[m.jnt_dofadr[m.joint("hip_r").id]] = 2.0  # something for the dampers to slow
    mujoco.mj_forward(m, d)
    energy0 = float(d.energy.sum())
    step = sim.step(action)
    mujoco.mj_forward(m, d)
    signed = float(np.sum(2 * step.diagnostics["work_pos"] - step.diagnostics["work_abs"]))
    damped = step.diagnostics["damping_work"]
    assert d.ncon == 0 and damped.sum() > 0.05
    # Within 5 % of the energy moved: power is sampled at the start of each 0.5 ms substep, while the integrator
    # (implicit in the damping) moves the velocity within it.
    moved = abs(signed) + damped.sum()
    assert float(d.energy.sum()) - energy0 == pytest.approx(signed - damped.sum(), abs=0.05 * moved)
    if name == "torque_walk":
        assert damped[1] == 0.0  # no wires
    else:
        assert damped[1] > 0.0  # the stretched GAS wire's damper


def test_damping_share_is_damped_over_actuator_work() -> None:
    work = np.full((10, 6), 10.0)  # 600 J of |P|·dt
    damped = np.tile([30.0, 6.0], (10, 1))  # 300 J in joints, 60 J in wires
    share = damping_share(work, damped)
    assert (share.joint_kj, share.wire_kj) == pytest.approx((0.3, 0.06))
    assert (share.joint_share, share.wire_share) == pytest.approx((0.5, 0.1))
