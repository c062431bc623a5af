"""Open-loop predictions, as in DreamerV2's summaries: filter a few real frames, then imagine from the actions."""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import Tensor

from embody.agents.dreamerv2.rssm import State
from embody.agents.dreamerv2.world_model import WorldModel


@torch.no_grad()
def openloop(
    wm: WorldModel, obs: Tensor, prev_action: Tensor, num_actions: int, context: int = 5
) -> tuple[Tensor, Tensor]:
    """obs (T, C, H, W) uint8 and the action before each frame (T,) index → (real, imagined) uint8 (T, C, H, W).

    The first `context` imagined frames are reconstructions from the posterior; the rest follow the prior's
    most likely state under the actions actually taken, without seeing the frames.
    """
    if wm.obs_key != "pixels":
        raise ValueError("open-loop frames need a pixel world model")
    device = next(wm.parameters()).device
    obs, T = obs.to(device), obs.shape[0]
    actions = F.one_hot(prev_action.to(device).long(), num_actions).float()
    first = torch.zeros(1, context, dtype=torch.bool, device=device)
    first[0, 0] = True
    post, _, _ = wm.rssm.observe(wm.encode(obs[None, :context]).float(), actions[None, :context], first)
    feats = [post.feat()[0]]
    state = State(post.h[:, -1], post.z[:, -1])
    for t in range(context, T):
        h, prior = wm.rssm.img_step(state, actions[t][None])
        state = State(h, F.one_hot(prior.argmax(-1), wm.rssm.classes).float())
        feats.append(state.feat())
    recon = wm.decoder(torch.cat(feats)).float().reshape(obs.shape)
    imagined = ((recon + 0.5).clamp(0, 1) * 255).round().to(torch.uint8)
    return obs.cpu(), imagined.cpu()
