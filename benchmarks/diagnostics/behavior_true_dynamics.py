"""Open question, when the agent's defaults change: does the behaviour learner alone learn CartPole's true dynamics?

DreamerV2's actor and critic are trained in imagination on CartPole-v1's own equations of motion instead of a
learned world model (the evidence behind the critic's learning rate and slow-target period, docs/agent.md).

It separates what the behaviour learner can do from what the world model gives it. Everything but the model
is the known-task check's: the shipped actor, critic, slow critic, λ-returns, losses and optimisers
(``Behavior.losses``, ``DreamerV2Config`` with ``--agent`` overrides), 40 random prefill episodes, then
updates at ``TrainConfig().train_ratio`` from batch × length start states drawn from every state visited so far.
The imagined rollouts step CartPole's Euler equations, with reward 1 and continuation 0 past its limits. The
actor and critic read the state scaled by its limits rather than a world model's features.

Prints per seed the mean return per 2,000 env steps, the last-10-episode mean, the policy fitted as linear
feedback (``embody.analysis.policy.feedback_gains``) and the critic against Monte-Carlo discounted returns of the
same policy from the same states.

    python benchmarks/diagnostics/behavior_true_dynamics.py [--seeds 0,1] [--steps 20000] [--agent KEY=VALUE ...]
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

import torch
import yaml
from torch import Tensor

from embody.analysis.policy import feedback_gains

# Gymnasium's CartPole-v1: gravity, cart and pole masses, half the pole's length, push force, time step.
GRAVITY, M_CART, M_POLE, HALF_LENGTH, FORCE, TAU = 9.8, 1.0, 0.1, 0.5, 10.0, 0.02
X_LIMIT, THETA_LIMIT, MAX_STEPS = 2.4, 12 * 2 * math.pi / 360, 500
SCALE = torch.tensor([X_LIMIT, 1.0, THETA_LIMIT, 1.0])  # what the actor and critic read: state / SCALE


def cartpole_step(state: Tensor, push_right: Tensor) -> Tensor:
    """CartPole-v1's Euler step of (N, 4) states [x, ẋ, θ, θ̇] under ``push_right`` (N,) in [0, 1] (1: push
    right; fractional values, as a straight-through action gives them, scale the force and carry gradients)."""
    x, x_dot, theta, theta_dot = state.unbind(-1)
    force = FORCE * (2 * push_right - 1)
    cos, sin = torch.cos(theta), torch.sin(theta)
    total = M_CART + M_POLE
    temp = (force + M_POLE * HALF_LENGTH * theta_dot**2 * sin) / total
    theta_acc = (GRAVITY * sin - cos * temp) / (HALF_LENGTH * (4 / 3 - M_POLE * cos**2 / total))
    x_acc = temp - M_POLE * HALF_LENGTH * theta_acc * cos / total
    return torch.stack([x + TAU * x_dot, x_dot + TAU * x_acc, theta + TAU * theta_dot, theta_dot + TAU * theta_acc], -1)


def terminated(state: Tensor) -> Tensor:
    """CartPole-v1's end: the cart off the track or the pole fallen."""
    return (state[..., 0].abs() > X_LIMIT) | (state[..., 2].abs() > THETA_LIMIT)


def imagine(behavior: Any, start: Tensor, horizon: int) -> tuple[Tensor, Tensor, Tensor]:
    """Roll the true dynamics forward under the actor → states (H+1, N, 4), log-probs and entropies (H, N);
    with ``actor_grad_mix`` > 0 the actions are straight-through samples and the states carry their gradient."""
    from embody.agents.dreamerv2.distributions import sample_straight_through

    states, logps, ents = [start], [], []
    for _ in range(horizon):
        logits = behavior.actor(states[-1] / SCALE)
        logp = torch.log_softmax(logits, -1)
        action = sample_straight_through(logits if behavior.backprop_dynamics else logits.detach())
        logps.append((action.detach() * logp).sum(-1))
        ents.append(-(logp.exp() * logp).sum(-1))
        states.append(cartpole_step(states[-1], action[:, 1]))
    return torch.stack(states), torch.stack(logps), torch.stack(ents)


def monte_carlo(behavior: Any, start: Tensor, discount: float) -> Tensor:
    """The policy's discounted return from each start state (N, 4), sampled once over 500 true steps."""
    from embody.agents.dreamerv2.distributions import sample_onehot

    state, alive, ret = start.clone(), torch.ones(len(start)), torch.zeros(len(start))
    for k in range(MAX_STEPS):
        action = sample_onehot(torch.softmax(behavior.actor(state / SCALE), -1))
        state = cartpole_step(state, action[:, 1])
        ret += alive * discount**k  # the reward of every step, the last one included
        alive = alive * (~terminated(state)).float()
    return ret


def run(seed: int, steps: int, overrides: dict[str, Any]) -> str:
    """Train one seed; return its summary line."""
    from embody.agents.dreamerv2 import DreamerV2Config
    from embody.agents.dreamerv2.behavior import Behavior
    from embody.training.config import TrainConfig

    torch.manual_seed(seed)
    # deter + stoch·classes = 4: the heads' input is CartPole's state, not a world model's feature.
    cfg = DreamerV2Config(**{"size": "tiny", **overrides, "deter": 2, "stoch": 1, "classes": 2})
    train = TrainConfig()
    behavior = Behavior(cfg, 2)
    opts = [
        (module, torch.optim.AdamW(module.parameters(), lr=lr, eps=cfg.adam_eps, weight_decay=cfg.weight_decay))
        for module, lr in ((behavior.actor, cfg.actor_lr), (behavior.critic, cfg.critic_lr))
    ]
    starts = int(cfg.batch_size) * int(cfg.batch_length)
    visited: list[Tensor] = []
    episodes: list[tuple[int, int]] = []  # (env step at its end, return)
    state, length, due = (torch.rand(1, 4) - 0.5) * 0.1, 0, 0.0
    for step in range(steps):
        prefill = len(episodes) < train.prefill_episodes
        with torch.no_grad():
            probs = torch.full((1, 2), 0.5) if prefill else torch.softmax(behavior.actor(state / SCALE), -1)
            push = torch.multinomial(probs, 1)[:, 0].float()
        visited.append(state[0])
        state, length = cartpole_step(state, push), length + 1
        if bool(terminated(state).any()) or length == MAX_STEPS:
            episodes.append((step, length))
            state, length = (torch.rand(1, 4) - 0.5) * 0.1, 0
        due += 0.0 if prefill else train.train_ratio / starts
        while due >= 1:
            due -= 1
            pool = torch.stack(visited)
            feats, logp, ent = imagine(behavior, pool[torch.randint(len(pool), (starts,))], int(cfg.horizon))
            reward = torch.ones(feats.shape[0] - 1, starts)
            cont = (~terminated(feats[1:])).float()
            slow = behavior.slow_critic(feats / SCALE).squeeze(-1)
            actor_loss, critic_loss, _ = behavior.losses(
                feats / SCALE, reward, cont, slow, logp, ent, torch.zeros(starts, dtype=torch.bool)
            )
            for _, opt in opts:
                opt.zero_grad(set_to_none=True)
            (actor_loss + critic_loss).backward(inputs=[p for m, _ in opts for p in m.parameters()])
            for module, opt in opts:
                torch.nn.utils.clip_grad_norm_(module.parameters(), cfg.grad_clip)
                opt.step()
            behavior.step_slow_critic()
    return summary(seed, steps, behavior, cfg.discount, episodes, torch.stack(visited))


def summary(
    seed: int, steps: int, behavior: Any, discount: float, episodes: list[tuple[int, int]], visited: Tensor
) -> str:
    """Curve per 2,000 steps, last-10 mean, feedback gains and the critic against Monte-Carlo returns."""
    curve = []
    for lo in range(0, steps, 2000):
        rets = [r for s, r in episodes if lo <= s < lo + 2000]
        curve.append(f"{sum(rets) / len(rets):.0f}" if rets else "-")
    last = [r for _, r in episodes[-10:]]
    late = visited[len(visited) // 2 :]
    with torch.no_grad():
        logits = behavior.actor(late / SCALE)
        gains = feedback_gains(late, logits[:, 1] - logits[:, 0])
        probe = late[torch.randint(len(late), (512,))]
        value = behavior.critic(probe / SCALE).squeeze(-1)
        mc = monte_carlo(behavior, probe, discount)
    err = value - mc
    corr = float(torch.corrcoef(torch.stack([value, mc]))[0, 1])
    return (
        f"seed {seed}: mean return per 2k steps {' '.join(curve)} | last-10 mean {sum(last) / len(last):.1f}"
        f" | gains x {gains[0]:+.1f} ẋ {gains[1]:+.1f} θ {gains[2]:+.1f} θ̇ {gains[3]:+.1f} | critic"
        f" {value.mean():.1f} vs Monte Carlo {mc.mean():.1f} (rmse {err.pow(2).mean().sqrt():.1f},"
        f" corr {corr:.2f})"
    )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", default="0,1")
    ap.add_argument("--steps", type=int, default=20_000)
    ap.add_argument("--agent", action="append", default=[], metavar="KEY=VALUE")
    args = ap.parse_args()
    torch.set_num_threads(1)
    overrides = {k: yaml.safe_load(v) for k, v in (kv.split("=", 1) for kv in args.agent)}
    for seed in (int(s) for s in args.seeds.split(",")):
        print(run(seed, args.steps, overrides), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
