"""The categorical recurrent state-space model: a deterministic GRU state and 32 categorical latents."""

from __future__ import annotations

from dataclasses import dataclass

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from embody.agents.dreamerv2.config import DreamerV2Config
from embody.agents.dreamerv2.distributions import sample_straight_through
from embody.agents.dreamerv2.networks import LayerNormGRUCell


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
        prior = self._logits(self.prior_net(h_all))  # batched over all steps: it is not needed inside the loop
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
