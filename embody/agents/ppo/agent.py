"""PPO on TorchRL's parts: ``ClipPPOLoss`` and ``GAE`` over an MLP actor (a categorical over the action table)
and an MLP critic, each on its own encoder: the state vector as it is, or camera pixels through DreamerV2's
convolutional encoder.

The loop hands ``update`` the last ``rollout + 1`` replay rows every ``rollout`` env steps (``Agent.rollout``).
The policy has not changed since it collected them, so the behaviour log-probabilities are the current policy's
before the update, and the replay's checkpoint is all a resumed run needs to rebuild the same rollout.
"""

from __future__ import annotations

from typing import Any

import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictModule
from torch import Tensor, nn
from torchrl.modules import OneHotCategorical, ProbabilisticActor, ValueOperator
from torchrl.objectives import ClipPPOLoss
from torchrl.objectives.value import GAE

from embody.agents.base import Agent
from embody.agents.dreamerv2.networks import ConvEncoder
from embody.agents.ppo.config import PPOConfig
from embody.envs.keys import observation_key


def _mlp(inputs: int, outputs: int, cfg: PPOConfig, gain: float) -> nn.Sequential:
    """Tanh MLP with orthogonal weights, the output layer scaled by ``gain`` (CleanRL's initialisation)."""
    layers: list[nn.Module] = []
    for k in range(cfg.layers):
        layers += [nn.Linear(inputs if k == 0 else cfg.hidden, cfg.hidden), nn.Tanh()]
    layers.append(nn.Linear(cfg.hidden, outputs))
    for layer in layers:
        if isinstance(layer, nn.Linear):
            nn.init.orthogonal_(layer.weight, gain if layer is layers[-1] else 2**0.5)
            nn.init.zeros_(layer.bias)
    return nn.Sequential(*layers)


class Encoder(nn.Module):
    """A state vector unchanged, or (C, 64, 64) uint8 pixels scaled to [-0.5, 0.5] and convolved; with or
    without a leading batch dimension."""

    def __init__(self, shape: tuple[int, ...], depth: int) -> None:
        super().__init__()
        self.ndim = len(shape)
        self.conv = ConvEncoder(shape[0], depth) if self.ndim == 3 else None
        self.out_size = self.conv.out_size if self.conv is not None else shape[0]

    def forward(self, obs: Tensor) -> Tensor:
        if self.conv is None:
            return obs
        batched = obs.reshape(-1, *obs.shape[obs.dim() - self.ndim :])
        return self.conv(batched / 255.0 - 0.5).reshape(*obs.shape[: obs.dim() - self.ndim], -1)


def _net(shape: tuple[int, ...], outputs: int, cfg: PPOConfig, gain: float) -> nn.Sequential:
    encoder = Encoder(shape, cfg.cnn_depth)
    return nn.Sequential(encoder, _mlp(encoder.out_size, outputs, cfg, gain))


def transitions(rows: TensorDict, obs_key: str) -> TensorDict:
    """PPO's (obs, action, reward, next obs, done, terminated) from T+1 consecutive replay rows in DreamerV2's
    layout (row k: the observation reached, the action taken before it, the reward on arriving). A step into a
    reset row crosses an episode boundary and is dropped; the step before it ends its episode (done), bootstrapped
    unless terminal (a time limit)."""
    obs, nxt = rows[obs_key][:-1].float(), rows[obs_key][1:].float()
    first = rows["is_first"][1:].reshape(-1)
    done = torch.cat([first[1:], torch.zeros(1, dtype=torch.bool)]) | rows["is_terminal"][1:].reshape(-1)
    td = TensorDict(
        {
            "observation": obs,
            "action": rows["action"][1:],
            ("next", "observation"): nxt,
            ("next", "reward"): rows["reward"][1:].reshape(-1, 1),
            ("next", "done"): done.reshape(-1, 1),
            ("next", "terminated"): rows["is_terminal"][1:].reshape(-1, 1),
        },
        batch_size=[obs.shape[0]],
    )
    return td[~first]


class PPOAgent(Agent):
    """Clipped PPO with GAE on state vectors or pixels; one-hot actions over the recipe's action table."""

    sequence_shape = None  # it learns from its own rollouts, not from replayed slices

    def __init__(self, cfg: PPOConfig, observation_spec: Any, action_spec: Any, device: str = "cpu") -> None:
        if getattr(action_spec, "domain", None) != "discrete" or len(action_spec.shape) != 1:
            raise ValueError(f"PPO needs a one-hot discrete action spec, got {action_spec}")
        self.obs_key = observation_key(observation_spec)
        shape = tuple(observation_spec[self.obs_key].shape)
        if len(shape) not in (1, 3):
            raise ValueError(f"PPO takes state vectors or (C, H, W) pixels; got observations of shape {shape}")
        self.cfg, self.device, self.rollout = cfg, torch.device(device), cfg.rollout
        self.num_actions = int(action_spec.shape[-1])
        actor_net = TensorDictModule(_net(shape, self.num_actions, cfg, 0.01), ["observation"], ["logits"])
        self.actor = ProbabilisticActor(
            actor_net,
            in_keys=["logits"],
            out_keys=["action"],
            distribution_class=OneHotCategorical,
            return_log_prob=True,
        ).to(self.device)
        self.critic = ValueOperator(_net(shape, 1, cfg, 1.0), in_keys=["observation"]).to(self.device)
        self.loss = ClipPPOLoss(
            self.actor,
            self.critic,
            clip_epsilon=cfg.clip,
            entropy_coeff=cfg.entropy,
            critic_coeff=cfg.value_scale,
            loss_critic_type="l2",
            normalize_advantage=True,
        )
        # No vmap over the critic: the convolutional encoder's channels-last layout is not supported inside it.
        self.advantage = GAE(gamma=cfg.discount, lmbda=cfg.gae_lambda, value_network=self.critic, deactivate_vmap=True)
        self.optim = torch.optim.Adam(self.loss.parameters(), lr=cfg.lr, eps=1e-5)

    def act(self, obs: Tensor, explore: bool = True) -> Tensor:
        """A one-hot action (A,) for one observation: sampled, or the most likely one when greedy."""
        with torch.no_grad():
            logits = self.actor.module[0](TensorDict({"observation": obs.float().to(self.device)}))["logits"]
        idx = torch.distributions.Categorical(logits=logits).sample() if explore else logits.argmax(-1)
        return nn.functional.one_hot(idx, self.num_actions).float().cpu()

    def update(self, batch: Any) -> dict[str, Any]:
        """Epochs of minibatch steps on one rollout: ``batch`` is its T+1 replay rows (see ``transitions``)."""
        td = transitions(batch, self.obs_key).to(self.device)
        td["action"] = nn.functional.one_hot(td["action"].long().reshape(-1), self.num_actions).float()
        with torch.no_grad():  # the behaviour policy is the current one: it collected the rollout
            td[self.loss.tensor_keys.sample_log_prob] = self.actor.get_dist(td).log_prob(td["action"])
            self.advantage(td)
        n, totals = td.shape[0], {"loss_objective": 0.0, "loss_critic": 0.0, "loss_entropy": 0.0}
        steps = 0
        for _ in range(self.cfg.epochs):
            for idx in torch.randperm(n, device=self.device).split(self.cfg.minibatch):
                losses = self.loss(td[idx])
                total = losses["loss_objective"] + losses["loss_critic"] + losses["loss_entropy"]
                self.optim.zero_grad(set_to_none=True)
                total.backward()
                nn.utils.clip_grad_norm_(self.loss.parameters(), self.cfg.grad_clip)
                self.optim.step()
                for key in totals:
                    totals[key] += float(losses[key].detach())
                steps += 1
        return {f"ppo/{k}": v / steps for k, v in totals.items()}

    def state_dict(self) -> dict[str, Any]:
        """Networks and optimiser."""
        return {"loss": self.loss.state_dict(), "optim": self.optim.state_dict()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore what ``state_dict`` returned."""
        self.loss.load_state_dict(state["loss"])
        self.optim.load_state_dict(state["optim"])


def make_ppo(config: PPOConfig, observation_spec: Any, action_spec: Any, device: Any = "cpu") -> PPOAgent:
    """Registry factory for the ``ppo`` agent type."""
    return PPOAgent(config, observation_spec, action_spec, device)
