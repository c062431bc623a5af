"""DreamerV2 world model: encoder, categorical RSSM, decoder, reward and discount heads, and its loss.

Shapes: a batch is a TensorDict of batch size (B, T) holding the observation (``pixels`` uint8 (C, H, W) or
``observation`` float (D,)), ``action`` (A,) one-hot of the action *taken before* step t (zero at episode
starts), ``reward`` (1,) received on arriving at step t, ``is_first`` (1,) and ``is_terminal`` (1,).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import torch
import torch.nn.functional as F
from tensordict import TensorDict
from torch import Tensor, nn

from embody.agents.dreamerv2.config import DreamerV2Config
from embody.agents.dreamerv2.heads import Float32Linear, glorot_init, stacked_mlp
from embody.agents.dreamerv2.normalize import RunningNorm


def mlp(inp: int, out: int, units: int, layers: int) -> nn.Sequential:
    """A DreamerV2 MLP: ``layers`` dense ELU layers of ``units`` then a linear output, in float32."""
    mods: list[nn.Module] = []
    for i in range(layers):
        mods += [nn.Linear(inp if i == 0 else units, units), nn.ELU()]
    mods.append(Float32Linear(units if layers else inp, out))
    return nn.Sequential(*mods)


class UnfoldConv2d(nn.Conv2d):
    """A Conv2d computed as unfold + one matmul: the same function and parameters, but several times faster on a
    CPU for small spatial inputs with many channels (the last encoder layer, 6×6 → 2×2)."""

    def forward(self, x: Tensor) -> Tensor:
        """(N, Cin, H, W) → (N, Cout, H', W')."""
        cols = F.unfold(x, self.kernel_size, stride=self.stride)  # (N, Cin·k·k, L)
        out = F.linear(cols.transpose(1, 2), self.weight.flatten(1), self.bias)  # (N, L, Cout)
        h = (x.shape[-2] - self.kernel_size[0]) // self.stride[0] + 1
        return out.transpose(1, 2).reshape(x.shape[0], self.out_channels, h, -1)


class ConvEncoder(nn.Module):
    """Four stride-2 4×4 convolutions (depth ×1, ×2, ×4, ×8), ELU; 64×64 input → flat embedding."""

    def __init__(self, channels: int, depth: int) -> None:
        super().__init__()
        chans = [channels, depth, 2 * depth, 4 * depth, 8 * depth]
        mods: list[nn.Module] = []
        for i, (cin, cout) in enumerate(zip(chans[:-1], chans[1:], strict=True)):
            conv = UnfoldConv2d if i == 3 else nn.Conv2d
            mods += [conv(cin, cout, 4, stride=2), nn.ELU()]
        self.net = nn.Sequential(*mods, nn.Flatten()).to(memory_format=torch.channels_last)
        self.out_size = 8 * depth * 2 * 2

    def forward(self, image: Tensor) -> Tensor:
        """(N, C, 64, 64) float in [-0.5, 0.5] → (N, 32·depth)."""
        # channels-last is what oneDNN's bf16 convolutions want; it is 1.5–2× faster here.
        return self.net(image.contiguous(memory_format=torch.channels_last))


class ConvDecoder(nn.Module):
    """Dense to 32·depth, then transposed convolutions 5, 5, 6, 6 (stride 2) up to (C, 64, 64): the image mean.

    The first transposed convolution acts on a 1×1 input, so it is exactly a dense layer to (4·depth, 5, 5);
    it is computed as one (25× cheaper to dispatch, ~25× faster on a CPU) matmul."""

    def __init__(self, feat: int, channels: int, depth: int) -> None:
        super().__init__()
        self.depth = depth
        self.fc = nn.Linear(feat, 32 * depth)
        self.first = nn.Linear(32 * depth, 4 * depth * 5 * 5)
        self.net = nn.Sequential(
            nn.ELU(),
            nn.ConvTranspose2d(4 * depth, 2 * depth, 5, stride=2), nn.ELU(),
            nn.ConvTranspose2d(2 * depth, depth, 6, stride=2), nn.ELU(),
            nn.ConvTranspose2d(depth, channels, 6, stride=2),
        ).to(memory_format=torch.channels_last)  # fmt: skip

    def forward(self, feat: Tensor) -> Tensor:
        """(N, feat) → (N, C, 64, 64)."""
        x = self.first(self.fc(feat)).reshape(-1, 4 * self.depth, 5, 5)
        return self.net(x.contiguous(memory_format=torch.channels_last))


class LayerNormGRUCell(nn.Module):
    """DreamerV2's GRU: one dense layer over [x, h], layer norm, reset/candidate/update with update bias −1."""

    def __init__(self, inp: int, size: int) -> None:
        super().__init__()
        self.linear = nn.Linear(inp + size, 3 * size, bias=False)
        self.norm = nn.LayerNorm(3 * size)

    def forward(self, x: Tensor, h: Tensor) -> Tensor:
        """One step: (N, inp), (N, size) → new h (N, size)."""
        parts = self.norm(self.linear(torch.cat([x, h], -1)))
        reset, cand, update = parts.chunk(3, -1)
        reset = torch.sigmoid(reset)
        cand = torch.tanh(reset * cand)
        update = torch.sigmoid(update - 1.0)  # bias −1: start by mostly keeping the old state
        return update * cand + (1 - update) * h


def sample_onehot(probs: Tensor, u: Tensor | None = None) -> Tensor:
    """One-hot sample of each categorical in (..., K) by inverse CDF (far cheaper than ``multinomial`` here),
    from the uniform noise ``u`` (..., 1) when given (drawn outside compiled code, so that compiled and eager
    steps sample alike)."""
    if u is None:
        u = torch.rand(*probs.shape[:-1], 1, device=probs.device, dtype=probs.dtype)
    idx = (probs.cumsum(-1) < u).sum(-1).clamp(max=probs.shape[-1] - 1)
    return F.one_hot(idx, probs.shape[-1]).to(probs.dtype)


def sample_straight_through(logits: Tensor, u: Tensor | None = None) -> Tensor:
    """One-hot sample per categorical with straight-through gradients: (..., S, K) logits → (..., S, K)."""
    probs = torch.softmax(logits.float(), -1)
    return sample_onehot(probs.detach(), u) + (probs - probs.detach())  # p − p is exactly 0: an exact one-hot


def categorical_kl(lhs_logits: Tensor, rhs_logits: Tensor) -> Tensor:
    """KL(lhs ‖ rhs) of (..., S, K) categoricals, summed over the S variables, in float32: (...)."""
    lhs = torch.log_softmax(lhs_logits.float(), -1)
    rhs = torch.log_softmax(rhs_logits.float(), -1)
    return (lhs.exp() * (lhs - rhs)).sum((-1, -2))


def kl_balance_loss(post: Tensor, prior: Tensor, balance: float, free: float) -> tuple[Tensor, Tensor]:
    """Balanced KL: ``balance``·KL(sg(post)‖prior) + (1−balance)·KL(post‖sg(prior)), each clipped below by
    ``free`` nats after averaging over the batch (DreamerV2's free_avg). Returns (loss, raw mean KL)."""
    lhs = categorical_kl(post.detach(), prior).mean()  # trains the prior
    rhs = categorical_kl(post, prior.detach()).mean()  # trains the posterior (regularises the encoder)
    loss = balance * lhs.clamp(min=free) + (1 - balance) * rhs.clamp(min=free)
    return loss, lhs.detach()


@dataclass
class State:
    """RSSM state: deterministic ``h`` (..., deter) and stochastic one-hot ``z`` (..., S, K)."""

    h: Tensor
    z: Tensor

    def feat(self) -> Tensor:
        """The feature [h, flat z] that the heads read."""
        return torch.cat([self.h, self.z.flatten(-2)], -1)


class RSSM(nn.Module):
    """Categorical recurrent state-space model (32 categoricals × 32 classes at full size)."""

    def __init__(self, cfg: DreamerV2Config, embed: int, actions: int) -> None:
        super().__init__()
        self.deter, self.stoch, self.classes = int(cfg.deter), int(cfg.stoch), int(cfg.classes)
        hidden, flat = int(cfg.hidden), self.stoch * self.classes
        self.img_in = nn.Sequential(nn.Linear(flat + actions, hidden), nn.ELU())
        self.gru = LayerNormGRUCell(hidden, self.deter)
        self.prior_net = nn.Sequential(nn.Linear(self.deter, hidden), nn.ELU(), nn.Linear(hidden, flat))
        self.post_in = nn.Linear(self.deter + embed, hidden)
        self.post_out = nn.Sequential(nn.ELU(), nn.Linear(hidden, flat))

    def initial(self, batch: int, device: torch.device, dtype: torch.dtype = torch.float32) -> State:
        """The zero state DreamerV2 starts every episode from."""
        return State(
            torch.zeros(batch, self.deter, device=device, dtype=dtype),
            torch.zeros(batch, self.stoch, self.classes, device=device, dtype=dtype),
        )

    def _logits(self, flat: Tensor) -> Tensor:
        return flat.reshape(*flat.shape[:-1], self.stoch, self.classes)

    def img_step(self, state: State, action: Tensor) -> tuple[Tensor, Tensor]:
        """Prior transition: (state, action) → (new h, prior logits)."""
        h = self.gru(self.img_in(torch.cat([state.z.flatten(-2), action], -1)), state.h)
        return h, self._logits(self.prior_net(h))

    def observe(
        self,
        embed: Tensor,
        action: Tensor,
        is_first: Tensor,
        state: State | None = None,
        noise: Tensor | None = None,
    ) -> tuple[State, Tensor, Tensor]:
        """Filter a sequence: embed (B, T, E), action (B, T, A), is_first (B, T) →
        (posterior states (B, T, ·), posterior logits (B, T, S, K), prior logits (B, T, S, K)).

        ``noise`` (T, B, S, 1) uniform draws the posterior samples use (drawn here if not given); each step
        runs ``observe_step`` (which ``compile_steps`` may replace with its compiled version)."""
        B, T = embed.shape[:2]
        state = state or self.initial(B, embed.device, embed.dtype)
        if noise is None:
            noise = torch.rand(T, B, self.stoch, 1, device=embed.device)
        # The embedding half of the posterior layer does not depend on h: one batched matmul for all steps.
        w_e = self.post_in.weight[:, self.deter :]
        e_part = F.linear(embed, w_e, self.post_in.bias).transpose(0, 1)  # (T, B, hidden)
        keep = (~is_first).to(embed.dtype).t().unsqueeze(-1)  # (T, B, 1)
        action = action.transpose(0, 1)
        hs, zs, post_logits = [], [], []
        h, z = state.h, state.z
        for t in range(T):
            h, z, logits = self.observe_step(h, z, action[t], e_part[t], keep[t], noise[t])
            hs.append(h), zs.append(z), post_logits.append(logits)
        h_all = torch.stack(hs, 1)
        prior = self._logits(
            self.prior_net(h_all)
        )  # batched over all steps: it is not needed inside the loop
        return State(h_all, torch.stack(zs, 1)), torch.stack(post_logits, 1), prior

    def observe_step(
        self, h: Tensor, z: Tensor, action: Tensor, e_part: Tensor, keep: Tensor, noise: Tensor
    ) -> tuple[Tensor, Tensor, Tensor]:
        """One posterior step of ``observe``: reset where ``keep`` is 0, then GRU and posterior sample.
        (B, deter), (B, S, K), (B, A), (B, hidden), (B, 1), (B, S, 1) → new h, new z, posterior logits."""
        h, z, a = h * keep, z * keep.unsqueeze(-1), action * keep  # reset the state at episode starts
        h = self.gru(self.img_in(torch.cat([z.flatten(-2), a], -1)), h)
        logits = self._logits(self.post_out(F.linear(h, self.post_in.weight[:, : self.deter]) + e_part))
        return h, sample_straight_through(logits, noise).to(h.dtype), logits

    def obs_step(self, state: State, action: Tensor, embed: Tensor) -> State:
        """One filtering step for acting: (previous state, previous action, embedding) → posterior state.

        It is training's step (``observe_step``, eager: a batch of one is not worth a compiled shape), so the
        policy acts on the states it was trained on."""
        e_part = F.linear(embed, self.post_in.weight[:, self.deter :], self.post_in.bias)
        keep = torch.ones(embed.shape[0], 1, device=embed.device, dtype=embed.dtype)
        noise = torch.rand(embed.shape[0], self.stoch, 1, device=embed.device)
        h, z, _ = RSSM.observe_step(self, state.h, state.z, action, e_part, keep, noise)
        return State(h, z)


class WorldModel(nn.Module):
    """Encoder, RSSM, decoder, reward head and discount head, with DreamerV2's loss."""

    def __init__(self, cfg: DreamerV2Config, obs_key: str, obs_shape: tuple[int, ...], actions: int) -> None:
        super().__init__()
        self.cfg = cfg.model_copy(update={"kl_free": resolve_kl_free(cfg.kl_free, obs_key)})
        self.obs_key = obs_key
        units, layers, feat = int(cfg.mlp_units), int(cfg.mlp_layers), cfg.feat_size
        self.obs_norm: RunningNorm | None = None
        if obs_key == "pixels":
            if tuple(obs_shape[-2:]) != (64, 64):
                raise ValueError(f"the conv encoder expects 64×64 pixels, got {tuple(obs_shape)}")
            self.encoder: nn.Module = ConvEncoder(obs_shape[0], int(cfg.cnn_depth))
            self.decoder: nn.Module = ConvDecoder(feat, obs_shape[0], int(cfg.cnn_depth))
            embed = self.encoder.out_size
        else:
            self.encoder = mlp(obs_shape[-1], units, units, layers - 1)
            self.decoder = mlp(feat, obs_shape[-1], units, layers)
            embed = units
            self.obs_norm = RunningNorm(obs_shape[-1]) if cfg.obs_norm else None
        self.rssm = RSSM(cfg, embed, actions)
        self.reward = mlp(feat, 1, units, layers)
        self.discount = mlp(feat, 1, units, layers)
        glorot_init(self)

    def heads(self, feat: Tensor) -> tuple[Tensor, Tensor, Tensor]:
        """Reconstruction, reward and discount logit of features (N, F): (N, *obs), (N,), (N,).

        With ``fused_heads`` the MLP heads run as one stack (the state-vector decoder included)."""
        if not self.cfg.fused_heads:
            return self.decoder(feat), self.reward(feat).squeeze(-1), self.discount(feat).squeeze(-1)
        if self.obs_key == "pixels":
            reward, disc = stacked_mlp(feat, [self.reward, self.discount])
            return self.decoder(feat), reward.squeeze(-1), disc.squeeze(-1)
        recon, reward, disc = stacked_mlp(feat, [self.decoder, self.reward, self.discount])
        return recon, reward.squeeze(-1), disc.squeeze(-1)

    def preprocess(self, obs: Tensor) -> Tensor:
        """uint8 pixels → float in [−0.5, 0.5]; vectors standardised (``obs_norm``) or as float."""
        if obs.dtype == torch.uint8:
            return obs.float() / 255.0 - 0.5
        return self.obs_norm(obs) if self.obs_norm is not None else obs.float()

    def observe_statistics(self, obs: Tensor) -> None:
        """Fold a training batch's observations into the running statistics (vectors with ``obs_norm``)."""
        if self.obs_norm is not None:
            self.obs_norm.update(obs)

    def encode(self, obs: Tensor) -> Tensor:
        """Encode (..., *obs_shape) in one batched call → (..., embed)."""
        lead = obs.shape[: obs.dim() - (3 if self.obs_key == "pixels" else 1)]
        x = self.preprocess(obs)
        x = x.reshape(-1, *x.shape[len(lead) :])
        return self.encoder(x).reshape(*lead, -1)

    def loss(self, batch: TensorDict, noise: Tensor | None = None) -> tuple[Tensor, State, dict[str, Tensor]]:
        """World-model loss on a (B, T) batch → (scalar loss, posterior states, per-term scalar losses).

        image: ½‖x − x̂‖² summed over observation dims (the Normal(·,1) NLL without its constant), mean over B·T;
        reward: ½(r − r̂)²; discount: BCE against 1 − is_terminal; kl: the balanced, free-nats KL.
        ``noise`` (T, B, S, 1): the posterior samples' uniform draws, drawn here (outside compiled code, so that
        compiled and eager losses sample alike) if not given."""
        obs = batch[self.obs_key]
        B, T = obs.shape[:2]
        if noise is None:
            noise = torch.rand(T, B, self.rssm.stoch, 1, device=obs.device)
        total, h, z, metrics = self.sequence_loss(
            obs, batch["action"].float(), batch["is_first"].reshape(B, T), batch["reward"].reshape(B, T),
            batch["is_terminal"].reshape(B, T), noise,
        )  # fmt: skip
        return total, State(h, z), metrics

    def sequence_loss(
        self, obs: Tensor, action: Tensor, is_first: Tensor, reward: Tensor, terminal: Tensor, noise: Tensor
    ) -> tuple[Tensor, Tensor, Tensor, dict[str, Tensor]]:
        """The whole loss as one function of tensors (encoder, the T filtering steps, heads), which
        ``compile_steps`` compiles into one graph → (total, posterior h, posterior z, terms)."""
        with autocast(self.cfg.precision, obs.device):
            embed = self.encode(obs)
        # The recurrent steps run on B rows at a time: matmuls that small are faster in float32 than with
        # autocast's per-call casts (measured 17 µs against 106 µs for 16×280×128 on one core).
        post, post_logits, prior_logits = self.rssm.observe(embed.float(), action, is_first, noise=noise)
        total, metrics = self.objective(obs, post.feat(), post_logits, prior_logits, reward, terminal)
        return total, post.h.float(), post.z.float(), metrics

    def objective(
        self,
        obs: Tensor,
        feat: Tensor,
        post_logits: Tensor,
        prior_logits: Tensor,
        reward: Tensor,
        terminal: Tensor,
    ) -> tuple[Tensor, dict[str, Tensor]]:
        """The loss terms from the posterior features (B, T, F) and the batch's targets (B, T) → total, terms."""
        cfg, (B, T) = self.cfg, obs.shape[:2]
        target = self.preprocess(obs)
        with autocast(cfg.precision, obs.device):
            recon, reward_hat, disc_logit = self.heads(feat.reshape(B * T, -1))
        recon = recon.float().reshape(target.shape)
        image = 0.5 * (recon - target).pow(2).reshape(B, T, -1).sum(-1).mean()
        rew = 0.5 * (reward_hat.float().reshape(B, T) - reward.float()).pow(2).mean()
        disc = F.binary_cross_entropy_with_logits(disc_logit.float().reshape(B, T), 1.0 - terminal.float())
        kl, kl_raw = kl_balance_loss(post_logits, prior_logits, cfg.kl_balance, cfg.kl_free)
        total = (
            cfg.image_scale * image + cfg.reward_scale * rew + cfg.discount_scale * disc + cfg.kl_scale * kl
        )
        metrics = {"model_loss": total, "rec_loss": image, "reward_loss": rew, "discount_loss": disc,
                   "kl_loss": kl, "kl": kl_raw}  # fmt: skip
        return total, metrics


def resolve_kl_free(kl_free: float | None, obs_key: str) -> float:
    """Unset free nats → DreamerV2's DMC 1 nat for pixels, 0 for a state vector, whose KL stays under a nat
    (the config's module note)."""
    if kl_free is not None:
        return kl_free
    return 1.0 if obs_key == "pixels" else 0.0


def resolve_precision(precision: str, device: torch.device) -> Literal["bf16", "fp32"]:
    """``auto`` → bf16 where the device multiplies bf16 natively (a CUDA card that supports it, or a CPU with
    AMX or AVX512-BF16), else fp32: on an AVX2-only CPU oneDNN's bf16 matmul ran ~600 × slower than fp32."""
    if precision != "auto":
        return "bf16" if precision == "bf16" else "fp32"
    native = torch.cuda.is_bf16_supported() if device.type == "cuda" else cpu_has_native_bf16()
    return "bf16" if native else "fp32"


def cpu_has_native_bf16() -> bool:
    """Whether this CPU multiplies bf16 in hardware (AMX tiles or AVX512-BF16).

    torch answers through private functions; where a torch lacks them, the kernel's CPU flags answer, and
    where neither can, the answer is no (fp32 is never the slow choice)."""
    probes = [getattr(torch.cpu, name, None) for name in ("_is_amx_tile_supported", "_is_avx512_bf16_supported")]
    if all(callable(probe) for probe in probes):
        return any(probe() for probe in probes)
    try:
        flags = set(Path("/proc/cpuinfo").read_text().split())
    except OSError:
        return False
    return bool(flags & {"amx_tile", "avx512_bf16"})


def autocast(precision: str, device: torch.device) -> torch.autocast:
    """bf16 autocast on the given device when ``precision == 'bf16'``; a no-op context otherwise."""
    return torch.autocast(device.type, dtype=torch.bfloat16, enabled=precision == "bf16")
