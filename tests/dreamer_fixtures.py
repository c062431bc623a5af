"""Shared helpers for the DreamerV2 tests: small configs, fake specs and replay batches from real rollouts."""

from __future__ import annotations

import torch
from torchrl.data import Composite, OneHot, Unbounded, UnboundedDiscrete

from embody.agents.dreamerv2 import DreamerV2Agent, DreamerV2Config
from embody.training.replay import Replay

# Tiny nets are dominated by per-op overhead; extra threads only contend on a shared 2-core machine (7x slower).
torch.set_num_threads(1)

SMALL = {
    "size": "tiny",
    "deter": 32,
    "hidden": 32,
    "stoch": 8,
    "classes": 8,
    "mlp_units": 32,
    "cnn_depth": 4,
    "batch_size": 4,
    "batch_length": 12,
    "horizon": 5,
    "precision": "fp32",
    "compile": False,
}


def config(**over: object) -> DreamerV2Config:
    """A very small DreamerV2 config (fast on a CPU) with overrides."""
    return DreamerV2Config(**{**SMALL, **over})


def specs(pixels: bool, actions: int = 3) -> tuple[Composite, OneHot]:
    """Observation and one-hot action specs like EmbodyEnv's (pixels) or a state-vector env's."""
    if pixels:
        obs = Composite(pixels=UnboundedDiscrete(shape=(1, 64, 64), dtype=torch.uint8))
    else:
        obs = Composite(observation=Unbounded(shape=(5,), dtype=torch.float32))
    return obs, OneHot(actions)


def synthetic_replay(
    pixels: bool, actions: int = 3, episodes: int = 8, length: int = 30, seed: int = 0, slice_len: int | None = None
) -> Replay:
    """A replay buffer of structured fake episodes: the observation drifts with the action, reward follows it."""
    g = torch.Generator().manual_seed(seed)
    key = "pixels" if pixels else "observation"
    replay = Replay(10_000, key, actions, slice_len=slice_len or int(SMALL["batch_length"]))
    for _ in range(episodes):
        a = torch.randint(actions, (length,), generator=g)
        a[0] = 0
        pos = torch.cumsum(a.float() - 1.0, 0) / 5.0
        if pixels:
            cols = ((pos * 8).long() % 64).clamp(0, 63)
            obs = torch.zeros(length, 1, 64, 64, dtype=torch.uint8)
            obs[torch.arange(length), 0, :, cols] = 255
        else:
            obs = torch.stack([pos, pos.sin(), pos.cos(), a.float(), torch.ones(length)], -1)
        reward = a.float() - 1.0
        reward[0] = 0
        first = torch.arange(length) == 0
        terminal = torch.arange(length) == length - 1
        replay.add(obs, a, reward, first, terminal)
    return replay


def agent(pixels: bool = False, seed: int = 0, **over: object) -> DreamerV2Agent:
    """A seeded small agent."""
    torch.manual_seed(seed)
    obs, act = specs(pixels)
    return DreamerV2Agent(config(**over), obs, act)
