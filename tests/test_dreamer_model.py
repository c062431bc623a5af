"""DreamerV2 unit tests on tiny sizes: losses, gradients, KL balance, λ-returns, slow critic, determinism."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import torch
from dreamer_fixtures import agent, config, synthetic_replay

from embody.agents.dreamerv2.behavior import lambda_return
from embody.agents.dreamerv2.distributions import categorical_kl, kl_balance_loss
from embody.agents.dreamerv2.normalize import MIN_VAR, RunningNorm
from embody.agents.dreamerv2.precision import resolve_precision

LOSSES = ["model_loss", "rec_loss", "reward_loss", "discount_loss", "kl_loss", "actor_loss", "critic_loss"]


@pytest.mark.parametrize("pixels", [False, True])
def test_every_loss_is_a_finite_scalar(pixels: bool) -> None:
    ag = agent(pixels)
    batch = synthetic_replay(pixels).sample(4)
    assert batch.batch_size == torch.Size([4, 12])
    total, post, terms = ag.world_model.loss(batch)
    assert total.shape == () and all(terms[k].shape == () for k in terms)
    assert post.h.shape == (4, 12, 32) and post.z.shape == (4, 12, 8, 8)
    out = ag.update(batch)
    for key in LOSSES:
        assert math.isfinite(out[key]), key
    assert out["kl_loss"] >= ag.cfg.kl_free - 1e-6  # free nats clip both KL terms from below


@pytest.mark.parametrize("pixels", [False, True])
def test_one_update_changes_every_trained_parameter(pixels: bool) -> None:
    # kl_free=0 so that the prior gets a gradient at once: at initialisation the KL is below the free nats,
    # which (correctly) gives the prior network no gradient; test_one_update_changes_every_group checks defaults.
    ag = agent(pixels, kl_free=0.0)
    groups = {"world_model": ag.world_model, "actor": ag.behavior.actor, "critic": ag.behavior.critic}
    before = {g: [p.detach().clone() for p in m.parameters()] for g, m in groups.items()}
    slow_before = [p.clone() for p in ag.behavior.slow_critic.parameters()]
    ag.update(synthetic_replay(pixels).sample(4))
    for g, m in groups.items():
        names = [n for n, _ in m.named_parameters()]
        for name, p0, p1 in zip(names, before[g], m.parameters(), strict=True):
            assert not torch.equal(p0, p1), f"{g}.{name} did not change"
    assert all(torch.equal(a, b) for a, b in zip(slow_before, ag.behavior.slow_critic.parameters(), strict=True))


def test_one_update_changes_every_group_with_the_default_free_nats() -> None:
    ag = agent(True)
    groups = {"world_model": ag.world_model, "actor": ag.behavior.actor, "critic": ag.behavior.critic}
    before = {g: torch.cat([p.detach().flatten() for p in m.parameters()]) for g, m in groups.items()}
    ag.update(synthetic_replay(True).sample(4))
    for g, m in groups.items():
        assert not torch.equal(before[g], torch.cat([p.detach().flatten() for p in m.parameters()])), g


def test_world_model_loss_falls_on_a_fixed_batch() -> None:
    ag = agent(False)
    batch = synthetic_replay(False).sample(4)
    first = ag.update_world_model(batch)["model_loss"]
    for _ in range(199):
        last = ag.update_world_model(batch)["model_loss"]
    assert last <= 0.7 * first, (first, last)


def test_kl_balance_splits_gradients_between_prior_and_posterior() -> None:
    torch.manual_seed(0)
    post = torch.randn(6, 4, 5, requires_grad=True)
    prior = torch.randn(6, 4, 5, requires_grad=True)
    loss, raw = kl_balance_loss(post, prior, balance=0.8, free=0.0)
    g_post, g_prior = torch.autograd.grad(loss, [post, prior])
    plain = categorical_kl(post, prior).mean()
    p_post, p_prior = torch.autograd.grad(plain, [post, prior])
    torch.testing.assert_close(g_prior, 0.8 * p_prior)
    torch.testing.assert_close(g_post, 0.2 * p_post)
    torch.testing.assert_close(loss, plain)  # both terms have the same value; only the gradients are split
    assert raw > 0
    # Below the free nats neither side gets a gradient.
    loss, _ = kl_balance_loss(post, prior, balance=0.8, free=raw.item() + 1.0)
    g_post, g_prior = torch.autograd.grad(loss, [post, prior])
    assert g_post.abs().max() == 0 and g_prior.abs().max() == 0


def test_kl_is_summed_over_the_categoricals() -> None:
    post, prior = torch.randn(3, 7, 4), torch.randn(3, 7, 4)
    per_var = (post.softmax(-1) * (post.log_softmax(-1) - prior.log_softmax(-1))).sum(-1)
    torch.testing.assert_close(categorical_kl(post, prior), per_var.sum(-1))


def test_lambda_returns_match_a_hand_computed_example() -> None:
    # H = 3, one trajectory; reward[t] = r(s_{t+1}), disc[t] = γ·c(s_{t+1}), next_value[t] = v(s_{t+1}).
    reward = torch.tensor([[1.0], [2.0], [3.0]])
    next_value = torch.tensor([[10.0], [20.0], [30.0]])
    disc = torch.tensor([[0.9], [0.9], [0.5]])
    lam = 0.5
    r2 = 3.0 + 0.5 * 30.0  # bootstrapped with v(s_3): 18.0
    r1 = 2.0 + 0.9 * (0.5 * 20.0 + 0.5 * r2)  # 2 + 0.9 * 19 = 19.1
    r0 = 1.0 + 0.9 * (0.5 * 10.0 + 0.5 * r1)  # 1 + 0.9 * 14.55 = 14.095
    torch.testing.assert_close(lambda_return(reward, next_value, disc, lam), torch.tensor([[r0], [r1], [r2]]))
    # λ = 0 is the one-step TD target, λ = 1 the discounted Monte-Carlo return bootstrapped at the end.
    torch.testing.assert_close(lambda_return(reward, next_value, disc, 0.0), reward + disc * next_value)
    mc0 = 1 + 0.9 * (2 + 0.9 * (3 + 0.5 * 30))
    assert lambda_return(reward, next_value, disc, 1.0)[0, 0].item() == pytest.approx(mc0)


def test_slow_critic_changes_only_every_slow_critic_update_updates() -> None:
    """The shipped cadence (10 updates): unchanged for 9, the critic copied at the 10th, unchanged after."""
    ag = agent(False, batch_size=2, batch_length=6, horizon=3)
    replay = synthetic_replay(False)
    replay.slice_len = 6
    slow = lambda: [p.clone() for p in ag.behavior.slow_critic.parameters()]  # noqa: E731
    critic = lambda: [p.clone() for p in ag.behavior.critic.parameters()]  # noqa: E731
    initial = slow()
    assert ag.cfg.slow_critic_update == 10
    for _ in range(9):
        ag.update(replay.sample(2))
        assert all(torch.equal(a, b) for a, b in zip(initial, slow(), strict=True))
    assert not all(torch.equal(a, b) for a, b in zip(initial, critic(), strict=True))
    ag.update(replay.sample(2))  # update 10: the critic is copied
    assert all(torch.equal(a, b) for a, b in zip(critic(), slow(), strict=True))
    copied = slow()
    ag.update(replay.sample(2))
    assert all(torch.equal(a, b) for a, b in zip(copied, slow(), strict=True))


def _first_losses(seed: int, precision: str = "fp32", pixels: bool = False) -> list[dict[str, float]]:
    ag = agent(pixels, seed=seed, precision=precision)
    replay = synthetic_replay(pixels)
    torch.manual_seed(seed + 1)
    return [{k: float(v) for k, v in ag.update(replay.sample(4)).items()} for _ in range(3)]


def test_same_seed_gives_the_same_first_three_updates() -> None:
    a, b = _first_losses(3), _first_losses(3)
    assert a == b
    assert a != _first_losses(4)


@pytest.mark.parametrize("pixels", [False, True])
def test_bf16_losses_track_fp32(pixels: bool) -> None:
    f32, b16 = _first_losses(0, "fp32", pixels), _first_losses(0, "bf16", pixels)
    for key in ["model_loss", "rec_loss", "reward_loss", "discount_loss", "kl_loss"]:
        for x, y in zip(f32, b16, strict=True):
            assert y[key] == pytest.approx(x[key], rel=0.05, abs=0.02), key


def test_act_keeps_recurrent_state_and_resets() -> None:
    ag = agent(True)
    ag.reset()
    obs = torch.zeros(1, 64, 64, dtype=torch.uint8)
    a = ag.act(obs)
    assert a.shape == (3,) and a.sum() == 1
    h1 = ag._state.h.clone()
    ag.act(obs)
    assert not torch.equal(h1, ag._state.h)  # the state carries over between steps
    ag.reset()
    assert ag._state.h.abs().sum() == 0
    greedy = [ag.act(obs, explore=False) for _ in range(2)]
    assert all(g.sum() == 1 for g in greedy)


def test_act_steps_the_recurrent_state_in_float32_as_training_does() -> None:
    """Under bf16 the policy's filter must be training's: its GRU step in float32 (``sequence_loss``), so
    that over an episode the actor sees the states it was trained on, not ones drifting by bf16 rounding."""
    ag = agent(False, precision="bf16")
    rssm, g = ag.world_model.rssm, torch.Generator().manual_seed(0)
    ag.reset()
    worst = 0.0
    for _ in range(50):
        prev, action = ag._state, ag._prev_action
        ag.act(torch.randn(5, generator=g))
        with torch.no_grad():
            expect = rssm.gru(rssm.img_in(torch.cat([prev.z.flatten(-2), action], -1)), prev.h)
        assert ag._state.h.dtype == torch.float32
        worst = max(worst, float((ag._state.h - expect).abs().max()))
    assert worst < 1e-5


def test_state_dict_round_trip_includes_optimisers() -> None:
    ag = agent(False)
    ag.update(synthetic_replay(False).sample(4))
    other = agent(False, seed=9)
    other.load_state_dict(ag.state_dict())
    assert other.behavior.updates == 1
    assert other.model_opt.state_dict()["state"].keys() == ag.model_opt.state_dict()["state"].keys()
    for p, q in zip(ag.world_model.parameters(), other.world_model.parameters(), strict=True):
        assert torch.equal(p, q)


def test_config_sizes_and_overrides() -> None:
    assert (
        config(size="dmc", deter=None, hidden=None, mlp_units=None, cnn_depth=None, stoch=None, classes=None).deter
        == 200
    )
    from embody.agents.dreamerv2 import DreamerV2Config

    paper = DreamerV2Config(size="paper")
    assert (paper.deter, paper.hidden, paper.cnn_depth, paper.mlp_units, paper.mlp_layers) == (600, 600, 48, 400, 4)
    assert (paper.stoch, paper.classes, paper.kl_balance, paper.horizon) == (32, 32, 0.8, 15)
    assert DreamerV2Config(size="paper", deter=300).deter == 300
    with pytest.raises(ValueError):
        DreamerV2Config(size="paper", nonsense=1)


@pytest.mark.parametrize("native", [False, True])
def test_auto_precision_is_bf16_only_where_the_cpu_multiplies_bf16_natively(
    native: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The default ``auto`` must not pick bf16 on an AVX2-only CPU, where oneDNN's bf16 matmul ran ~600 × slower
    than fp32; explicit choices pass through whatever the CPU."""
    monkeypatch.setattr(torch.cpu, "_is_amx_tile_supported", lambda: native)
    monkeypatch.setattr(torch.cpu, "_is_avx512_bf16_supported", lambda: False)
    from embody.agents.dreamerv2 import DreamerV2Config

    assert DreamerV2Config().precision == "auto"
    built = agent(False, precision="auto")
    assert built.cfg.precision == ("bf16" if native else "fp32")
    assert resolve_precision("bf16", torch.device("cpu")) == "bf16"
    assert resolve_precision("fp32", torch.device("cpu")) == "fp32"


@pytest.mark.parametrize(("flags", "native"), [("fpu avx2 fma", False), ("avx2 avx512_bf16", True), ("amx_tile", True)])
def test_without_torchs_private_probes_the_cpu_flags_decide(
    flags: str, native: bool, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A torch without ``torch.cpu._is_*_supported`` falls back on the kernel's flags, not on an AttributeError."""
    from embody.agents.dreamerv2 import precision

    monkeypatch.delattr(torch.cpu, "_is_amx_tile_supported", raising=False)
    cpuinfo = tmp_path / "cpuinfo"
    cpuinfo.write_text(f"processor\t: 0\nflags\t\t: {flags}\n")
    monkeypatch.setattr(precision, "CPUINFO", cpuinfo)
    assert precision.cpu_has_native_bf16() is native
    monkeypatch.setattr(precision, "CPUINFO", tmp_path / "absent")
    assert precision.cpu_has_native_bf16() is False  # nothing to ask: fp32, never the slow choice


def test_initialisation_is_glorot_uniform_with_zero_biases() -> None:
    ag = agent(True, seed=2)
    layers = [
        m
        for m in (*ag.world_model.modules(), *ag.behavior.modules())
        if isinstance(m, torch.nn.Linear | torch.nn.Conv2d | torch.nn.ConvTranspose2d)
    ]
    assert len(layers) > 20
    for m in layers:
        w = m.weight
        receptive = w[0][0].numel()
        fan_in, fan_out = w.shape[1] * receptive, w.shape[0] * receptive
        bound = math.sqrt(6.0 / (fan_in + fan_out))  # Glorot & Bengio (2010): U(−b, b)
        assert w.abs().max() <= bound, m
        if w.numel() >= 1000:  # enough draws to pin the spread: U(−b, b) has sd b/√3 (PyTorch's default: 1/√fan_in)
            assert float(w.detach().std()) == pytest.approx(bound / math.sqrt(3), rel=0.1), m
        assert m.bias is None or torch.all(m.bias == 0), m
    gru_norm = ag.world_model.rssm.gru.norm
    assert torch.all(gru_norm.weight == 1) and torch.all(gru_norm.bias == 0)


def test_kl_defaults_are_dreamerv2s_dmc_pairing_for_pixels_and_free_of_free_nats_for_vectors() -> None:
    """DreamerV2 (Hafner et al. 2021), configs for DMC: KL scale 1.0 with 1 free nat, balance 0.8, for pixels;
    a state vector's KL stays under a nat, so there the free nats are 0 and the prior always trains. The
    agent's config says what ran; an explicit value is kept for either."""
    for pixels, free in ((True, 1.0), (False, 0.0)):
        cfg = agent(pixels).cfg
        assert (cfg.kl_scale, cfg.kl_free, cfg.kl_balance) == (1.0, free, 0.8)
        assert agent(pixels).world_model.cfg.kl_free == free
        assert agent(pixels, kl_free=0.5).cfg.kl_free == 0.5


@pytest.mark.parametrize("fused", [False, True])
def test_head_outputs_keep_float32_resolution_under_bf16(fused: bool) -> None:
    """Values near 100 (returns at discount 0.99) that differ by 0.01 stay distinct under bf16 autocast: bf16
    alone rounds them to steps of 0.5. Both the heads called one by one and the fused stack."""
    from embody.agents.dreamerv2.heads import stacked_mlp

    a = agent(config(precision="bf16", fused_heads=fused))
    critic, slow = a.behavior.critic, a.behavior.slow_critic
    for head in (critic, slow):
        torch.nn.init.zeros_(head[-1].weight)
        torch.nn.init.constant_(head[-1].bias, 100.0)
    feats = torch.randn(64, a.cfg.feat_size)
    with torch.no_grad():
        critic[-1].weight[0, 0] = 0.01  # the output moves by 0.01 per unit of the first hidden feature
        with torch.autocast("cpu", dtype=torch.bfloat16):
            out = stacked_mlp(feats, [critic, slow])[0] if fused else critic(feats)
    assert out.dtype == torch.float32
    assert out.unique().numel() > 32, out.unique()[:8]


def test_running_norm_matches_the_statistics_of_all_rows_seen() -> None:
    g = torch.Generator().manual_seed(0)
    chunks = [torch.randn(n, 3, generator=g) * torch.tensor([0.05, 1.0, 20.0]) + 2.0 for n in (7, 50, 1)]
    norm = RunningNorm(3)
    for chunk in chunks:
        norm.update(chunk.reshape(-1, 1, 3))  # any leading shape
    rows = torch.cat(chunks).double()
    assert norm.count.item() == len(rows)
    assert torch.allclose(norm.mean, rows.mean(0), atol=1e-12)
    assert torch.allclose(norm.m2 / len(rows), rows.var(0, unbiased=False), rtol=1e-10)
    out = norm(rows.float())
    assert torch.allclose(out.mean(0), torch.zeros(3), atol=1e-5)
    assert torch.allclose(out.std(0, unbiased=False), torch.ones(3), atol=1e-4)


def test_state_observations_are_standardised_by_the_training_batches() -> None:
    ag = agent(False, obs_norm=True)
    wm = ag.world_model
    batch = synthetic_replay(False).sample(4)
    obs = batch["observation"]
    assert torch.equal(wm.preprocess(obs), obs)  # the identity before any update
    ag.update(batch)
    assert wm.obs_norm.count.item() == obs.shape[0] * obs.shape[1]
    flat = obs.reshape(-1, obs.shape[-1])
    expected = (flat - flat.mean(0)) / flat.var(0, unbiased=False).clamp(min=MIN_VAR).sqrt()
    assert torch.allclose(wm.preprocess(flat), expected, atol=1e-5)
    other = agent(False, seed=9, obs_norm=True)
    other.load_state_dict(ag.state_dict())  # the statistics are checkpointed with the weights
    assert torch.equal(other.world_model.obs_norm.scale, wm.obs_norm.scale)
    assert agent(False).world_model.obs_norm is not None  # on by default
    assert agent(False, obs_norm=False).world_model.obs_norm is None  # DreamerV2's raw vector
    assert agent(True, obs_norm=True).world_model.obs_norm is None  # pixels keep their fixed [-0.5, 0.5] scaling
