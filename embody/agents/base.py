"""What the training loop and the evaluation may ask of every agent."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from torch import Tensor


class Agent(ABC):
    """An agent acts on observations and learns from replayed batches.

    `capabilities` names the optional methods an agent has, so the evaluation asks instead of probing:
    "openloop" means `openloop(obs, prev_action, context)` returns real and imagined observations.
    """

    capabilities: frozenset[str] = frozenset()
    sequence_shape: tuple[int, int] | None = (
        None  # (batch size, sequence length) of `update` batches; None: no learning from replayed slices
    )
    # An on-policy agent's rollout length n: every n env steps the loop calls `update` with the last n + 1
    # replay rows, in order, instead of replayed slices, and skips the random prefill; None: not on-policy.
    rollout: int | None = None

    def resolved(self) -> dict[str, Any]:
        """Settings this agent chose when it was built, from the machine or the observations (its ``auto``
        values); the run's meta.json records them, since the resolved recipe keeps what the user wrote."""
        return {}

    def reset(self) -> None:  # noqa: B027 (a no-op default: a policy without recurrent state keeps it)
        """Start a new episode (clear any recurrent state)."""

    @abstractmethod
    def act(self, obs: Tensor, explore: bool = True) -> Tensor:
        """A one-hot action for one observation."""

    @abstractmethod
    def update(self, batch: Any) -> dict[str, Any]:
        """One learning step on a replayed (B, T) batch; returns its metrics as numbers or 0-d tensors (the
        loop sums them where they are and reads them once per log interval, so no update waits on the host)."""

    @abstractmethod
    def state_dict(self) -> dict[str, Any]:
        """Everything a checkpoint must hold to resume this agent exactly."""

    @abstractmethod
    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore what `state_dict` returned."""
