"""EmbodyEnv: TorchRL specs, energy integration, determinism, slopes, vectorised envs and the Gym adapter."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
import torch
from conftest import PAPER_PRESETS, PRESETS, preset
from torchrl.envs.utils import check_env_specs

from embody.envs.torchrl import make_env
from embody.sim.simulation import PhysicsError, Simulation

STATE = "observation={type: state}"


@pytest.mark.parametrize("name", PAPER_PRESETS)
@pytest.mark.parametrize("obs", ["pixels", "state"])
def test_check_env_specs(name: str, obs: str) -> None:
    env = make_env(preset(name, *([STATE] if obs == "state" else [])), seed=0)
    check_env_specs(env, seed=0)
    td = env.rollout(3)
    if obs == "pixels":
        assert td["pixels"].shape == (3, 1, 64, 64) and td["pixels"].dtype == torch.uint8
        assert td["pixels"].float().std() > 5  # a real image, not a blank frame
    assert set(td["next", "reward_terms"].keys()) == {"forward_velocity", "pelvis_height"}
    assert td["next", "diagnostics", "joint_angles"].shape == (3, 8)  # hip, knee, ankle, toe of each leg
    assert td["next", "diagnostics", "work_abs"].shape == (3, 6)
    diag = td["next", "diagnostics"]
    j = diag["joint_angles"]
    # The paper's gait angles: hip, knee, and the foot angle = ankle + toe joint, right leg then left.
    expected = torch.stack([j[:, 0], j[:, 1], j[:, 2] + j[:, 3], j[:, 4], j[:, 5], j[:, 6] + j[:, 7]], dim=1)
    assert torch.allclose(diag["angles"], expected)
    env.close()


def test_episode_is_500_steps_ending_by_truncation() -> None:
    env = make_env(preset("torque_walk", STATE, "control.reset_noise=0.0"), seed=1)
    td = env.rollout(1000, break_when_any_done=True)
    assert td.shape == (500,)
    assert td["next", "truncated"][-1].item() and not td["next", "terminated"].any()
    assert not td["next", "done"][:-1].any()


# The fall (a real one, to 0.4 m, not 2 cm under standing height) and the time limit: test_wiring_envs.py.


@pytest.mark.parametrize("omega", [2.0, -3.0])
def test_constant_torque_at_known_speed_integrates_to_the_work(omega: float) -> None:
    # A servo hip with the largest allowed rotor (100 kg·m²) and a 1 N·m torque keeps its speed: over one 50 ms
    # step neither the torque nor the leg's weight (< 5 N·m) changes ω by more than 0.2 %; in the air nothing else
    # loads it.
    recipe = preset(
        "torque_walk",
        STATE,
        "actuators.hip.armature=100",
        "actuators.hip.damping=0",
        "actuators.hip.levels=[1, 0.5, -0.5, -1]",
    )
    sim = Simulation(recipe)
    sim.reset()
    m, d = sim.model, sim.data
    d.qpos[m.jnt_qposadr[m.joint("pelvis_z").id]] += 0.5
    d.qvel[m.jnt_dofadr[m.joint("hip_r").id]] = omega
    mujoco.mj_forward(m, d)
    table = sim.composed.actions
    action = next(k for k, row in enumerate(table.rows()) if row["hip_r"] == 1)
    step = sim.step(action)
    hip = m.actuator("hip_r").id
    expected = 1.0 * abs(omega) * sim.control_dt
    assert step.diagnostics["work_abs"][hip] == pytest.approx(expected, rel=0.01)
    assert step.diagnostics["work_pos"][hip] == pytest.approx(expected if omega > 0 else 0.0, rel=0.01, abs=1e-9)


def test_same_seed_same_actions_bitwise_identical() -> None:
    recipe = preset("passive_walk")
    actions = np.random.default_rng(7).integers(24, size=200)
    runs = []
    for _ in range(2):
        sim = Simulation(recipe)
        sim.seed(3)
        frames, rewards = [sim.reset()], []
        for a in actions:
            out = sim.step(int(a))
            frames.append(out.observation)
            rewards.append(out.reward)
        runs.append((np.stack(frames), np.array(rewards)))
        sim.close()
    assert np.array_equal(runs[0][0], runs[1][0]) and np.array_equal(runs[0][1], runs[1][1])
    other = Simulation(recipe)
    other.seed(4)  # another seed gives other reset noise, so the same actions give other rewards
    other.reset()
    assert not np.array_equal([other.step(int(a)).reward for a in actions[:50]], runs[0][1][:50])


@pytest.mark.parametrize("angle", [-5.0, -3.0, 3.0])
def test_slopes_start_standing_on_the_surface(angle: float) -> None:
    sim = Simulation(preset("passive_walk", STATE, f"terrain.angle={angle}", "control.reset_noise=0"))
    sim.reset()
    m, d = sim.model, sim.data
    normal = np.array(sim.composed.terrain.normal())
    assert normal == pytest.approx([-math.sin(math.radians(angle)), 0, math.cos(math.radians(angle))])
    # Feet parallel to the slope, touching within a millimetre and not penetrating.
    sole = [m.geom(f"{g}_{side}").id for g in ("ankle", "toe") for side in "rl"]
    gaps = [mujoco.mj_geomDistance(m, d, g, m.geom("ground").id, 0.01, None) for g in sole]
    assert 0 <= min(gaps) < 1e-3
    assert max(gaps) < 1e-3  # flat on the slope: every sole capsule touches
    # On a slope the standing pose preloads the ankle springs, which rock the feet on the stiff ground: look at
    # the first substeps with foot contacts.
    for _ in range(20):
        mujoco.mj_step(m, d)
        feet = [i for i in range(d.ncon) if {d.contact.geom1[i], d.contact.geom2[i]} & set(sole)]
        if feet:
            break
    assert feet
    for i in feet:
        n = d.contact.frame[i][:3] * (1 if d.contact.geom1[i] == m.geom("ground").id else -1)
        assert math.degrees(math.atan2(-n[0], n[2])) == pytest.approx(angle, abs=0.1)
    # x is along the world horizontal, whatever the slope.
    assert tuple(m.jnt_axis[m.joint("pelvis_x").id]) == (1, 0, 0)
    step = sim.step(0)
    assert step.diagnostics["root"][0] == pytest.approx(d.qpos[m.jnt_qposadr[m.joint("pelvis_x").id]])


# Serial and parallel envs, transition by transition, and the Gym adapter against EmbodyEnv: test_wiring_envs.py.


def test_nan_is_reported_with_its_step() -> None:
    sim = Simulation(preset("passive_walk", STATE))
    sim.reset()
    sim.step(0)
    sim.data.qvel[:] = np.nan
    with pytest.raises(PhysicsError, match="control step 2"):
        sim.step(0)


def test_gym_adapter() -> None:
    import gymnasium

    from embody.envs import gymnasium as gym

    env = gym.make(PRESETS / "passive_run.yaml")
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert isinstance(env.action_space, gymnasium.spaces.Discrete) and env.action_space.n == 24
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert env.observation_space.contains(obs) and np.isfinite(reward)
    assert set(info["reward_terms"]) == {"forward_velocity", "pelvis_height"}
    assert env.render().shape[-1] == 3
    env.close()
