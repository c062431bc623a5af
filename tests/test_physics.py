"""Physics of the composed models: the wire's spring law and the motors' inertia.

The ground contact, the signs and the wires have their own test_physics_*.py files.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from conftest import composed


def _standing(name: str) -> tuple[mujoco.MjModel, mujoco.MjData]:
    m = composed(name).model
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_forward(m, d)
    return m, d


@pytest.mark.parametrize("muscle,k", [("vas", 8000.0), ("gas", 3000.0)])
def test_wire_is_a_tension_only_spring(muscle: str, k: float) -> None:
    m, d = _standing("passive_walk")
    t = m.tendon(f"{muscle}_wire_r").id
    piston = m.jnt_qposadr[m.joint(f"{muscle}_piston_r").id]
    dof = m.jnt_dofadr[m.joint(f"{muscle}_piston_r").id]
    rest = m.tendon_lengthspring[t, 1]

    def spring_force() -> float:
        mujoco.mj_forward(m, d)
        jac = np.zeros((m.ntendon, m.nv))
        mujoco.mju_sparse2dense(jac, d.ten_J, m.ten_J_rownnz, m.ten_J_rowadr, m.ten_J_colind)
        return float(d.qfrc_spring[dof] / jac[t, dof])  # tendon force, MuJoCo sign: negative pulls

    # Slack: the knee flexes (GAS path shortens) or stays straight (VAS at its rest length): no force.
    d.qpos[m.jnt_qposadr[m.joint("knee_r").id]] = 0.6 if muscle == "gas" else 0.0
    assert spring_force() == pytest.approx(0.0, abs=1e-9)
    assert d.ten_length[t] <= rest + 1e-12
    # Stretched by d: force -k·d.
    d.qpos[m.jnt_qposadr[m.joint("knee_r").id]] = 0.0
    for retract in (0.01, 0.03):
        d.qpos[piston] = -retract
        mujoco.mj_forward(m, d)
        stretch = d.ten_length[t] - rest
        assert stretch > 0.9 * retract
        assert spring_force() == pytest.approx(-k * stretch, rel=1e-6)


def _hip_dof(m: mujoco.MjModel) -> int:
    return m.jnt_dofadr[m.joint("hip_r").id]


def test_hip_inertia_differs_by_the_armature() -> None:
    diag = {}
    for name in ("passive_walk", "torque_walk"):
        m, d = _standing(name)
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, full)
        diag[name] = full[_hip_dof(m), _hip_dof(m)]
    # The passive femur also carries its two 13 g pistons, at (0.045, 0.12) m (VAS) and (0.045, 0.2) m (GAS)
    # from the hip: 0.013 * (0.0164 + 0.0420) = 7.6e-4 kg·m².
    pistons = 0.013 * (0.045**2 + 0.12**2 + 0.045**2 + 0.2**2)
    assert diag["torque_walk"] - diag["passive_walk"] == pytest.approx(22.83 - 1.22e-2 - pistons, abs=1e-5)


def test_servo_hip_accelerates_far_less_under_the_same_torque() -> None:
    accel = {}
    for name in ("passive_walk", "torque_walk"):
        m, d = _standing(name)
        d.qpos[m.jnt_qposadr[m.joint("pelvis_z").id]] += 0.3  # in the air: only the legs' own dynamics
        d.qfrc_applied[_hip_dof(m)] = 18.0
        mujoco.mj_forward(m, d)
        accel[name] = abs(d.qacc[_hip_dof(m)])
    assert accel["passive_walk"] >= 50 * accel["torque_walk"]
