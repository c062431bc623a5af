"""The categorical latents' distributions: one-hot sampling (straight-through for gradients) and the balanced KL."""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import Tensor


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
