"""DreamerV2 behaviour learning: imagination, λ-returns, an actor with entropy (REINFORCE gradients, dynamics
backpropagation through the imagined rollout, or a mix), an MSE critic and its slow target copied every
``slow_critic_update`` updates; with ``repval_scale`` > 0 the critic is also fitted on the replayed sequences."""

from __future__ import annotations

import copy

import torch
from torch import Tensor, nn

from embody.agents.dreamerv2.config import DreamerV2Config
from embody.agents.dreamerv2.distributions import sample_onehot, sample_straight_through
from embody.agents.dreamerv2.heads import glorot_init, stacked_mlp
from embody.agents.dreamerv2.networks import mlp
from embody.agents.dreamerv2.precision import autocast
from embody.agents.dreamerv2.rssm import State
from embody.agents.dreamerv2.world_model import WorldModel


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
        self.actor = glorot_init(mlp(cfg.feat_size, actions, units, layers))
        self.critic = glorot_init(mlp(cfg.feat_size, 1, units, layers))
        self.slow_critic = copy.deepcopy(self.critic).requires_grad_(False)
        self.updates = 0
        self.register_buffer("return_scale", torch.zeros(()))  # 0: not yet measured (see return_norm)
        self.wm: WorldModel | None = None  # set by ``imagine`` (not a submodule); read by ``imagine_step``

    @property
    def backprop_dynamics(self) -> bool:
        """Whether the actor's gradient flows through the imagined rollout (``actor_grad_mix`` > 0)."""
        return self.cfg.actor_grad_mix > 0

    def imagine_step(self, feat: Tensor, h: Tensor, u_action: Tensor, u_state: Tensor) -> tuple[Tensor, ...]:
        """One imagined step from the state (h, z) with features ``feat`` = [h, z]: the actor's action (sampled
        with ``u_action`` (N, 1)), its log-prob and entropy (with actor gradients), and the prior's next state
        (sampled with ``u_state`` (N, S, 1)) → (next feat, next h, log-prob (N,), entropy (N,)). With
        ``actor_grad_mix`` > 0 the action and the state are straight-through samples and the actor's gradient
        flows through the dynamics; with 0 the dynamics run without gradients."""
        assert self.wm is not None
        rssm, dynamics = self.wm.rssm, self.backprop_dynamics
        with autocast(self.cfg.precision, h.device):
            logits = self.actor(feat).float()
        logp = torch.log_softmax(logits, -1)
        if dynamics:
            action = sample_straight_through(logits, u_action)
        else:
            action = sample_onehot(logp.detach().exp(), u_action)
        logp_action = (action.detach() * logp).sum(-1)
        entropy = -(logp.exp() * logp).sum(-1)
        grad = dynamics and torch.is_grad_enabled()
        with torch.set_grad_enabled(grad), autocast(self.cfg.precision, h.device):
            z = feat[:, rssm.deter :].reshape(-1, rssm.stoch, rssm.classes)
            h, prior = rssm.img_step(State(h, z), action)
            z = sample_straight_through(prior, u_state)  # without gradients, a plain one-hot sample
            h = h.float()
        return torch.cat([h, z.flatten(-2)], -1), h, logp_action, entropy

    def imagine(
        self, wm: WorldModel, start: State, u_action: Tensor | None = None, u_state: Tensor | None = None
    ) -> tuple[Tensor, Tensor, Tensor]:
        """Roll the prior forward H steps under the actor from N start states (dynamics without gradients),
        sampling with the uniform draws ``u_action`` (H, N, 1) and ``u_state`` (H, N, S, 1) (drawn if not given).

        Returns feats (H+1, N, F), the actions' log-probs (H, N) and entropies (H, N), both with actor gradients."""
        if self.wm is not wm:  # a plain reference: the world model's weights are not the behaviour's
            object.__setattr__(self, "wm", wm)
        if u_action is None or u_state is None:
            u_action, u_state = self.noise(start.h.shape[0], wm.rssm.stoch, start.h.device)
        h, feats, logps, ents = start.h, [start.feat()], [], []
        for t in range(self.cfg.horizon):
            feat, h, logp, ent = self.imagine_step(feats[-1], h, u_action[t], u_state[t])
            feats.append(feat), logps.append(logp), ents.append(ent)
        return torch.stack(feats), torch.stack(logps), torch.stack(ents)

    def noise(self, n: int, stoch: int, device: torch.device) -> tuple[Tensor, Tensor]:
        """Uniform draws for an imagined rollout of N starts: actions (H, N, 1), states (H, N, S, 1)."""
        h = self.cfg.horizon
        return torch.rand(h, n, 1, device=device), torch.rand(h, n, stoch, 1, device=device)

    def targets(self, wm: WorldModel, feats: Tensor) -> tuple[Tensor, Tensor, Tensor]:
        """r̂ and ĉ of feats[1:] and the slow critic's value of every feat, (H, N) (H, N) (H+1, N), with gradients
        to the feats only for dynamics backpropagation (``actor_grad_mix`` > 0). With ``fused_heads`` the three
        heads run as one stack over all H+1 feats."""
        grad = self.backprop_dynamics and torch.is_grad_enabled()
        with torch.set_grad_enabled(grad), autocast(self.cfg.precision, feats.device):
            if self.cfg.fused_heads:
                reward, disc, slow = stacked_mlp(feats, [wm.reward, wm.discount, self.slow_critic])
                reward, disc = reward[1:], disc[1:]
            else:
                reward, disc, slow = wm.reward(feats[1:]), wm.discount(feats[1:]), self.slow_critic(feats)
        return reward.squeeze(-1).float(), torch.sigmoid(disc.squeeze(-1).float()), slow.squeeze(-1).float()

    def loss(self, wm: WorldModel, start: State, is_terminal: Tensor) -> tuple[Tensor, Tensor, dict[str, Tensor]]:
        """Actor and critic losses from N detached start states → (actor loss, critic loss, metrics)."""
        object.__setattr__(self, "wm", wm)
        u_action, u_state = self.noise(start.h.shape[0], wm.rssm.stoch, start.h.device)
        return self.rollout_loss(start.h.detach(), start.z.detach(), is_terminal, u_action, u_state)

    def rollout_loss(
        self, h: Tensor, z: Tensor, is_terminal: Tensor, u_action: Tensor, u_state: Tensor
    ) -> tuple[Tensor, Tensor, dict[str, Tensor]]:
        """Imagination and both losses as one function of tensors, which ``compile_steps`` compiles whole."""
        assert self.wm is not None
        feats, logp, ent = self.imagine(self.wm, State(h, z), u_action, u_state)
        return self.objective(feats, logp, ent, is_terminal)

    def objective(
        self, feats: Tensor, logp: Tensor, ent: Tensor, is_terminal: Tensor
    ) -> tuple[Tensor, Tensor, dict[str, Tensor]]:
        """The losses of an imagined rollout (feats (H+1, N, F), log-probs and entropies (H, N)), with the world
        model's r̂ and ĉ and the slow critic's values (``targets``) → (actor loss, critic loss, metrics)."""
        assert self.wm is not None
        reward, cont, slow = self.targets(self.wm, feats)
        return self.losses(feats, reward, cont, slow, logp, ent, is_terminal)

    def losses(
        self,
        feats: Tensor,
        reward: Tensor,
        cont: Tensor,
        slow: Tensor,
        logp: Tensor,
        ent: Tensor,
        is_terminal: Tensor,
    ) -> tuple[Tensor, Tensor, dict[str, Tensor]]:
        """The losses of a rollout from its rewards and continuations (H, N) and slow values (H+1, N), whatever
        produced them (``benchmarks/diagnostics/behavior_true_dynamics.py`` gives CartPole's own):

        actor: −w_t·(ρ·R_t + (1 − ρ)·log π(a_t|s_t)·sg(R_t − v_slow(s_t)) + η·H[π(s_t)]) with ρ =
        ``actor_grad_mix`` (R_t's gradient flows back through the imagined dynamics), critic:
        w_t·½(v(s_t) − sg(R_t))², both averaged over (H, N); w_t = (1 − terminal(s_0))·Π_{i≤t} γ·ĉ(s_i) is the
        chance s_t is reached (no gradient)."""
        cfg = self.cfg
        mix = cfg.actor_grad_mix
        disc = cfg.discount * cont
        target = lambda_return(reward, slow[1:], disc, cfg.discount_lambda)
        with torch.no_grad():
            disc = disc.detach()
            alive0 = 1.0 - is_terminal.float()
            weight = alive0 * torch.cumprod(torch.cat([torch.ones_like(disc[:1]), disc[:-1]]), 0)
            scale = self._return_scale(target.detach()).clamp(min=1.0) if cfg.return_norm else 1.0
            advantage = (target.detach() - slow[:-1].detach()) / scale
        objective = (1 - mix) * logp * advantage + (mix * target / scale if self.backprop_dynamics else 0.0)
        actor_loss = -(weight * (objective + cfg.actor_entropy * ent)).mean()
        target = target.detach()
        with autocast(cfg.precision, feats.device):
            value = self.critic(feats[:-1].detach()).squeeze(-1).float()
        critic_loss = (weight * 0.5 * (value - target).pow(2)).mean()
        metrics = {
            "actor_loss": actor_loss,
            "critic_loss": critic_loss,
            "actor_entropy": ent.mean(),
            "imag_return": target.mean(),
            "imag_reward": reward.mean(),
        }
        return actor_loss, critic_loss, metrics

    def replay_value_loss(self, feat: Tensor, reward: Tensor, is_first: Tensor, terminal: Tensor) -> Tensor:
        """The critic's loss on replayed posterior states (B, T, F), detached, with the batch's (B, T) reward,
        is_first and is_terminal: ½(v(s_t) − R_t)² averaged over the rows that have a real next step in their
        episode, with the TD(λ) target R_t = r_{t+1} + γ(1 − term_{t+1})·((1 − λ)·v̄(s_{t+1}) + λ·R_{t+1}) (v̄ the
        slow critic; R = v̄ where a row has no next step)."""
        cfg = self.cfg
        with torch.no_grad(), autocast(cfg.precision, feat.device):
            slow = self.slow_critic(feat).squeeze(-1).float()
        has_next = ~is_first[:, 1:].bool()  # (B, T-1): row t's episode goes on to row t+1
        # A row without a next step gets R = v̄ through a zero discount and v̄ in the reward's place.
        reward = torch.where(has_next, reward[:, 1:], slow[:, :-1])
        disc = torch.where(has_next, cfg.discount * (1.0 - terminal[:, 1:].float()), 0.0)
        target = lambda_return(reward.t(), slow[:, 1:].t(), disc.t(), cfg.discount_lambda).t()
        valid = has_next & ~terminal[:, :-1].bool()
        with autocast(cfg.precision, feat.device):
            value = self.critic(feat[:, :-1]).squeeze(-1).float()
        return (valid * 0.5 * (value - target).pow(2)).sum() / valid.sum().clamp(min=1)

    def _return_scale(self, target: Tensor) -> Tensor:
        """Update and return the EMA of the imagined returns' 5-95 % range (the first batch sets it)."""
        lo, hi = torch.quantile(target.flatten(), torch.tensor([0.05, 0.95], device=target.device))
        scale = torch.where(self.return_scale > 0, 0.99 * self.return_scale + 0.01 * (hi - lo), hi - lo)
        self.return_scale.copy_(scale)
        return scale

    def step_slow_critic(self) -> None:
        """Count one update; copy the critic into the slow critic every ``slow_critic_update``."""
        self.updates += 1
        if self.updates % self.cfg.slow_critic_update == 0:
            self.slow_critic.load_state_dict(self.critic.state_dict())
