"""telescopic_biped: its declared parts, its joints' conventions, the leg spring's sag from hand arithmetic, and
its recipe run by the core through the contract alone.

The recipe tests need the package installed (`pip install -e plugins/embody-telescopic`), so that embody finds
it through its entry point like any third-party plugin.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest
from embody_telescopic import TelescopicBiped, TelescopicBipedConfig

import embody

RECIPE = Path(__file__).resolve().parents[1] / "recipes" / "telescopic_walk.yaml"
G = 9.81


def body_model(config: TelescopicBipedConfig | None = None):
    """The body alone in a spec (no ground), compiled; returns the body, its parts, model and data."""
    body = TelescopicBiped(config or TelescopicBipedConfig())
    spec = mujoco.MjSpec()
    parts = body.build(spec)
    model = spec.compile()
    return body, parts, model, mujoco.MjData(model)


def test_declared_parts_name_real_elements_of_the_right_kind() -> None:
    _, parts, model, _ = body_model()
    assert parts.root == "torso" and (parts.root_x, parts.root_z) == ("torso_x", "torso_z")
    assert parts.joints == ("hip", "leg") and parts.angles == {"hip": ("hip",)}
    kinds = {"hip": mujoco.mjtJoint.mjJNT_HINGE, "leg": mujoco.mjtJoint.mjJNT_SLIDE}
    for side in embody.SIDES:
        for joint, kind in kinds.items():
            assert model.joint(parts.mounts.get(side, joint)).type[0] == kind
        (foot,) = parts.feet[side]
        assert model.geom(foot).type[0] == mujoco.mjtGeom.mjGEOM_SPHERE
    for name in (parts.root_x, parts.root_z):
        assert model.joint(name).type[0] == mujoco.mjtJoint.mjJNT_SLIDE
    assert model.body(parts.root).id == model.body(model.joint(parts.root_x).bodyid[0]).id
    assert parts.mounts.names() == ["foot", "hip", "leg"]
    # Nothing of the paper's biped exists here, so a core that looked those names up would fail on this body.
    names = {model.body(i).name for i in range(model.nbody)} | {model.joint(i).name for i in range(model.njnt)}
    assert not names & {"pelvis", "pelvis_x", "pelvis_z", "ankle_r", "knee_r", "toe_r", "sole_r"}


def test_hip_flexion_swings_the_foot_forward_and_leg_extension_lengthens_it() -> None:
    _, parts, model, data = body_model()
    c = TelescopicBipedConfig()
    hip, foot = model.joint("hip_r"), model.geom("foot_r").id
    data.qpos[hip.qposadr[0]] = 0.3
    data.qpos[model.joint("leg_r").qposadr[0]] = 0.04
    mujoco.mj_kinematics(model, data)
    length = c.thigh.length + c.shank.length + 0.04
    offset = data.geom_xpos[foot] - data.xanchor[hip.id]
    np.testing.assert_allclose(offset[[0, 2]], [length * np.sin(0.3), -length * np.cos(0.3)], atol=1e-12)


@pytest.fixture(scope="module")
def sim():
    """The body's recipe, found through the installed entry point, with state observations."""
    from embody.recipe import load
    from embody.sim.simulation import Simulation

    simulation = Simulation(load(RECIPE, ["observation={type: state}", "control.reset_noise=0"]))
    yield simulation
    simulation.close()


def test_the_core_stands_it_on_its_feet(sim) -> None:
    """compose lowers the torso until the ball feet touch: torso z = standing height, feet just on the ground."""
    model, data = sim.model, sim.data
    sim.reset()
    c = TelescopicBipedConfig()
    assert data.xpos[model.body("torso").id, 2] == pytest.approx(
        c.thigh.length + c.shank.length + c.foot_radius, abs=2e-4
    )
    for side in embody.SIDES:
        assert data.geom_xpos[model.geom(f"foot_{side}").id, 2] == pytest.approx(c.foot_radius, abs=2e-4)


def test_standing_still_the_spring_sags_by_the_weight_above_it(sim) -> None:
    """No thrust and no hip torque: each leg spring carries half the torso and one thigh, δ = −(m_t/2 + m_th)·g/k."""
    model, data = sim.model, sim.data
    sim.reset()
    data.ctrl[:] = 0.0
    for _ in range(3000):  # 3 s; the leg's bounce decays in ~0.2 s
        mujoco.mj_step(model, data)
    c = TelescopicBipedConfig()
    sag = -(c.torso_mass / 2 + c.thigh.mass) * G / 3000.0
    for side in embody.SIDES:
        assert data.qpos[model.joint(f"leg_{side}").qposadr[0]] == pytest.approx(sag, rel=1e-2)
    assert abs(data.qpos[model.joint("torso_x").qposadr[0]]) < 1e-6  # symmetric: it does not tip


def test_recipe_actions_and_diagnostics_follow_the_contract(sim) -> None:
    model = sim.model
    assert len(sim.composed.actions) == 4 * 2
    thrust = {row["thrust_r"] + 1j * row["thrust_l"] for row in sim.composed.actions.rows()}
    assert thrust == {120 + 0j, 120j}  # antiphase: one leg pushes at a time
    for side in embody.SIDES:
        actuator = model.actuator(f"thrust_{side}")
        assert actuator.trnid[0] == model.joint(f"leg_{side}").id
        assert model.dof_armature[model.joint(f"leg_{side}").dofadr[0]] == pytest.approx(0.1)
        assert model.jnt_stiffness[model.joint(f"leg_{side}").id] == pytest.approx(3000.0)
    shapes = sim.diagnostic_shapes()
    assert shapes["joint_angles"] == 4 and shapes["angles"] == 2 and shapes["work_abs"] == 4
    sim.seed(1)
    sim.reset()
    rng = np.random.default_rng(1)
    lengths, touched = [], np.zeros(2, dtype=bool)
    for _ in range(300):
        step = sim.step(int(rng.integers(sim.num_actions)))
        touched |= step.diagnostics["contacts"]
        assert np.isfinite(step.observation).all() and step.observation.shape == sim.observation_shape()
        joints = step.diagnostics["joint_angles"]
        assert joints[0] == sim.data.qpos[model.joint("hip_r").qposadr[0]]
        assert joints[1] == sim.data.qpos[model.joint("leg_r").qposadr[0]]
        lengths.append(joints[1])
    assert -0.16 < min(lengths) < max(lengths) < 0.06  # the slide stays within its travel (and moved)
    assert max(lengths) - min(lengths) > 0.01
    assert touched.all()  # the declared feet are what the contact diagnostic sees
