"""A seeded DreamerV2 agent over the paper's 24 actions and a random (B, T) batch in its update layout: what
the throughput benchmarks time when no env or replay is wanted."""

from __future__ import annotations

from typing import Any

import torch
from tensordict import TensorDict
from torchrl.data import Composite, OneHot, Unbounded, UnboundedDiscrete

from embody.agents.dreamerv2.agent import DreamerV2Agent
from embody.agents.dreamerv2.config import DreamerV2Config

ACTIONS, STATE_DIM = 24, 20  # the paper's flat action table; a state vector of the walkers' size


def make_batch(obs: str, B: int, T: int) -> TensorDict:
    """A random (B, T) batch in the agent's update layout (uint8 64×64 frames, or a state vector)."""
    g = torch.Generator().manual_seed(0)
    action = torch.nn.functional.one_hot(torch.randint(ACTIONS, (B, T), generator=g), ACTIONS).float()
    is_first = torch.zeros(B, T, 1, dtype=torch.bool)
    is_first[:, 0] = True
    if obs == "pixels":
        x = {"pixels": torch.randint(0, 256, (B, T, 1, 64, 64), dtype=torch.uint8, generator=g)}
    else:
        x = {"observation": torch.randn(B, T, STATE_DIM, generator=g)}
    return TensorDict(
        {
            **x,
            "action": action,
            "reward": torch.randn(B, T, 1, generator=g),
            "is_first": is_first,
            "is_terminal": torch.zeros(B, T, 1, dtype=torch.bool),
        },
        batch_size=[B, T],
    )


def make_agent(obs: str, size: str, precision: str, device: str, **over: Any) -> DreamerV2Agent:
    """A seeded agent of one configuration (``over``: any other DreamerV2Config field)."""
    torch.manual_seed(0)
    cfg = DreamerV2Config(size=size, precision=precision, **over)
    if obs == "pixels":
        spec = Composite(pixels=UnboundedDiscrete(shape=(1, 64, 64), dtype=torch.uint8))
    else:
        spec = Composite(observation=Unbounded(shape=(STATE_DIM,)))
    return DreamerV2Agent(cfg, spec, OneHot(ACTIONS), device)
