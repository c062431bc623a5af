"""The diagnostic probes of the learner benchmarks: they must read what they claim to read."""

from __future__ import annotations

import torch
from known_task_diagnosis import feedback_gains
from learner_throughput import make_agent, make_batch, top_ops


def test_feedback_gains_recover_a_linear_policy() -> None:
    """A logit that is exactly state·g + g0 gives back g and g0."""
    g = torch.Generator().manual_seed(0)
    state = torch.randn(500, 4, generator=g) * torch.tensor([0.8, 0.4, 0.02, 0.3])
    true = torch.tensor([1.0, 1.6, 18.0, 2.8])
    gains = feedback_gains(state, state @ true - 0.5)
    torch.testing.assert_close(gains, torch.cat([true, torch.tensor([-0.5])]).double(), rtol=1e-6, atol=1e-6)


def test_top_ops_names_the_costliest_operators_of_a_real_update() -> None:
    """The tiny state agent's update: dense layers are among its costliest operators, shares in (0, 1]."""
    torch.manual_seed(0)
    agent = make_agent("state", "tiny", "fp32", "cpu", compile=False, fused_heads=False)
    ops = top_ops(agent, make_batch("state", 4, 10), 8)
    assert len(ops) == 8
    assert all(0 < share <= 1 for _, _, share in ops) and sum(share for _, _, share in ops) <= 1 + 1e-9
    assert [t for _, t, _ in ops] == sorted((t for _, t, _ in ops), reverse=True)
    assert {"mm", "addmm"} & {name for name, _, _ in ops}, ops
