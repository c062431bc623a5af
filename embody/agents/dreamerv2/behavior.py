"""DreamerV2 behaviour learning: imagination, λ-returns, a REINFORCE actor with entropy, an MSE critic and
its slow target copied every ``slow_critic_update`` updates."""

from __future__ import annotations

import copy

import torch
from torch import Tensor, nn

from embody.agents.dreamerv2.config import DreamerV2Config
from embody.agents.dreamerv2.world_model import (
    State,
    WorldModel,
    autocast,
    mlp,
    sample_onehot,
    sample_straight_through,
)


def lambda_return(reward: Tensor, next_value: Tensor, disc: Tensor, lam: float) -> Tensor:
    """TD(λ) targets over a horizon H, all (H, N), indexed by the transition s_t → s_{t+1}:

    ``reward[t]`` = r̂(s_{t+1}), ``disc[t]`` = γ·ĉ(s_{t+1}), ``next_value[t]`` = v(s_{t+1}); then
    R_t = reward[t] + disc[t]·((1 − λ)·next_value[t] + λ·R_{t+1}), bootstrapped with R_H = v(s_H)."""
    ret = next_value[-1]
    out = []
    for t in reversed(range(reward.shape[0])):
        ret = reward[t] + disc[t] * ((1 - lam) * next_value[t] + lam * ret)
        out.append(ret)
    return torch.stack(out[::-1])


class Behavior(nn.Module):
    """Actor (categorical over the one-hot actions), critic and slow critic, trained in imagination."""

    def __init__(self, cfg: DreamerV2Config, actions: int) -> None:
        super().__init__()
        self.cfg = cfg
        units, layers = int(cfg.mlp_units), int(cfg.mlp_layers)
        self.actor = mlp(cfg.feat_size, actions, units, layers)
        self.critic = mlp(cfg.feat_size, 1, units, layers)
        self.slow_critic = copy.deepcopy(self.critic).requires_grad_(False)
        self.updates = 0

    def policy(self, feat: Tensor, explore: bool) -> Tensor:
        """One-hot action from the actor: a sample when exploring, the mode otherwise."""
        with autocast(self.cfg.precision, feat.device):
            logits = self.actor(feat).float()
        if explore:
            return sample_onehot(torch.softmax(logits, -1))
        return nn.functional.one_hot(logits.argmax(-1), logits.shape[-1]).float()

    def imagine(self, wm: WorldModel, start: State) -> tuple[Tensor, Tensor, Tensor]:
        """Roll the prior forward H steps under the actor from N start states (dynamics without gradients).

        Returns feats (H+1, N, F), the actions' log-probs (H, N) and entropies (H, N), both with actor gradients."""
        cfg, dev = self.cfg, start.h.device
        state, feats, logps, ents = start, [start.feat()], [], []
        for _ in range(cfg.horizon):
            with autocast(cfg.precision, dev):
                logits = self.actor(feats[-1]).float()
            logp = torch.log_softmax(logits, -1)
            action = sample_onehot(logp.detach().exp())
            logps.append((action * logp).sum(-1))
            ents.append(-(logp.exp() * logp).sum(-1))
            with torch.no_grad(), autocast(cfg.precision, dev):
                h, prior = wm.rssm.img_step(state, action)
                state = State(h.float(), sample_straight_through(prior))
            feats.append(state.feat())
        return torch.stack(feats), torch.stack(logps), torch.stack(ents)

    def loss(self, wm: WorldModel, start: State, is_terminal: Tensor) -> tuple[Tensor, Tensor, dict[str, Tensor]]:
        """Actor and critic losses from N detached start states → (actor loss, critic loss, metrics).

        actor: −w_t·(log π(a_t|s_t)·sg(R_t − v_slow(s_t)) + η·H[π(s_t)]), critic: w_t·½(v(s_t) − sg(R_t))²,
        both averaged over (H, N); w_t = (1 − terminal(s_0))·Π_{i≤t} γ·ĉ(s_i) is the chance s_t is reached."""
        cfg, dev = self.cfg, start.h.device
        feats, logp, ent = self.imagine(wm, State(start.h.detach(), start.z.detach()))
        with torch.no_grad():
            with autocast(cfg.precision, dev):
                reward = wm.reward(feats[1:]).squeeze(-1).float()
                cont = torch.sigmoid(wm.discount(feats[1:]).squeeze(-1).float())
                slow = self.slow_critic(feats).squeeze(-1).float()
            disc = cfg.discount * cont
            target = lambda_return(reward, slow[1:], disc, cfg.discount_lambda)
            alive0 = 1.0 - is_terminal.float()
            weight = alive0 * torch.cumprod(torch.cat([torch.ones_like(disc[:1]), disc[:-1]]), 0)
            advantage = target - slow[:-1]
        actor_loss = -(weight * (logp * advantage + cfg.actor_entropy * ent)).mean()
        with autocast(cfg.precision, dev):
            value = self.critic(feats[:-1]).squeeze(-1).float()
        critic_loss = (weight * 0.5 * (value - target).pow(2)).mean()
        metrics = {"actor_loss": actor_loss, "critic_loss": critic_loss, "actor_entropy": ent.mean(),
                   "imag_return": target.mean(), "imag_reward": reward.mean()}  # fmt: skip
        return actor_loss, critic_loss, metrics

    def step_slow_critic(self) -> bool:
        """Count one update; copy the critic into the slow critic every ``slow_critic_update``. True on a copy."""
        self.updates += 1
        if self.updates % self.cfg.slow_critic_update == 0:
            self.slow_critic.load_state_dict(self.critic.state_dict())
            return True
        return False
