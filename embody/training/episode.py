"""One episode of a TorchRL env under an agent, step by step: each step's replay row as it happens, and the
record that metrics.csv and the npz file read once it ends.

The EmbodyEnv extras (``("reward_terms", name)`` and ``("diagnostics", key)`` in each step's output) are
recorded when present and simply absent otherwise, so plain Gym envs work.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
import torch
from torch import Tensor
from torchrl.envs.utils import step_mdp


class Row(NamedTuple):
    """One replay row in DreamerV2's layout: the observation reached, the action index taken before it, the
    reward received on arriving, whether it follows a reset, and whether it is terminal."""

    obs: Tensor
    action: int
    reward: float
    is_first: bool
    is_terminal: bool

    def batch(self) -> tuple[Tensor, Tensor, Tensor, Tensor, Tensor]:
        """The row as five one-row tensors, the layout of ``Replay.add``."""
        return (
            self.obs.unsqueeze(0),
            torch.tensor([self.action]),
            torch.tensor([self.reward]),
            torch.tensor([self.is_first]),
            torch.tensor([self.is_terminal]),
        )


@dataclass
class Episode:
    """An episode so far: T actions and rewards, T+1 observations (the reset one first)."""

    obs: list[Tensor] = field(default_factory=list)
    actions: list[int] = field(default_factory=list)
    rewards: list[float] = field(default_factory=list)
    terminated: bool = False
    terms: dict[str, list[float]] = field(default_factory=dict)
    diags: dict[str, list[np.ndarray]] = field(default_factory=dict)

    @property
    def length(self) -> int:
        """Number of env steps."""
        return len(self.actions)

    @property
    def total_return(self) -> float:
        """Undiscounted sum of rewards."""
        return float(sum(self.rewards))

    def observations(self) -> tuple[Tensor, Tensor]:
        """The T+1 observations stacked, and the action index taken before each (0 before the first)."""
        return torch.stack(self.obs), torch.tensor([0, *self.actions])

    def term_sums(self) -> dict[str, float]:
        """Per reward term, its sum over the episode."""
        return {name: float(np.sum(values)) for name, values in self.terms.items()}

    def arrays(self, dt: float) -> dict[str, np.ndarray]:
        """The npz content: diagnostics (T, ...), reward (T,), action (T,) index, reward_terms/<name>, dt."""
        out = {k: np.stack(v) for k, v in self.diags.items()}
        out["reward"] = np.asarray(self.rewards, dtype=np.float32)
        out["action"] = np.asarray(self.actions, dtype=np.int64)
        for name, values in self.terms.items():
            out[f"reward_terms/{name}"] = np.asarray(values, dtype=np.float32)
        out["dt"] = np.asarray(dt, dtype=np.float64)
        return out


def _leaves(td: Any, key: str) -> dict[str, Tensor]:
    sub = td.get(key, None)
    if sub is None:
        return {}
    return {str(k): v for k, v in sub.items()}


def play(env: Any, agent: Any, obs_key: str, ep: Episode, explore: bool = True) -> Iterator[Row]:
    """Reset ``env`` and act with ``agent.act`` until done, recording into ``ep`` and yielding each replay row
    as it happens: the reset row first, then one per env step."""
    td = env.reset()
    agent.reset()
    ep.obs.append(td[obs_key].clone())
    yield Row(ep.obs[-1], 0, 0.0, True, False)
    dtype = env.action_spec.dtype
    while True:
        action = agent.act(td[obs_key], explore)
        td["action"] = action.to(dtype)
        td = env.step(td)
        nxt = td["next"]
        ep.obs.append(nxt[obs_key].clone())
        ep.actions.append(int(action.argmax()))
        ep.rewards.append(float(nxt["reward"].sum()))
        for name, value in _leaves(nxt, "reward_terms").items():
            ep.terms.setdefault(name, []).append(float(value.sum()))
        for name, value in _leaves(nxt, "diagnostics").items():
            ep.diags.setdefault(name, []).append(value.detach().cpu().numpy().copy())
        done = bool(nxt["done"].any())
        # A time-limit truncation is not terminal: the critic bootstraps through it.
        ep.terminated = bool(nxt.get("terminated", nxt["done"]).any())
        td = step_mdp(td)
        yield Row(ep.obs[-1], ep.actions[-1], ep.rewards[-1], False, ep.terminated)
        if done:
            return


def run_episode(
    env: Any, agent: Any, obs_key: str, explore: bool = True, on_step: Callable[[], None] | None = None
) -> Episode:
    """A whole episode: ``play`` to the end, calling ``on_step()`` after every env step."""
    ep = Episode()
    for row in play(env, agent, obs_key, ep, explore):
        if on_step is not None and not row.is_first:
            on_step()
    return ep
