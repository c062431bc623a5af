"""The diagnostic probes of the learner benchmarks: they must read what they claim to read."""

from __future__ import annotations

import gymnasium as gym
import pytest
import torch
from behavior_true_dynamics import cartpole_step, terminated
from known_task_diagnosis import feedback_gains
from learner_throughput import make_agent, make_batch, top_ops


def test_feedback_gains_recover_a_linear_policy() -> None:
    """A logit that is exactly state·g + g0 gives back g and g0."""
    g = torch.Generator().manual_seed(0)
    state = torch.randn(500, 4, generator=g) * torch.tensor([0.8, 0.4, 0.02, 0.3])
    true = torch.tensor([1.0, 1.6, 18.0, 2.8])
    gains = feedback_gains(state, state @ true - 0.5)
    torch.testing.assert_close(gains, torch.cat([true, torch.tensor([-0.5])]).double(), rtol=1e-6, atol=1e-6)


def test_top_ops_lists_the_operators_of_a_real_update_by_cost() -> None:
    """The tiny state agent's update, profiled: every operator listed once, costliest first, shares summing to
    1, the dense layers among them; ``n`` caps the list."""
    torch.manual_seed(0)
    agent = make_agent("state", "tiny", "fp32", "cpu", compile=False, fused_heads=False)
    batch = make_batch("state", 4, 10)
    ops = top_ops(agent, batch, 10**6)
    names = [name for name, _, _ in ops]
    assert len(names) == len(set(names)) > 10 and {"mm", "addmm"} <= set(names)
    assert [t for _, t, _ in ops] == sorted((t for _, t, _ in ops), reverse=True)
    assert sum(share for _, _, share in ops) == pytest.approx(1.0, abs=1e-9)
    assert len(top_ops(agent, batch, 3)) == 3


def test_true_dynamics_are_gymnasiums_cartpole() -> None:
    """The benchmark's CartPole steps like Gymnasium's, to float precision over a random episode, and ends when
    Gymnasium's does."""
    env = gym.make("CartPole-v1")
    obs, _ = env.reset(seed=3)
    state = torch.tensor(obs, dtype=torch.float64)[None]
    g = torch.Generator().manual_seed(3)
    for _ in range(500):
        push = int(torch.randint(2, (1,), generator=g))
        obs, _, term, _, _ = env.step(push)
        state = cartpole_step(state, torch.tensor([float(push)], dtype=torch.float64))
        torch.testing.assert_close(state[0].float(), torch.tensor(obs), rtol=1e-5, atol=1e-5)
        assert bool(terminated(state)[0]) == term
        if term:
            break
    assert term
