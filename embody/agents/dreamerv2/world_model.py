"""DreamerV2 world model: encoder, categorical RSSM, decoder, reward and discount heads, and its loss.

Shapes: a batch is a TensorDict of batch size (B, T) holding the observation (``pixels`` uint8 (C, H, W) or
``observation`` float (D,)), ``action`` (A,) one-hot of the action *taken before* step t (zero at episode
starts), ``reward`` (1,) received on arriving at step t, ``is_first`` (1,) and ``is_terminal`` (1,).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from tensordict import TensorDict
from torch import Tensor, nn

from embody.agents.dreamerv2.config import DreamerV2Config
from embody.agents.dreamerv2.distributions import kl_balance_loss
from embody.agents.dreamerv2.heads import glorot_init, stacked_mlp
from embody.agents.dreamerv2.networks import ConvDecoder, ConvEncoder, mlp
from embody.agents.dreamerv2.normalize import RunningNorm
from embody.agents.dreamerv2.precision import autocast
from embody.agents.dreamerv2.rssm import RSSM, State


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
            obs,
            batch["action"].float(),
            batch["is_first"].reshape(B, T),
            batch["reward"].reshape(B, T),
            batch["is_terminal"].reshape(B, T),
            noise,
        )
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
        total = cfg.image_scale * image + cfg.reward_scale * rew + cfg.discount_scale * disc + cfg.kl_scale * kl
        metrics = {
            "model_loss": total,
            "rec_loss": image,
            "reward_loss": rew,
            "discount_loss": disc,
            "kl_loss": kl,
            "kl": kl_raw,
        }
        return total, metrics


def resolve_kl_free(kl_free: float | None, obs_key: str) -> float:
    """Unset free nats → DreamerV2's DMC 1 nat for pixels, 0 for a state vector, whose KL stays under a nat
    (the config's module note)."""
    if kl_free is not None:
        return kl_free
    return 1.0 if obs_key == "pixels" else 0.0
