"""Physics of the composed models: the wire's spring law, motor inertia, and believable random-action episodes."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from conftest import PAPER_PRESETS, composed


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
    # The passive femur also carries its two 13 g pistons (about 1e-4 kg·m² about the hip).
    assert diag["torque_walk"] - diag["passive_walk"] == pytest.approx(22.83 - 1.22e-2, abs=5e-4)


def test_servo_hip_accelerates_far_less_under_the_same_torque() -> None:
    accel = {}
    for name in ("passive_walk", "torque_walk"):
        m, d = _standing(name)
        d.qpos[m.jnt_qposadr[m.joint("pelvis_z").id]] += 0.3  # in the air: only the legs' own dynamics
        d.qfrc_applied[_hip_dof(m)] = 18.0
        mujoco.mj_forward(m, d)
        accel[name] = abs(d.qacc[_hip_dof(m)])
    assert accel["passive_walk"] >= 50 * accel["torque_walk"]


def _piston_ids(m: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray]:
    joints = [j for j in range(m.njnt) if "piston" in m.joint(j).name]
    return np.array([m.jnt_qposadr[j] for j in joints], dtype=int), m.jnt_range[joints]


@pytest.mark.parametrize("name", PAPER_PRESETS)
def test_random_episodes_stay_believable(name: str) -> None:
    """10 episodes x 500 control steps of random levels: no NaN, no warning, and physically sane numbers."""
    c = composed(name)
    m = c.model
    d = mujoco.MjData(m)
    rng = np.random.default_rng(0)
    weight = float(m.body_subtreemass[0]) * -m.opt.gravity[2]
    piston_q, piston_range = _piston_ids(m)
    pelvis_geom = m.geom("pelvis").id
    pelvis_x = m.jnt_qposadr[m.joint("pelvis_x").id]
    substeps = round(0.05 / m.opt.timestep)
    worst_travel = worst_force = worst_pelvis = 0.0
    for _ in range(10):
        mujoco.mj_resetDataKeyframe(m, d, 0)
        for _ in range(500):
            d.ctrl[:] = c.actions.control(int(rng.integers(len(c.actions))))
            for _ in range(substeps):
                mujoco.mj_step(m, d)
                if piston_q.size:
                    q = d.qpos[piston_q]
                    worst_travel = max(
                        worst_travel,
                        float(np.max(piston_range[:, 0] - q)),
                        float(np.max(q - piston_range[:, 1])),
                    )
                n = d.ncon
                if n:
                    # Pyramidal cones: a contact's normal force is the sum of its facet forces.
                    adr, dim = d.contact.efc_address[:n], d.contact.dim[:n]
                    normal = np.array(
                        [d.efc_force[a : a + 2 * (k - 1)].sum() for a, k in zip(adr, dim, strict=True)]
                    )
                    worst_force = max(worst_force, float(normal.max()))
                    on_pelvis = (d.contact.geom1[:n] == pelvis_geom) | (d.contact.geom2[:n] == pelvis_geom)
                    if on_pelvis.any():
                        worst_pelvis = min(worst_pelvis, float(d.contact.dist[:n][on_pelvis].min()))
            assert np.isfinite(d.qpos).all()
        assert all(w.number == 0 for w in d.warning), [
            mujoco.mjtWarning(i).name for i, w in enumerate(d.warning) if w.number
        ]
        assert abs(d.qpos[pelvis_x]) < 50  # nothing was launched
    assert worst_travel < 0.005, f"a piston left its travel by {worst_travel * 1000:.1f} mm"
    assert worst_pelvis > -0.005, f"the pelvis sank {-worst_pelvis * 1000:.1f} mm into the ground"
    assert worst_force < 20 * weight, f"a contact force reached {worst_force / weight:.1f} x body weight"
