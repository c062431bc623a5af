"""How well a run's world model fits its own replay (`embody analyze --world-model`).

Two questions, asked of the replay's rows cut into the training's slices (filtered from the zero state): does the
discount head see an episode's end coming (its continuation ĉ on terminal rows against the rest, and how well it
ranks them, ROC AUC, 1 perfect), and how precisely does the model reconstruct each observation dimension and
predict it 1, 5 and 15 imagined steps ahead from the real actions alone (RMSE in units of that dimension's spread
in the replay: 1 is no better than its mean). An unstable system lets even a good model's small filtering error
grow along an open-loop prediction.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import Tensor

from embody.agents.dreamerv2.rssm import State
from embody.agents.dreamerv2.world_model import WorldModel

AHEAD = (1, 5, 15)  # imagined steps at which predictions are scored
CONTEXT = 10  # filtered steps before imagining


def auc(score: Tensor, label: Tensor) -> float:
    """Probability that a random positive scores above a random negative (ties count half)."""
    pos, neg = score[label], score[~label]
    greater = (pos[:, None] > neg[None, :]).float().mean()
    ties = (pos[:, None] == neg[None, :]).float().mean()
    return float(greater + 0.5 * ties)


@torch.no_grad()
def prediction_errors(
    wm: WorldModel, obs: Tensor, action: Tensor, context: int = CONTEXT, ahead: tuple[int, ...] = AHEAD
) -> list[Tensor]:
    """RMSE per observation dimension (flattened), in the observation's units, over (N, T) slices without a reset
    inside: of the reconstruction after ``context`` filtered steps, then of the predictions each of ``ahead``
    steps further on from the real actions alone (prior samples)."""
    first = torch.zeros(obs.shape[:2], dtype=torch.bool)
    first[:, 0] = True
    target = wm.preprocess(obs)
    scale = wm.obs_norm.scale if wm.obs_norm is not None else 1.0

    def rmse(feat: Tensor, t: int) -> Tensor:
        recon = wm.decoder(feat).reshape(target[:, t].shape)
        return ((recon - target[:, t]) * scale).pow(2).mean(0).sqrt().flatten()

    post, _, _ = wm.rssm.observe(wm.encode(obs[:, :context]), action[:, :context], first[:, :context])
    out = [rmse(post.feat()[:, -1], context - 1)]
    state = State(post.h[:, -1], post.z[:, -1])
    for k in range(1, max(ahead) + 1):
        h, prior = wm.rssm.img_step(state, action[:, context + k - 1])
        state = State(h, torch.distributions.OneHotCategorical(logits=prior).sample())
        if k in ahead:
            out.append(rmse(state.feat(), context + k - 1))
    return out


@dataclass(frozen=True)
class WorldModelFit:
    """What `world_model_fit` measured on one replay."""

    rows: int
    terminal: int
    continuation_terminal: float | None  # mean ĉ on terminal rows (None without any)
    continuation_other: float
    terminal_auc: float | None
    relative_rmse: list[Tensor]  # per dimension, ÷ its std in the replay: filtered, then each of AHEAD


@torch.no_grad()
def world_model_fit(wm: WorldModel, rows: dict[str, Tensor], num_actions: int, length: int) -> WorldModelFit:
    """Score the world model on replay ``rows`` (observation, action index, is_first, is_terminal per row), cut
    into slices of ``length`` rows as training samples them."""
    n = (len(rows[wm.obs_key]) // length) * length
    obs = rows[wm.obs_key][:n].reshape(-1, length, *rows[wm.obs_key].shape[1:])
    first = rows["is_first"][:n].reshape(-1, length).clone()
    first[:, 0] = True
    action = torch.nn.functional.one_hot(rows["action"][:n].long().reshape(-1, length), num_actions).float()
    post, _, _ = wm.rssm.observe(wm.encode(obs), action, first)
    cont = torch.sigmoid(wm.discount(post.feat()).squeeze(-1)).reshape(-1)
    terminal = rows["is_terminal"][:n].reshape(-1).bool()
    whole = ~first[:, 1:].any(1)  # slices without a reset inside, long enough for the filtering and imagining
    long_enough = length >= CONTEXT + max(AHEAD)
    errors = prediction_errors(wm, obs[whole], action[whole]) if whole.any() and long_enough else []
    spread = wm.preprocess(obs).reshape(n, -1).std(0) * (wm.obs_norm.scale if wm.obs_norm is not None else 1.0)
    spread = spread.flatten().clamp(min=1e-8)
    return WorldModelFit(
        rows=n,
        terminal=int(terminal.sum()),
        continuation_terminal=float(cont[terminal].mean()) if terminal.any() else None,
        continuation_other=float(cont[~terminal].mean()),
        terminal_auc=auc(-cont, terminal) if terminal.any() and (~terminal).any() else None,
        relative_rmse=[e / spread for e in errors],
    )


def fit_table(name: str, fit: WorldModelFit, max_dims: int = 32) -> str:
    """The fit as Markdown: the discount head's line, then RMSE ÷ std per dimension (or their mean, for images)."""
    lines = [f"{name}: {fit.rows} replay rows, {fit.terminal} terminal", ""]
    if fit.continuation_terminal is None:
        lines.append(f"ĉ on every row: mean {fit.continuation_other:.3f} (no episode in the replay ended terminally)")
    else:
        auc_text = f"{fit.terminal_auc:.3f}" if fit.terminal_auc is not None else "—"
        on_terminal, on_other = fit.continuation_terminal, fit.continuation_other
        lines.append(f"ĉ on terminal rows: mean {on_terminal:.3f}; on the others {on_other:.3f}; ROC AUC {auc_text}")
    if not fit.relative_rmse:
        need = CONTEXT + max(AHEAD)
        return "\n".join([*lines, "", f"no prediction scored: no slice of {need} or more steps without a reset inside"])
    steps = " | ".join(f"{k} ahead" for k in AHEAD)
    lines += ["", f"| dimension | filtered | {steps} |", "|---|---|" + "---|" * len(AHEAD)]
    dims = len(fit.relative_rmse[0])
    if dims > max_dims:
        lines.append(f"| mean of {dims} | " + " | ".join(f"{float(e.mean()):.2f}" for e in fit.relative_rmse) + " |")
    else:
        for d in range(dims):
            lines.append(f"| {d} | " + " | ".join(f"{float(e[d]):.2f}" for e in fit.relative_rmse) + " |")
    return "\n".join(lines)
