"""Wiring between the simulation and its front ends: a real fall ends an episode as terminated, a time limit as
truncated; serial and parallel TorchRL envs give the same transitions for the same seed; and the Gymnasium
adapter's transitions equal the TorchRL env's, step by step."""

from __future__ import annotations

import functools

import mujoco
import numpy as np
import pytest
import torch
from conftest import PRESETS, preset
from tensordict import TensorDict
from torchrl.envs import ParallelEnv, SerialEnv

from embody.envs import gymnasium as gym_adapter
from embody.envs.torchrl import EmbodyEnv, make_env
from embody.sim.simulation import Simulation

STATE = "observation={type: state}"
# m: the robot stands with its pelvis at 0.81 m; a held action folds it into a split at about 0.53 m
FALL_HEIGHT = 0.55


def _pelvis_height(sim: Simulation) -> float:
    """The pelvis' height above the ground plane under it, from the plane geom's frame."""
    m, d = sim.model, sim.data
    g = m.geom("ground").id
    x = float(d.qpos[m.jnt_qposadr[m.joint("pelvis_x").id]])
    p, n = d.geom_xpos[g], d.geom_xmat[g].reshape(3, 3)[:, 2]
    return float(d.xpos[m.body("pelvis").id, 2] - (p[2] - n[0] * (x - p[0]) / n[2]))


def test_a_real_fall_terminates_and_nothing_else_does() -> None:
    # Passive model, VAS +400 N, GAS 0, hip +24 N·m held: it folds into a split within half a second.
    recipe = preset("passive_walk", STATE, "control.terminate_on_fall=true", f"control.fall_height={FALL_HEIGHT}")
    sim = Simulation(recipe)
    sim.reset()
    assert _pelvis_height(sim) == pytest.approx(0.81, abs=0.01)
    heights = []
    for _ in range(40):
        step = sim.step(0)
        heights.append(_pelvis_height(sim))
        assert step.terminated == (heights[-1] < FALL_HEIGHT)
        assert not step.truncated
        if step.terminated:
            break
    assert step.terminated, f"never fell: lowest pelvis {min(heights):.3f} m"
    assert min(heights[:-1]) >= FALL_HEIGHT > heights[-1]
    assert step.terms["pelvis_height"] == -1.0  # and below z0 = 0.7 m the paper's r_h is −1


def test_a_time_limit_truncates_without_terminating() -> None:
    env = make_env(
        preset(
            "torque_walk",
            STATE,
            "control.episode_steps=30",
            "control.terminate_on_fall=true",
            "control.fall_height=0.3",
            "control.reset_noise=0",
        ),
        seed=0,
    )
    td = env.rollout(100, break_when_any_done=True)
    assert td.shape == (30,)
    nxt = td["next"]
    assert nxt["truncated"][-1].item() and nxt["done"][-1].item()
    assert not nxt["terminated"].any() and not nxt["truncated"][:-1].any() and not nxt["done"][:-1].any()
    assert (nxt["diagnostics", "root"][:, 1] > 0.3).all()  # it never fell below the threshold
    env.close()


def _fixed_policy(n_actions: int, seed: int):
    """A policy that plays a fixed, seeded action sequence (the same one for every worker at each step)."""
    actions = np.random.default_rng(seed).integers(n_actions, size=1000)
    t = [0]

    def policy(td: TensorDict) -> TensorDict:
        a = torch.nn.functional.one_hot(torch.tensor(int(actions[t[0]])), n_actions)
        td["action"] = a.expand(*td.batch_size, n_actions).clone()
        t[0] += 1
        return td

    return policy


def test_serial_and_parallel_envs_give_the_same_transitions() -> None:
    create = functools.partial(make_env, PRESETS / "passive_walk.yaml", [STATE, "control.episode_steps=15"])
    out = []
    for cls in (SerialEnv, ParallelEnv):
        vec = cls(2, create)
        vec.set_seed(11)
        out.append(vec.rollout(20, policy=_fixed_policy(24, 5), break_when_any_done=False))
        vec.close()
    serial, parallel = out
    assert serial.shape == parallel.shape == (2, 20)
    for key in (
        "observation",
        ("next", "observation"),
        ("next", "reward"),
        ("next", "done"),
        ("next", "terminated"),
        ("next", "truncated"),
        ("next", "diagnostics", "root"),
        ("next", "diagnostics", "work_abs"),
    ):
        assert torch.equal(serial[key], parallel[key]), key
    assert serial["next", "truncated"][:, 14].all()  # the time limit, then the automatic reset, in both
    # The workers are seeded apart: their reset noise, hence their first observations, differ.
    assert not torch.equal(serial["observation"][0, 0], serial["observation"][1, 0])


@pytest.mark.parametrize(
    "overrides",
    [
        ("control.episode_steps=12",),  # ends by truncation
        ("control.terminate_on_fall=true", f"control.fall_height={FALL_HEIGHT}"),  # ends by a fall
    ],
)
def test_gym_adapter_transitions_equal_the_torchrl_envs(overrides: tuple[str, ...]) -> None:
    recipe = preset("passive_walk", STATE, *overrides)
    actions = [0] * 3 + list(np.random.default_rng(2).integers(24, size=60))
    gym = gym_adapter.make(recipe)
    obs, _ = gym.reset(seed=9)
    env = EmbodyEnv(recipe, seed=9)
    td = env.reset()
    assert np.array_equal(td["observation"].numpy(), obs)
    for t, a in enumerate(actions):
        obs, reward, terminated, truncated, info = gym.step(a)
        td["action"] = torch.nn.functional.one_hot(torch.tensor(a), 24)
        nxt = env.step(td)["next"]
        assert np.array_equal(nxt["observation"].numpy(), obs), t
        assert nxt["reward"].item() == np.float32(reward)
        assert nxt["terminated"].item() == terminated and nxt["truncated"].item() == truncated
        for k, v in info["diagnostics"].items():
            assert np.array_equal(nxt["diagnostics", k].numpy(), v), (t, k)
        for k, v in info["reward_terms"].items():
            assert nxt["reward_terms", k].item() == np.float32(v), (t, k)
        if terminated or truncated:
            break
        td = nxt
    assert terminated or truncated, "the episode did not end"
    assert (truncated and t == 11) or (terminated and not truncated)
    gym.close()
    env.close()


def test_reset_noise_comes_from_the_seed() -> None:
    # The standing pose plus U(−noise, noise) per joint angle: same seed, same start; another seed, another.
    recipe = preset("passive_walk", STATE)
    starts = []
    for seed in (1, 1, 2):
        sim = Simulation(recipe)
        sim.seed(seed)
        starts.append(sim.reset())
    assert np.array_equal(starts[0], starts[1]) and not np.array_equal(starts[0], starts[2])
    m = sim.model
    mujoco.mj_resetDataKeyframe(m, sim.data, 0)
    noise = recipe.control.reset_noise
    assert 0 < np.abs(starts[2] - np.concatenate([sim.data.qpos[1:], sim.data.qvel])).max() <= noise
