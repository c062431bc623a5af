"""One episode of a TorchRL env under an agent, recorded for the replay buffer, metrics.csv and the npz file.

The EmbodyEnv extras (``("reward_terms", name)`` and ``("diagnostics", key)`` in each step's output) are
recorded when present and simply absent otherwise, so plain Gym envs work.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch
from torch import Tensor
from torchrl.envs.utils import step_mdp


@dataclass
class Episode:
    """A finished episode: T actions and rewards, T+1 observations (the reset one first)."""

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

    def replay_rows(self) -> tuple[Tensor, Tensor, Tensor, Tensor, Tensor]:
        """(obs, action before, reward on arrival, is_first, is_terminal), each T+1 rows, DreamerV2's layout."""
        n = self.length + 1
        is_first = torch.zeros(n, dtype=torch.bool)
        is_first[0] = True
        is_terminal = torch.zeros(n, dtype=torch.bool)
        is_terminal[-1] = self.terminated  # a time-limit truncation is not terminal: the critic bootstraps
        return (
            torch.stack(self.obs),
            torch.tensor([0] + self.actions, dtype=torch.long),
            torch.tensor([0.0] + self.rewards, dtype=torch.float32),
            is_first,
            is_terminal,
        )

    def term_sums(self) -> dict[str, float]:
        """Per reward term, its sum over the episode."""
        return {name: float(np.sum(values)) for name, values in self.terms.items()}

    def summary(self) -> dict[str, float | str]:
        """energy_kj, positive_work_kj and distance, or '' where the env gives no such diagnostics."""
        out: dict[str, float | str] = {"energy_kj": "", "positive_work_kj": "", "distance": ""}
        if "work_abs" in self.diags:
            out["energy_kj"] = float(np.sum(self.diags["work_abs"])) / 1000.0
        if "work_pos" in self.diags:
            out["positive_work_kj"] = float(np.sum(self.diags["work_pos"])) / 1000.0
        if "root" in self.diags and self.diags["root"]:
            out["distance"] = float(self.diags["root"][-1][0] - self.diags["root"][0][0])
        return out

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


def run_episode(
    env: Any, agent: Any, obs_key: str, explore: bool = True, on_step: Callable[[], None] | None = None
) -> Episode:
    """Reset ``env``, act with ``agent.act`` until done, and call ``on_step()`` after every env step."""
    ep = Episode()
    td = env.reset()
    agent.reset()
    ep.obs.append(td[obs_key].clone())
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
        ep.terminated = bool(nxt.get("terminated", nxt["done"]).any())
        td = step_mdp(td)
        if on_step is not None:
            on_step()
        if done:
            return ep
