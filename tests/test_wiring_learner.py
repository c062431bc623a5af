"""Wiring of the learner: env flags → episode → replay rows → world-model targets and RSSM resets; the full
world-model loss's KL split; the behaviour loss's targets, advantages and weights; the straight-through sample;
and a checkpoint → the next update.

Expected values are hand arithmetic written here (the balanced-KL gradients, λ-returns, binary cross entropy),
never the code under test's own numbers.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
import torch
from conftest import preset
from dreamer_fixtures import agent as make_agent
from dreamer_fixtures import config, synthetic_replay
from tensordict import TensorDict
from torch import nn

from embody.agents.dreamerv2.behavior import Behavior, lambda_return
from embody.agents.dreamerv2.distributions import sample_onehot, sample_straight_through
from embody.agents.dreamerv2.world_model import WorldModel
from embody.envs.torchrl import make_env
from embody.training.checkpoint import load_checkpoint, save_checkpoint
from embody.training.episode import Episode, play
from embody.training.replay import Replay

STATE = "observation={type: state}"


class Always:
    """An agent that plays one fixed action (0: the passive model tips over)."""

    def __init__(self, n: int, action: int = 0) -> None:
        self.onehot = torch.nn.functional.one_hot(torch.tensor(action), n)

    def reset(self) -> None:
        pass

    def act(self, obs: torch.Tensor, explore: bool = True) -> torch.Tensor:
        return self.onehot


class Played(SimpleNamespace):
    """An episode and the replay rows ``play`` yielded for it, stacked as ``Replay.add`` takes them."""

    def replay_rows(self) -> list[torch.Tensor]:
        return [torch.cat(column) for column in zip(*(row.batch() for row in self.rows), strict=True)]


def _episode(name: str, *overrides: str) -> Played:
    env = make_env(preset(name, STATE, "control.reset_noise=0", *overrides), seed=0)
    ep = Episode()
    rows = list(play(env, Always(24), "observation", ep))
    env.close()
    return Played(ep=ep, rows=rows, length=ep.length, rewards=ep.rewards, obs=ep.obs)


@pytest.fixture(scope="module")
def fell():
    return _episode("passive_walk", "control.terminate_on_fall=true", "control.fall_height=0.55")


@pytest.fixture(scope="module")
def timed_out():
    # The same model and action, stopped by the time limit at step 6, before the fall at step 8.
    return _episode(
        "passive_walk", "control.episode_steps=6", "control.terminate_on_fall=true", "control.fall_height=0.55"
    )


def test_replay_rows_carry_the_env_flags(fell, timed_out) -> None:
    for ep, terminal in ((fell, True), (timed_out, False)):
        obs, action, reward, is_first, is_terminal = ep.replay_rows()
        n = ep.length + 1
        assert obs.shape[0] == action.shape[0] == reward.shape[0] == n
        assert is_first.tolist() == [True] + [False] * (n - 1)
        assert is_terminal.tolist() == [False] * (n - 1) + [terminal]
        assert action.tolist() == [0] * n  # the action before each row; 0 on the reset row
        assert reward[0] == 0 and reward[1:].tolist() == pytest.approx(ep.rewards)
    assert 6 < fell.length < 40 and timed_out.length == 6


def _wm(obs_dim: int, **over: object) -> WorldModel:
    torch.manual_seed(0)
    return WorldModel(config(**over), "observation", (obs_dim,), 24)


def test_discount_target_is_one_minus_terminal(fell, timed_out) -> None:
    # Both episodes whole in one replay, sampled as slices of each episode's full length.
    logit = 2.0
    for ep, n_terminal in ((fell, 1), (timed_out, 0)):
        wm = _wm(ep.obs[0].shape[-1])
        last = wm.discount[-1]
        with torch.no_grad():
            last.weight.zero_()
            last.bias.fill_(logit)  # the discount head now says logit for every state
        replay = Replay(ep.length + 1, "observation", 24, slice_len=ep.length + 1)
        replay.add(*ep.replay_rows())
        batch = replay.sample(2)
        assert batch["is_terminal"].sum().item() == 2 * n_terminal
        _, _, metrics = wm.loss(batch)
        n = ep.length + 1
        p = 1 / (1 + math.exp(-logit))
        bce = ((n - n_terminal) * -math.log(p) + n_terminal * -math.log(1 - p)) / n  # target c = 1 − terminal
        assert metrics["discount_loss"].item() == pytest.approx(bce, rel=1e-5)


def test_is_first_resets_the_recurrent_state(fell, timed_out) -> None:
    # Two episodes back to back in one sequence: at the second one's first row, the posterior is the one a fresh
    # start gives, whatever came before.
    wm = _wm(fell.obs[0].shape[-1])
    rows = [torch.cat(parts) for parts in zip(fell.replay_rows(), timed_out.replay_rows(), strict=True)]
    obs, action, reward, is_first, is_terminal = rows
    k = fell.length + 1
    onehot = torch.nn.functional.one_hot(action, 24).float()
    with torch.no_grad():
        embed = wm.encode(obs.unsqueeze(0))
        post, post_logits, prior_logits = wm.rssm.observe(embed, onehot.unsqueeze(0), is_first.unsqueeze(0))
        fresh, fresh_post, fresh_prior = wm.rssm.observe(embed[:, k:], onehot[None, k:], is_first[None, k:])
        # ...and without the flag, the history leaks in.
        leak, leak_post, _ = wm.rssm.observe(embed, onehot.unsqueeze(0), torch.zeros_like(is_first)[None])
    assert is_first[k]
    assert torch.equal(post.h[0, k], fresh.h[0, 0])
    assert torch.allclose(post_logits[0, k], fresh_post[0, 0]) and torch.allclose(prior_logits[0, k], fresh_prior[0, 0])
    assert not torch.allclose(leak.h[0, k], fresh.h[0, 0])


# ---------------------------------------------------------------- world-model loss: the KL's gradient split


def _kl_grads(q_logits: np.ndarray, p_logits: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """d KL(q‖p)/d p_logits and d KL(q‖p)/d q_logits per categorical, by hand (softmax over the last axis)."""
    q = np.exp(q_logits - q_logits.max(-1, keepdims=True))
    q /= q.sum(-1, keepdims=True)
    p = np.exp(p_logits - p_logits.max(-1, keepdims=True))
    p /= p.sum(-1, keepdims=True)
    d_p = p - q
    log_ratio = np.log(q) - np.log(p)
    d_q = q * (log_ratio - (q * log_ratio).sum(-1, keepdims=True))
    return d_p, d_q


def _captured_logits(wm: WorldModel) -> tuple[list, list]:
    priors, posts = [], []

    def keep(store):
        def hook(module, args, out):
            out.retain_grad()
            store.append(out)

        return hook

    wm.rssm.prior_net.register_forward_hook(keep(priors))
    wm.rssm.post_out.register_forward_hook(keep(posts))
    return priors, posts


def _fixed_batch() -> TensorDict:
    replay = synthetic_replay(False, actions=24, episodes=4, length=30)
    torch.manual_seed(3)
    batch = replay.sample(3)
    batch["is_first"][:] = True  # every row starts afresh: step t's posterior then feeds no later step's KL
    return batch


@pytest.mark.parametrize("heads", ["full", "kl_only"])
def test_world_model_loss_gives_the_prior_08_and_the_posterior_02_of_the_kl(heads: str) -> None:
    scales = {} if heads == "full" else {"image_scale": 0.0, "reward_scale": 0.0, "discount_scale": 0.0}
    torch.manual_seed(0)
    wm = WorldModel(config(kl_balance=0.8, kl_free=0.0, kl_scale=0.5, **scales), "observation", (5,), 24)
    priors, posts = _captured_logits(wm)
    batch = _fixed_batch()
    loss, _, _ = wm.loss(batch)
    loss.backward()
    B, T = batch.shape
    S, K = wm.rssm.stoch, wm.rssm.classes
    prior = priors[0].detach().reshape(B, T, S, K).numpy().astype(np.float64)
    prior_grad = priors[0].grad.reshape(B, T, S, K).numpy()
    post = torch.stack([p.detach() for p in posts], 1).reshape(B, T, S, K).numpy().astype(np.float64)
    post_grad = torch.stack([p.grad for p in posts], 1).reshape(B, T, S, K).numpy()
    d_prior, d_post = _kl_grads(post, prior)
    kl_scale, n = 0.5, B * T  # as configured above; the KL is a mean over the B·T rows
    # The prior's logits feed nothing but the KL, so even under the full loss their gradient is the balance's.
    np.testing.assert_allclose(prior_grad, kl_scale * 0.8 * d_prior / n, rtol=1e-3, atol=1e-9)
    if heads == "kl_only":  # the posterior's logits also reach the heads through z; without heads, only the KL
        np.testing.assert_allclose(post_grad, kl_scale * 0.2 * d_post / n, rtol=1e-3, atol=1e-9)


def test_straight_through_sample_is_one_hot_forward_and_softmax_backward() -> None:
    torch.manual_seed(0)
    logits = torch.randn(5, 4, 6, requires_grad=True)
    z = sample_straight_through(logits)
    assert set(z.detach().unique().tolist()) == {0.0, 1.0}
    assert torch.equal(z.detach().sum(-1), torch.ones(5, 4))  # exactly one-hot: no softmax residue in the values
    w = torch.randn(5, 4, 6)
    (z * w).sum().backward()
    p = torch.softmax(logits.detach(), -1)
    expected = p * (w - (p * w).sum(-1, keepdim=True))  # the softmax's Jacobian applied to w
    torch.testing.assert_close(logits.grad, expected, rtol=1e-5, atol=1e-7)


# ---------------------------------------------------------------- behaviour loss on a hand-made trajectory


class Column(nn.Module):
    """A head that reads one column of the feature: the hand-made trajectory carries each head's value."""

    def __init__(self, i: int) -> None:
        super().__init__()
        self.i = i

    def forward(self, feat: torch.Tensor) -> torch.Tensor:
        return feat[..., self.i : self.i + 1]


def _lambda_returns(r: list[float], c: list[float], v: list[float], gamma: float, lam: float) -> list[float]:
    """R_t = r_{t+1} + γ c_{t+1} ((1 − λ) v_{t+1} + λ R_{t+1}), R_H = v_H, written out (index t+1 = state t+1)."""
    H = len(r) - 1
    R = [0.0] * (H + 1)
    R[H] = v[H]
    for t in reversed(range(H)):
        R[t] = r[t + 1] + gamma * c[t + 1] * ((1 - lam) * v[t + 1] + lam * R[t + 1])
    return R[:H]


@pytest.mark.parametrize("mix", [0.0, 0.25])
def test_behaviour_loss_targets_advantages_and_weights(mix: float) -> None:
    H, N = 4, 2
    # Hand-made heads below (the fused stack is tested against these); the advantages raw, as DreamerV2 has them
    # (return normalisation has its own test), and DreamerV2's Atari entropy scale.
    cfg = config(horizon=H, fused_heads=False, actor_grad_mix=mix, return_norm=False, actor_entropy=1e-3)
    beh = Behavior(cfg, 3)
    # State t of trajectory n: columns (reward on arrival, discount probability, slow value, critic value).
    r = [[0.0, 1.0, 0.5, -0.5, 2.0], [0.0, -1.0, 0.0, 1.0, 1.0]]
    c = [[1.0, 0.9, 0.8, 0.5, 1.0], [1.0, 1.0, 0.6, 0.9, 0.7]]
    v = [[0.3, -0.2, 1.5, 0.7, 2.5], [1.0, 0.4, -0.6, 0.2, 0.8]]
    u = [[0.1, 0.2, 0.3, 0.4, 0.5], [-1.0, 0.0, 1.0, 2.0, 3.0]]
    logit = lambda p: math.log(p / (1 - p)) if p < 1 else 30.0  # noqa: E731
    feats = torch.zeros(H + 1, N, cfg.feat_size)
    for n in range(N):
        for t in range(H + 1):
            feats[t, n, :4] = torch.tensor([r[n][t], logit(c[n][t]), v[n][t], u[n][t]])
    logp = torch.zeros(H, N, requires_grad=True)
    ent = torch.zeros(H, N, requires_grad=True)
    wm = SimpleNamespace(reward=Column(0), discount=Column(1), rssm=SimpleNamespace(stoch=1))
    beh.imagine = lambda wm, start, *noise: (object.__setattr__(beh, "wm", wm), (feats, logp, ent))[1]
    beh.slow_critic, beh.critic = Column(2), Column(3)
    start = SimpleNamespace(h=torch.zeros(N, 1), z=torch.zeros(N, 1, 1))
    terminal = torch.tensor([False, True])  # trajectory 1 starts from a terminal state: it counts for nothing
    actor_loss, critic_loss, _ = beh.loss(wm, start, terminal)
    (actor_loss + critic_loss).backward()
    gamma, lam, eta = 0.99, 0.95, 1e-3
    c_used = [[1.0 if ci == 1.0 else 1 / (1 + math.exp(-logit(ci))) for ci in row] for row in c]
    critic_expected = actor_expected = 0.0
    for n, alive in ((0, 1.0), (1, 0.0)):
        R = _lambda_returns(r[n], c_used[n], v[n], gamma, lam)
        w = [alive * math.prod(gamma * c_used[n][i] for i in range(1, t + 1)) for t in range(H)]
        for t in range(H):
            advantage = R[t] - v[n][t]  # the slow critic of the state the action was taken in
            score = -(1 - mix) * w[t] * advantage / (H * N)  # REINFORCE's share of the actor's gradient
            assert logp.grad[t, n].item() == pytest.approx(score, rel=1e-5, abs=1e-9)
            assert ent.grad[t, n].item() == pytest.approx(-w[t] * eta / (H * N), rel=1e-5, abs=1e-12)
            critic_expected += w[t] * 0.5 * (u[n][t] - R[t]) ** 2 / (H * N)
            actor_expected -= w[t] * mix * R[t] / (H * N)  # log-probs and entropies are 0 here
    assert critic_loss.item() == pytest.approx(critic_expected, rel=1e-5)
    assert actor_loss.item() == pytest.approx(actor_expected, rel=1e-5, abs=1e-9)


def test_dynamics_gradient_reaches_the_actor_through_imagination_and_leaves_the_world_model_alone() -> None:
    replay = synthetic_replay(pixels=False)
    for mix in (0.0, 1.0):
        a = make_agent(seed=3, actor_grad_mix=mix, actor_entropy=0.0)
        batch = replay.sample(4)
        post, _ = a._update_world_model(batch)
        start = type(post)(post.h.reshape(-1, post.h.shape[-1]), post.z.reshape(-1, *post.z.shape[-2:]))
        actor_loss, critic_loss, _ = a.behavior.loss(a.world_model, start, batch["is_terminal"].reshape(-1))
        rssm = a.world_model.rssm
        heads = [*a.world_model.reward.parameters(), *rssm.img_in.parameters(), *rssm.prior_net.parameters()]
        through = torch.autograd.grad(actor_loss, heads, retain_graph=True, allow_unused=True)
        if mix == 0:  # REINFORCE: the rollout carries no gradient
            assert all(g is None for g in through)
        else:  # the λ-returns' gradient flows back through the reward head and the prior
            assert all(g is not None for g in through) and sum(g.abs().sum() for g in through) > 0
        for p in a.world_model.parameters():
            p.grad = None
        before = [p.detach().clone() for p in a.behavior.actor.parameters()]
        behaviour = [(a.behavior.actor, a.actor_opt), (a.behavior.critic, a.critic_opt)]
        a._clip_step(actor_loss + critic_loss, behaviour)
        assert all(p.grad is None for p in a.world_model.parameters())  # the step fills only its own modules'
        assert any(not torch.equal(x, p) for x, p in zip(before, a.behavior.actor.parameters(), strict=True))


# ---------------------------------------------------------------- checkpoint → the next update


def _params(agent) -> list[torch.Tensor]:
    return [p.detach().clone() for p in (*agent.world_model.parameters(), *agent.behavior.parameters())]


def _moments(opt: torch.optim.Optimizer) -> list[torch.Tensor]:
    return [s[k].clone() for s in opt.state.values() for k in ("exp_avg", "exp_avg_sq")]


def test_resume_then_update_equals_the_uninterrupted_update_bit_for_bit(tmp_path) -> None:
    replay = synthetic_replay(False, episodes=6, length=30)
    a = make_agent(seed=0, slow_critic_update=3)
    torch.manual_seed(1)
    for _ in range(4):  # the slow critic was copied once; Adam has moments and a step count
        a.update(replay.sample(4))
    counters = {"env_step": 120, "episode": 4, "updates": 4}
    save_checkpoint(tmp_path, a, replay, counters)
    uninterrupted = {k: float(v) for k, v in a.update(replay.sample(4)).items()}
    expected = _params(a)
    expected_moments = [*_moments(a.model_opt), *_moments(a.actor_opt), *_moments(a.critic_opt)]

    torch.manual_seed(99)  # a different process: other weights, other RNG, an empty replay
    np.random.seed(99)
    b = make_agent(seed=7, slow_critic_update=3)
    fresh = Replay(replay.capacity, "observation", 3, slice_len=replay.slice_len)
    assert load_checkpoint(tmp_path, b, fresh) == counters
    assert b.behavior.updates == 4 and len(fresh) == len(replay)
    resumed = {k: float(v) for k, v in b.update(fresh.sample(4)).items()}
    assert resumed == uninterrupted
    for x, y in zip(expected, _params(b), strict=True):
        assert torch.equal(x, y)
    got_moments = [*_moments(b.model_opt), *_moments(b.actor_opt), *_moments(b.critic_opt)]
    assert len(got_moments) == len(expected_moments) > 0
    for x, y in zip(expected_moments, got_moments, strict=True):
        assert torch.equal(x, y)


def test_imagination_step_samples_and_scores_the_actors_action_by_hand() -> None:
    torch.manual_seed(0)
    cfg = config(horizon=2)
    wm = WorldModel(cfg, "observation", (5,), 3)
    beh = Behavior(cfg, 3)
    N = 6
    start = wm.rssm.initial(N, torch.device("cpu"))
    start = type(start)(torch.randn(N, wm.rssm.deter), start.z)
    torch.manual_seed(5)
    feats, logp, ent = beh.imagine(wm, start)
    torch.manual_seed(5)  # the same uniforms, in the order imagine draws them: actions (H, N, 1), states (H, N, S, 1)
    u_action, u_state = torch.rand(2, N, 1), torch.rand(2, N, wm.rssm.stoch, 1)
    with torch.no_grad():
        p = torch.softmax(beh.actor(start.feat()), -1).double()  # (N, A): the actor's policy
        a = (p.cumsum(-1) < u_action[0].double()).sum(-1).clamp(max=2)  # inverse-CDF sample
        np.testing.assert_allclose(logp[0].detach().numpy(), p[torch.arange(N), a].log().numpy(), rtol=1e-5)
        np.testing.assert_allclose(ent[0].detach().numpy(), -(p * p.log()).sum(-1).numpy(), rtol=1e-5)
        h, prior = wm.rssm.img_step(start, torch.nn.functional.one_hot(a, 3).float())
        q = torch.softmax(prior.double(), -1)  # (N, S, K): each categorical over its K classes
        k = (q.cumsum(-1) < u_state[0].double()).sum(-1).clamp(max=wm.rssm.classes - 1)
        z = torch.nn.functional.one_hot(k, wm.rssm.classes).float()
        torch.testing.assert_close(feats[1], torch.cat([h, z.flatten(-2)], -1))
    assert len({tuple(row.tolist()) for row in feats[1]}) > 1  # each trajectory draws its own samples
    _, _, metrics = beh.objective(feats, logp, ent, torch.zeros(N, dtype=torch.bool))
    assert set(metrics) == {"actor_loss", "critic_loss", "actor_entropy", "imag_return", "imag_reward"}


def test_world_model_objective_terms_and_total_by_hand() -> None:
    # Heads replaced by constants, so that every term is hand arithmetic. B=2, T=3, a 4-dim observation of 0.5.
    cfg = config(image_scale=1.0, reward_scale=3.0, discount_scale=5.0, kl_scale=0.5, kl_free=1.0, kl_balance=0.8)
    torch.manual_seed(0)
    wm = WorldModel(cfg, "observation", (4,), 24)
    B, T, N = 2, 3, 6
    wm.heads = lambda feat: (torch.full((N, 4), 1.5), torch.full((N,), 3.0), torch.zeros(N))
    S, K = wm.rssm.stoch, wm.rssm.classes
    logits = torch.zeros(B, T, S, K)  # posterior = prior: the KL is 0, below the free 1 nat
    total, metrics = wm.objective(
        torch.full((B, T, 4), 0.5),
        torch.zeros(B, T, 8),
        logits,
        logits.clone(),
        torch.ones(B, T),
        torch.zeros(B, T),
    )
    # image: ½·(1.5 − 0.5)² summed over the 4 dims = 2, the same on every row. reward: ½·(3 − 1)² = 2.
    # discount: BCE of logit 0 = ln 2. kl: 0.8·max(0, 1) + 0.2·max(0, 1) = 1 (free nats).
    assert set(metrics) == {"model_loss", "rec_loss", "reward_loss", "discount_loss", "kl_loss", "kl"}
    assert metrics["rec_loss"].item() == pytest.approx(2.0)
    assert metrics["reward_loss"].item() == pytest.approx(2.0)
    assert metrics["discount_loss"].item() == pytest.approx(math.log(2.0))
    assert metrics["kl_loss"].item() == pytest.approx(1.0) and metrics["kl"].item() == pytest.approx(0.0)
    assert total.item() == pytest.approx(1.0 * 2.0 + 3.0 * 2.0 + 5.0 * math.log(2.0) + 0.5 * 1.0)


def test_sample_onehot_inverse_cdf_and_its_rounding_guard() -> None:
    # (1, 3, 2): three categoricals of two classes, 0.3 each. u below, at and above the first class's CDF, and
    # u = 0.9 above the whole CDF of 0.6 (what float rounding of a sum below 1 can give): the last class.
    probs = torch.full((1, 3, 2), 0.3)
    u = torch.tensor([0.1, 0.3, 0.9]).reshape(1, 3, 1)
    assert sample_onehot(probs, u).tolist() == [[[1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]]


def test_return_normalisation_divides_advantages_by_the_ema_of_the_return_range() -> None:
    H, N = 3, 4
    torch.manual_seed(0)
    reward, cont, slow = 50 * torch.randn(H, N), torch.full((H, N), 0.9), 30 * torch.randn(H + 1, N)

    def grads(return_norm: bool, calls: int) -> tuple[torch.Tensor, torch.Tensor]:
        cfg = config(horizon=H, return_norm=return_norm)
        beh = Behavior(cfg, 3)
        beh.wm = SimpleNamespace()
        beh.targets = lambda wm, feats: (reward, cont, slow)
        for _ in range(calls):
            logp, ent = torch.zeros(H, N, requires_grad=True), torch.zeros(H, N, requires_grad=True)
            actor_loss, _, _ = beh.objective(
                torch.zeros(H + 1, N, cfg.feat_size), logp, ent, torch.zeros(N, dtype=torch.bool)
            )
            actor_loss.backward()
        return logp.grad, ent.grad

    plain, plain_ent = grads(False, 1)
    target = lambda_return(reward, slow[1:], 0.99 * cont, 0.95).flatten().double().numpy()
    spread = float(np.percentile(target, 95) - np.percentile(target, 5))
    assert spread > 1  # so the division shows
    once, once_ent = grads(True, 1)
    torch.testing.assert_close(once, plain / spread, rtol=1e-4, atol=1e-9)
    torch.testing.assert_close(once_ent, plain_ent)  # the entropy bonus is not scaled: that is the point
    twice, _ = grads(True, 2)  # the same batch again: the EMA of equal ranges stays the range
    torch.testing.assert_close(twice, plain / spread, rtol=1e-4, atol=1e-9)


def test_replay_value_loss_targets_by_hand() -> None:
    """One sequence of 5 rows: rows 0-1 an episode cut by its time limit, rows 2-4 the next (row 2 is_first,
    row 4 terminal). The TD(λ) targets use the real reward and termination and stop at the episode's end; rows
    without a real next step in their episode (1: the cut, 4: terminal) carry no loss."""
    gamma, lam = 0.9, 0.5
    beh = Behavior(config(discount=gamma, discount_lambda=lam, precision="fp32"), 3)
    beh.slow_critic, beh.critic = Column(0), Column(1)
    slow = [1.0, 2.0, 3.0, 4.0, 5.0]
    value = [1.5, 9.0, 2.0, 1.0, 9.0]  # rows 1 and 4 are not trained
    feat = torch.tensor([slow, value]).t().reshape(1, 5, 2)
    reward = torch.tensor([[0.0, 0.5, 0.0, 0.25, 1.0]])
    is_first = torch.tensor([[True, False, True, False, False]])
    terminal = torch.tensor([[False, False, False, False, True]])
    r0 = 0.5 + gamma * ((1 - lam) * slow[1] + lam * slow[1])  # row 1 ends its episode: R_1 = v̄(s_1)
    r3 = 1.0  # row 3 → row 4, which is terminal: no bootstrap
    r2 = 0.25 + gamma * ((1 - lam) * slow[3] + lam * r3)
    expected = 0.5 * ((value[0] - r0) ** 2 + (value[2] - r2) ** 2 + (value[3] - r3) ** 2) / 3
    loss = beh.replay_value_loss(feat, reward, is_first, terminal)
    assert loss.item() == pytest.approx(expected, rel=1e-6)


def test_replay_value_loss_trains_the_critic_in_an_update() -> None:
    """With repval_scale > 0 the update logs the loss and moves the critic differently than without it; the
    world model's step is unchanged by it."""
    batch = synthetic_replay(pixels=False).sample(4)
    critics, models = [], []
    for scale in (0.0, 1.0):
        a = make_agent(seed=0, repval_scale=scale, compile=False)
        metrics = a.update(batch.clone())
        assert ("replay_value_loss" in metrics) == (scale > 0)
        critics.append(torch.cat([p.detach().flatten() for p in a.behavior.critic.parameters()]))
        models.append(torch.cat([p.detach().flatten() for p in a.world_model.parameters()]))
    assert not torch.allclose(critics[0], critics[1])
    torch.testing.assert_close(models[0], models[1])
