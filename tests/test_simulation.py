"""The simulation step's outputs against MuJoCo read directly: pixel observations and renders from the tracking
camera, foot contacts, what the reward terms are handed, the reset (noise, components), substeps and the
divergence error.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from conftest import preset

from embody.errors import PhysicsError
from embody.sim import simulation as simulation_module
from embody.sim.simulation import Simulation

STATE = "observation={type: state}"


def _walk(sim: Simulation, steps: int, seed: int = 1):
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        yield sim.step(int(rng.integers(sim.num_actions)))


def _frame(sim: Simulation, height: int, width: int) -> np.ndarray:
    """What the tracking camera sees of the current data, from a renderer of our own."""
    with mujoco.Renderer(sim.model, height, width) as r:
        r.update_scene(sim.data, camera="tracking")
        return r.render()


# ---------------------------------------------------------------- pixels and renders


@pytest.mark.parametrize("grayscale", [False, True])
def test_pixel_observation_is_the_tracking_cameras_frame(grayscale: bool) -> None:
    obs_cfg = f"observation={{type: pixels, width: 48, height: 32, grayscale: {str(grayscale).lower()}}}"
    sim = Simulation(preset("passive_walk", obs_cfg))
    assert sim.observation_shape() == ((1 if grayscale else 3), 32, 48)
    sim.seed(0)
    frames = [sim.reset()] + [s.observation for s in _walk(sim, 3)]
    rgb = _frame(sim, 32, 48).astype(np.float64)
    last = frames[-1]
    assert last.shape == sim.observation_shape() and last.dtype == np.uint8
    if grayscale:
        luma = np.floor(rgb @ np.array([0.299, 0.587, 0.114]) + 0.5)  # ITU-R BT.601, rounded
        diff = np.abs(last[0].astype(np.float64) - luma)
        assert diff.max() <= 1 and (diff > 0).mean() < 0.01  # float32 vs float64 rounding only
    else:
        np.testing.assert_array_equal(last, rgb.transpose(2, 0, 1))
        assert last.flags.c_contiguous
    assert not np.array_equal(frames[0], frames[-1])  # the robot moved in the picture


def test_the_camera_rig_follows_the_pelvis_over_the_ground() -> None:
    sim = Simulation(preset("passive_walk", "observation={type: pixels, width: 16, height: 16}", "terrain.angle=4"))
    m, d = sim.model, sim.data
    rig = m.body_mocapid[m.body("camera_rig").id]
    sim.reset()
    for step in _walk(sim, 5):
        x = step.diagnostics["root"][0]
        ground = sim.composed.terrain.height(x)
        assert ground != 0.0  # on a slope
        np.testing.assert_allclose(d.mocap_pos[rig], [x, 0.0, ground + sim.parts.standing_height])
        np.testing.assert_allclose(d.xpos[m.body("camera_rig").id], d.mocap_pos[rig])  # kinematics ran


def test_render_is_the_tracking_camera_at_any_size() -> None:
    sim = Simulation(preset("passive_walk", STATE))
    sim.reset()
    list(_walk(sim, 2))
    frame = sim.render()
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    np.testing.assert_array_equal(frame, _frame(sim, 240, 320))
    small = sim.render(40, 24)
    assert small.shape == (24, 40, 3)
    np.testing.assert_array_equal(small, _frame(sim, 24, 40))
    m = sim.model
    rig = m.body_mocapid[m.body("camera_rig").id]
    x = sim.data.qpos[m.jnt_qposadr[m.joint(sim.parts.root_x).id]]
    assert sim.data.mocap_pos[rig][0] == pytest.approx(x)  # render moved the rig, a state observation does not
    sim.close()


# ---------------------------------------------------------------- foot contacts


def _contacts_by_name(sim: Simulation) -> np.ndarray:
    m, d = sim.model, sim.data
    ground = sim.composed.terrain.ground
    found = np.zeros(2, dtype=bool)
    for c in d.contact[: d.ncon]:
        names = {m.geom(c.geom1).name, m.geom(c.geom2).name}
        if ground in names:
            for k, side in enumerate(("r", "l")):
                found[k] |= bool(names & set(sim.parts.feet[side]))
    return found


def test_contacts_are_the_feet_touching_the_ground() -> None:
    sim = Simulation(preset("passive_walk", STATE))
    sim.seed(0)
    sim.reset()
    seen, others = [], set()
    feet = {"ground", *sim.parts.feet["r"], *sim.parts.feet["l"]}
    for step in _walk(sim, 200):
        c = step.diagnostics["contacts"]
        assert c.dtype == bool and c.shape == (2,)
        np.testing.assert_array_equal(c, _contacts_by_name(sim))
        seen.append(tuple(c))
        d = sim.data
        others |= {sim.model.geom(g).name for c in d.contact[: d.ncon] for g in (c.geom1, c.geom2)} - feet
    assert {(True, False), (False, True), (True, True)} <= set(seen)  # each foot alone, and both
    assert others  # the random walk falls: other geoms touch too, and are not feet


def test_no_contact_in_the_air() -> None:
    sim = Simulation(preset("passive_walk", STATE))
    m, d = sim.model, sim.data
    sim.reset()
    d.qpos[m.jnt_qposadr[m.joint("pelvis_z").id]] += 1.0
    step = sim.step(0)
    assert d.ncon == 0 and step.diagnostics["contacts"].tolist() == [False, False]


def test_contacts_do_not_depend_on_the_order_of_a_pairs_geoms() -> None:
    # MuJoCo lists the ground first here; a contact counts whichever of its two geoms is the ground.
    sim = Simulation(preset("passive_walk", STATE))
    m, d = sim.model, sim.data
    sim.seed(0)
    sim.reset()
    feet = {s: [m.geom(g).id for g in sim.parts.feet[s]] for s in "rl"}
    seen = set()
    for step in _walk(sim, 60):
        n = d.ncon
        g1, g2 = d.contact.geom1[:n].copy(), d.contact.geom2[:n].copy()
        d.contact.geom1[:n], d.contact.geom2[:n] = g2, g1
        np.testing.assert_array_equal(sim._contacts(), step.diagnostics["contacts"])
        seen.add(tuple(step.diagnostics["contacts"]))
        if n:  # a foot against another part of the body, either way round, is not a foot on the ground
            d.contact.geom1[:n], d.contact.geom2[:n] = feet["r"][0], m.geom("femur_l").id
            assert sim._contacts().tolist() == [False, False]
            d.contact.geom1[:n], d.contact.geom2[:n] = m.geom("tibia_r").id, feet["l"][0]
            assert sim._contacts().tolist() == [False, False]
    assert {(True, False), (False, True)} <= seen


# ---------------------------------------------------------------- what the reward terms are handed


def test_the_reward_terms_get_the_simulated_state(monkeypatch) -> None:
    seen = []
    real = simulation_module.weighted_sum
    monkeypatch.setattr(
        simulation_module, "weighted_sum", lambda terms, state: seen.append(state) or real(terms, state)
    )
    sim = Simulation(preset("torque_walk", STATE))
    m, d = sim.model, sim.data
    qx = m.jnt_qposadr[m.joint("pelvis_x").id]
    sim.reset()
    rng = np.random.default_rng(3)
    for _ in range(5):
        x0 = float(d.qpos[qx])
        step = sim.step(int(rng.integers(sim.num_actions)))
        state = seen[-1]
        x, z = step.diagnostics["root"][:2]
        assert state.x == float(d.qpos[qx]) == x and state.z == z
        assert state.xdot == pytest.approx((x - x0) / 0.05, rel=1e-12)
        assert state.work == pytest.approx(float(step.diagnostics["work_abs"].sum()), rel=1e-12)
        assert state.work > 0.0
    assert len(seen) == 5


# ---------------------------------------------------------------- reset


def test_reset_noise_is_uniform_per_joint_from_the_seeded_rng() -> None:
    sim = Simulation(preset("passive_walk", STATE, "control.reset_noise=0.05"))
    m, d = sim.model, sim.data
    joints = np.array([m.jnt_qposadr[m.joint(sim.parts.mounts.get(s, k)).id] for s in "rl" for k in sim.parts.joints])
    m.key_qpos[0, joints] += 0.1  # a bent standing pose: the noise is added to it, not put in its place
    mujoco.mj_resetDataKeyframe(m, d, 0)
    stand = d.qpos.copy()
    sim.seed(5)
    sim.reset()
    expected = np.random.default_rng(5).uniform(-0.05, 0.05, size=joints.size)
    np.testing.assert_allclose(d.qpos[joints] - stand[joints], expected, atol=1e-12)
    others = np.setdiff1d(np.arange(m.nq), joints)
    np.testing.assert_array_equal(d.qpos[others], stand[others])
    quiet = Simulation(preset("passive_walk", STATE, "control.reset_noise=0"))
    quiet.model.key_qpos[0, joints] += 0.1
    quiet.reset()
    np.testing.assert_array_equal(quiet.data.qpos, stand)


def test_components_reset_with_the_model_and_data_before_the_observation() -> None:
    sim = Simulation(preset("passive_walk", STATE, "control.reset_noise=0"))
    m = sim.model
    knee = m.jnt_qposadr[m.joint("knee_r").id]
    calls = []

    class Bend:
        def on_reset(self, model, data) -> None:
            calls.append((model, data))
            data.qpos[knee] = 0.4

    sim.composed.components.append(Bend())
    obs = sim.reset()
    assert len(calls) == 1 and calls[0][0] is sim.model and calls[0][1] is sim.data
    assert obs[knee - 1] == pytest.approx(0.4)  # the state observation drops qpos[0]
    shank = m.jnt_bodyid[m.joint("knee_r").id]
    sim2 = Simulation(preset("passive_walk", STATE, "control.reset_noise=0"))
    sim2.reset()
    assert not np.allclose(sim.data.xmat[shank], sim2.data.xmat[shank])  # forward kinematics ran


# ---------------------------------------------------------------- substeps and divergence


def test_one_substep_when_the_control_step_is_the_physics_step() -> None:
    sim = Simulation(preset("passive_walk", STATE, "control.dt=0.0005"))
    assert sim.substeps == 1
    assert Simulation(preset("passive_walk", STATE, "control.dt=0.002")).substeps == 4
    sim.reset()
    t0 = sim.data.time
    sim.step(0)
    assert sim.data.time - t0 == pytest.approx(0.0005)


def test_divergence_is_a_physics_error_naming_the_step_and_the_cause() -> None:
    sim = Simulation(preset("passive_walk", STATE))
    m, d = sim.model, sim.data
    sim.reset()
    sim.step(0)
    d.qpos[m.jnt_qposadr[m.joint("knee_r").id]] = np.nan
    with pytest.raises(PhysicsError) as info:
        sim.step(0)
    assert str(info.value) == f"physics diverged at control step 2 of the episode (t = {d.time:.3f} s): mjWARN_BADQPOS"
    # A NaN that MuJoCo has not flagged (yet) is caught too.
    sim.reset()
    sim.step(0)
    d.qpos[0] = np.nan
    with pytest.raises(PhysicsError) as info:
        sim._check_physics()
    assert str(info.value) == f"physics diverged at control step 1 of the episode (t = {d.time:.3f} s): NaN in qpos"
    sim.reset()
    for w in (mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQVEL):
        d.warning[w].number = 1  # as MuJoCo counts them; the step reads them after stepping
    with pytest.raises(PhysicsError) as info:
        sim.step(0)
    assert (
        str(info.value) == f"physics diverged at control step 1 of the episode (t = {d.time:.3f} s): "
        "mjWARN_BADQACC, mjWARN_BADQVEL"
    )
