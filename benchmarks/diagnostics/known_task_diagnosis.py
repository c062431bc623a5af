"""Open question, when the CartPole check fails: how do the learned policy's episodes end, and does the model see it?

The CartPole-specific half of `embody analyze --world-model` (which scores any recipe run's world model on its
replay): a known-task run is not a recipe run, and this plays its episodes through Gymnasium. Reads one run
directory of ``benchmarks/learning_known_task.py`` (its final checkpoint: weights and replay) and prints, for
sampled and for greedy actions, each episode's length and why it ended (for CartPole-v1: the cart left the track,
|x| > 2.4, or the pole fell, |θ| > 12°), then the discount head's predicted continuation ĉ on the replay's terminal
rows against the rest (as in training: 50-row slices from the zero state) and how well it ranks them (ROC AUC; 1 is
perfect); how precisely the world model reconstructs each observation dimension and predicts it 15 imagined steps
ahead; and for CartPole-v1, ĉ and the critic's value by the cart's distance from the centre, the critic's value
moving outward against inward, and the policy fitted as linear state feedback (its gains' signs against those of a
controller that keeps the cart centred).

    python benchmarks/diagnostics/known_task_diagnosis.py runs/known/CartPole-v1/seed0 [--episodes 8]
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import torch
import yaml

from embody.analysis.policy import feedback_gains
from embody.analysis.world_model_fit import auc, prediction_errors


def cart_off_track(obs: torch.Tensor) -> torch.Tensor:
    """CartPole-v1's rule: the episode ends when the cart is more than 2.4 from the centre (obs[..., 0])."""
    return obs[..., 0].abs() > 2.4


CARTPOLE_DIMS = ("x", "ẋ", "θ", "θ̇")


def why(task: str, length: int, final: torch.Tensor, limit: int) -> str:
    """The reason an episode ended, where the task's rules are known."""
    if length >= limit:
        return "time"
    if task == "CartPole-v1":
        return "cart off the track" if bool(cart_off_track(final)) else "pole fell"
    return "terminated"


def main() -> int:
    """Load the run, play episodes, score the discount head on the replay."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run", type=Path, help="a run directory (…/<task>/seed<N>)")
    p.add_argument("--episodes", type=int, default=8)
    args = p.parse_args()
    import gymnasium
    from torchrl.envs import GymEnv

    from embody.agents.dreamerv2 import DreamerV2Config
    from embody.training.checkpoint import load_checkpoint, saved_replay_capacity
    from embody.training.episode import run_episode
    from embody.training.loop import make_agent
    from embody.training.replay import Replay

    task = args.run.parent.name
    recipe = yaml.safe_load((args.run / "recipe.resolved.yaml").read_text())
    env = GymEnv(task)
    agent = make_agent(
        DreamerV2Config(**{**recipe["agent"], "compile": False}), env.observation_spec, env.action_spec, "cpu"
    )
    capacity = saved_replay_capacity(args.run / "checkpoints")
    if capacity is None:
        raise SystemExit(f"{args.run}: no checkpoint with a replay")
    T = agent.sequence_shape[1]
    replay = Replay(capacity, "observation", agent.num_actions, T)
    load_checkpoint(args.run / "checkpoints", agent, replay)
    limit = gymnasium.spec(task).max_episode_steps or 10**9
    torch.manual_seed(0)
    env.set_seed(0)
    for explore in (True, False):
        ends = [run_episode(env, agent, "observation", explore) for _ in range(args.episodes)]
        listed = ", ".join(f"{e.length} ({why(task, e.length, e.obs[-1], limit)})" for e in ends)
        print(f"{'sampled' if explore else 'greedy'} actions: {listed}")

    rows = replay.buffer.storage[: (len(replay) // T) * T]
    obs = rows["observation"].reshape(-1, T, rows["observation"].shape[-1])
    first = rows["is_first"].reshape(-1, T).clone()
    first[:, 0] = True
    onehot = torch.nn.functional.one_hot(rows["action"].long(), agent.num_actions).float()
    action = onehot.reshape(-1, T, agent.num_actions)
    wm = agent.world_model
    with torch.no_grad():
        post, _, _ = wm.rssm.observe(wm.encode(obs), action, first)
        cont = torch.sigmoid(wm.discount(post.feat()).squeeze(-1)).reshape(-1)
        value = agent.behavior.critic(post.feat()).squeeze(-1).reshape(-1)
    terminal = rows["is_terminal"].reshape(-1)
    final = obs.reshape(-1, obs.shape[-1])
    print(f"replay: {len(terminal)} rows, {int(terminal.sum())} terminal")
    groups = {"every terminal row": terminal}
    if task == "CartPole-v1":
        groups["cart off the track"] = terminal & cart_off_track(final)
        groups["pole fell"] = terminal & (final[:, 2].abs() > 12 * math.pi / 180)
    for name, mask in groups.items():
        if mask.any():
            print(f"  ĉ on {name} ({int(mask.sum())}): mean {float(cont[mask].mean()):.3f}")
    print(f"  ĉ on the other rows: mean {float(cont[~terminal].mean()):.3f}; ROC AUC {auc(-cont, terminal):.3f}")
    whole = ~first[:, 1:].any(1)  # slices without a reset inside
    with torch.no_grad():
        errors = prediction_errors(wm, obs[whole], action[whole])
    spread = final.std(0)
    print(
        "  RMSE per observation dimension, × its std in the replay (filtered; then 1, 5, 15 steps imagined "
        "from the real actions):"
    )
    for d in range(len(spread)):
        print(f"    dim {d}: " + ", ".join(f"{float(e[d] / spread[d]):.2f}" for e in errors))
    if task == "CartPole-v1":  # how sharply the head sees the track's end coming
        x = final[:, 0].abs()
        edges = [0.0, 1.5, 2.0, 2.2, 2.3, 2.35, 2.4]
        cells = []
        for lo, hi in zip(edges[:-1], edges[1:], strict=True):
            mask = ~terminal & (x >= lo) & (x < hi)
            if mask.any():
                cells.append(
                    f"[{lo}, {hi}) {float(cont[mask].mean()):.3f} / {float(value[mask].mean()):.0f} ({int(mask.sum())})"
                )
        print("  ĉ / critic value on the other rows by |x|: " + ", ".join(cells))
        with torch.no_grad():
            logits = agent.behavior.actor(post.feat()).float().reshape(-1, agent.num_actions)
        recent = ~terminal & ~first.reshape(-1) & (torch.arange(len(terminal)) >= len(terminal) // 2)
        gains = feedback_gains(final[recent], logits[recent, 1] - logits[recent, 0])
        spread = final[recent].std(0)
        print(
            "  the policy as state feedback, on the replay's later half: logit(push right) − logit(push left) ≈ "
            + ", ".join(f"{g:+.2f}·{n}" for g, n in zip(gains[:-1].tolist(), CARTPOLE_DIMS, strict=True))
            + f", bias {gains[-1]:+.2f}; each gain × its std: "
            + ", ".join(f"{float(g * sd):+.2f}" for g, sd in zip(gains[:-1], spread, strict=True))
        )
        outward = final[:, 0] * final[:, 1] > 0
        cells = []
        for lo, hi in zip(edges[:-2:2], edges[2::2], strict=True):
            mask = ~terminal & (x >= lo) & (x < hi)
            if (mask & outward).any() and (mask & ~outward).any():
                cells.append(
                    f"[{lo}, {hi}) {float(value[mask & outward].mean()):.1f} / "
                    f"{float(value[mask & ~outward].mean()):.1f}"
                )
        print("  critic value moving outward / inward, by |x|: " + ", ".join(cells))
    return 0


if __name__ == "__main__":
    sys.exit(main())
