"""The DreamerV2 agent: a world model and a behaviour, their optimisers, a recurrent policy, and ``update``."""

from __future__ import annotations

from typing import Any

import torch
from tensordict import TensorDict
from torch import Tensor, nn

from embody.agents.base import Agent
from embody.agents.dreamerv2.behavior import Behavior
from embody.agents.dreamerv2.compile import compile_steps
from embody.agents.dreamerv2.config import DreamerV2Config
from embody.agents.dreamerv2.distributions import sample_onehot
from embody.agents.dreamerv2.openloop import openloop
from embody.agents.dreamerv2.precision import autocast, resolve_precision
from embody.agents.dreamerv2.rssm import State
from embody.agents.dreamerv2.world_model import WorldModel, resolve_kl_free
from embody.envs.keys import observation_key


def num_actions(action_spec: Any) -> int:
    """The number of discrete actions of a one-hot action spec."""
    if getattr(action_spec, "domain", None) != "discrete" or len(action_spec.shape) != 1:
        raise ValueError(f"DreamerV2 needs a one-hot discrete action spec, got {action_spec}")
    return int(action_spec.shape[-1])


class DreamerV2Agent(Agent):
    """DreamerV2 for a TorchRL env with a one-hot action and ``pixels`` or ``observation``.

    ``act`` steps the recurrent posterior once per env step; ``update`` trains on a (B, T) batch."""

    capabilities = frozenset({"openloop"})

    def __init__(
        self,
        cfg: DreamerV2Config,
        observation_spec: Any,
        action_spec: Any,
        device: str | torch.device = "cpu",
    ):
        self.device = torch.device(device)
        self.obs_key = observation_key(observation_spec)
        resolved = {
            "precision": resolve_precision(cfg.precision, self.device),
            "kl_free": resolve_kl_free(cfg.kl_free, self.obs_key),
        }
        self.cfg = cfg = cfg.model_copy(update=resolved)  # what ran, for checkpoints and logs
        self.num_actions = num_actions(action_spec)
        obs_shape = tuple(observation_spec[self.obs_key].shape)
        self.world_model = WorldModel(cfg, self.obs_key, obs_shape, self.num_actions).to(self.device)
        self.behavior = Behavior(cfg, self.num_actions).to(self.device)

        def adam(params: Any, lr: float) -> torch.optim.Optimizer:
            # fused: one kernel for all parameters instead of a loop of small ones
            return torch.optim.AdamW(params, lr=lr, eps=cfg.adam_eps, weight_decay=cfg.weight_decay, fused=True)

        self.model_opt = adam(self.world_model.parameters(), cfg.model_lr)
        self.actor_opt = adam(self.behavior.actor.parameters(), cfg.actor_lr)
        self.critic_opt = adam(self.behavior.critic.parameters(), cfg.critic_lr)
        self._state: State | None = None
        self._prev_action: Tensor | None = None
        if cfg.compile:
            compile_steps(self.world_model, self.behavior, self.device, cfg.compile_scope)

    @property
    def sequence_shape(self) -> tuple[int, int]:
        """(batch size, sequence length) of the batches ``update`` trains on."""
        return int(self.cfg.batch_size), int(self.cfg.batch_length)

    # ----- acting -----
    def reset(self) -> None:
        """Start a new episode: the next ``act`` begins from the zero state and a zero previous action."""
        self._state = self.world_model.rssm.initial(1, self.device)
        self._prev_action = torch.zeros(1, self.num_actions, device=self.device)

    @torch.no_grad()
    def act(self, obs: Tensor, explore: bool = True) -> Tensor:
        """One env step: fold ``obs`` into the posterior and return a one-hot action (A,) on the CPU."""
        if self._state is None:
            self.reset()
        assert self._state is not None and self._prev_action is not None
        wm = self.world_model
        # Training's precisions: encoder and actor under autocast, the recurrent step in float32 (``sequence_loss``).
        with autocast(self.cfg.precision, self.device):
            embed = wm.encode(obs.to(self.device).unsqueeze(0))
        state = wm.rssm.obs_step(self._state, self._prev_action, embed.float())
        with autocast(self.cfg.precision, self.device):
            logits = self.behavior.actor(state.feat()).float()
        self._state = state
        if explore:
            action = sample_onehot(torch.softmax(logits, -1))
        else:
            action = nn.functional.one_hot(logits.argmax(-1), self.num_actions).float()
        self._prev_action = action
        return action[0].cpu()  # the env lives on the CPU whatever the learner's device

    # ----- learning -----
    def _clip_step(self, loss: Tensor, parts: list[tuple[nn.Module, torch.optim.Optimizer]]) -> list[Tensor]:
        """One backward pass of ``loss``, then per (module, optimiser): clip its gradient norm and step.
        Returns the pre-clip norms (0-d tensors)."""
        for _, opt in parts:
            opt.zero_grad(set_to_none=True)
        # only these modules' gradients: dynamics backpropagation passes through the world model's weights
        loss.backward(inputs=[p for module, _ in parts for p in module.parameters()])
        norms = [nn.utils.clip_grad_norm_(module.parameters(), self.cfg.grad_clip).detach() for module, _ in parts]
        for _, opt in parts:
            opt.step()
        return norms

    def _update_world_model(self, batch: TensorDict) -> tuple[State, dict[str, Tensor]]:
        self.world_model.observe_statistics(batch[self.obs_key])
        wm_loss, post, metrics = self.world_model.loss(batch)
        (metrics["model_grad_norm"],) = self._clip_step(wm_loss, [(self.world_model, self.model_opt)])
        return post, metrics

    def update_world_model(self, batch: TensorDict) -> dict[str, Tensor]:
        """One world-model step only (no behaviour learning) → its scalar losses (0-d tensors on the device)."""
        _, metrics = self._update_world_model(batch.to(self.device))
        return {k: v.detach() for k, v in metrics.items()}

    def update(self, batch: TensorDict) -> dict[str, Tensor]:
        """One DreamerV2 update (world model, then actor and critic in imagination) → scalar losses as 0-d
        tensors on the device (no host sync; the caller reduces them when it logs).

        ``batch`` is (B, T) with the keys documented in ``world_model``; ``action`` is one-hot float."""
        batch = batch.to(self.device, non_blocking=True)
        if self.cfg.compile and self.device.type == "cuda":
            torch.compiler.cudagraph_mark_step_begin()  # a new iteration of the CUDA-graph tree
        post, metrics = self._update_world_model(batch)
        start = State(post.h.reshape(-1, post.h.shape[-1]), post.z.reshape(-1, *post.z.shape[-2:]))
        terminal = batch["is_terminal"].reshape(-1)
        actor_loss, critic_loss, bmetrics = self.behavior.loss(self.world_model, start, terminal)
        metrics.update(bmetrics)
        if self.cfg.repval_scale > 0:
            B, T = batch.batch_size
            rep = self.behavior.replay_value_loss(
                post.feat().detach(),
                batch["reward"].reshape(B, T).float(),
                batch["is_first"].reshape(B, T),
                batch["is_terminal"].reshape(B, T),
            )
            metrics["replay_value_loss"] = rep
            critic_loss = critic_loss + self.cfg.repval_scale * rep
        # The two losses share no parameters (imagined features and returns are detached from the critic, the
        # advantages from the actor), so one backward pass of their sum gives each its own gradient.
        metrics["actor_grad_norm"], metrics["critic_grad_norm"] = self._clip_step(
            actor_loss + critic_loss,
            [(self.behavior.actor, self.actor_opt), (self.behavior.critic, self.critic_opt)],
        )
        self.behavior.step_slow_critic()
        return {k: v.detach() for k, v in metrics.items()}

    # ----- checkpoints -----
    def openloop(self, obs: Tensor, prev_action: Tensor, context: int = 5) -> tuple[Tensor, Tensor]:
        """Real and imagined observations: `context` filtered steps, then imagination from the real actions."""
        return openloop(self.world_model, obs, prev_action, self.num_actions, context)

    def resolved(self) -> dict[str, Any]:
        return {"precision": self.cfg.precision, "kl_free": self.cfg.kl_free}

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to resume learning: modules, slow critic, optimisers and the update count."""
        return {
            "world_model": self.world_model.state_dict(),
            "behavior": self.behavior.state_dict(),
            "model_opt": self.model_opt.state_dict(),
            "actor_opt": self.actor_opt.state_dict(),
            "critic_opt": self.critic_opt.state_dict(),
            "updates": self.behavior.updates,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore what ``state_dict`` saved."""
        self.world_model.load_state_dict(state["world_model"])
        self.behavior.load_state_dict(state["behavior"])
        self.model_opt.load_state_dict(state["model_opt"])
        self.actor_opt.load_state_dict(state["actor_opt"])
        self.critic_opt.load_state_dict(state["critic_opt"])
        self.behavior.updates = int(state["updates"])


def make_dreamerv2(
    config: DreamerV2Config, observation_spec: Any, action_spec: Any, device: str | torch.device = "cpu"
) -> DreamerV2Agent:
    """Registry factory for the ``dreamerv2`` agent type."""
    return DreamerV2Agent(config, observation_spec, action_spec, device)
