"""The uniform random policy over a one-hot action spec: DreamerV2's prefill and the baseline."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal

from embody.agents.base import Agent
from embody.config import StrictModel

if TYPE_CHECKING:
    from torch import Tensor


class RandomConfig(StrictModel):
    """Random agent configuration (agent type ``random``); it has no hyperparameters."""

    type: Literal["random"] = "random"


class RandomAgent(Agent):
    """Draws each action uniformly from the ``n`` discrete actions, with torch's global RNG (so it is seeded)."""

    def __init__(self, action_spec: Any) -> None:
        if getattr(action_spec, "domain", None) != "discrete" or len(action_spec.shape) != 1:
            raise ValueError(f"the random agent needs a one-hot discrete action spec, got {action_spec}")
        self.num_actions = int(action_spec.shape[-1])

    sequence_shape = None  # it does not learn, so it needs no update batches

    def reset(self) -> None:
        """Nothing to reset: the policy has no state."""

    def act(self, obs: Tensor | None = None, explore: bool = True) -> Tensor:
        """A uniformly random one-hot action (A,)."""
        import torch  # here, so that registering this agent's config (embody validate) does not load torch

        idx = torch.randint(self.num_actions, ())
        return torch.nn.functional.one_hot(idx, self.num_actions).float()

    def update(self, batch: Any) -> dict[str, float]:
        """The random policy does not learn."""
        return {}

    def state_dict(self) -> dict[str, Any]:
        """No learned state."""
        return {}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """No learned state to restore."""


def make_random(config: RandomConfig, observation_spec: Any, action_spec: Any, device: Any = "cpu") -> RandomAgent:
    """Registry factory for the ``random`` agent type."""
    return RandomAgent(action_spec)
