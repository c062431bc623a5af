"""Learning check on a known task: DreamerV2 (tiny) on Gymnasium CartPole-v1 from its state vector.

Budget 20,000 env steps through TorchRL's ``GymEnv``; prints the learning curve (mean return per 1,000 steps)
and the mean return of the last 10 episodes, which must be ≥ 300 (a random policy gets about 22).

    .venv/bin/python benchmarks/learning_known_task.py [--steps 20000] [--seed 0] [--out runs/cartpole]
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path
from typing import Any

import torch

from embody.agents.dreamerv2 import DreamerV2Config
from embody.train import TrainConfig, train

# The tiny agent with a few CartPole-specific choices, all plain config overrides.
# Learning rates nearer DreamerV2's DMC set (model 3e-4, actor 1e-4, critic 2e-4) than its Atari set, because
# the budget is only 20k env steps; one update per 10 env steps (~2k updates) keeps it within 30 min on 2
# busy cores; fp32 because tiny matmuls gain nothing from bf16 casts.
AGENT = {"size": "tiny", "precision": "fp32", "train_every": 10, "model_lr": 3e-4, "actor_lr": 1e-4,
         "critic_lr": 2e-4}  # fmt: skip
TRAIN = {"prefill_episodes": 10, "pretrain_updates": 100, "eval_every": 0, "checkpoint_every": 100_000,
         "log_every": 1_000, "replay_capacity": 100_000, "save_episodes": False}  # fmt: skip


def cartpole() -> Any:
    """CartPole-v1 through TorchRL (state vector, one-hot action)."""
    from torchrl.envs import GymEnv

    return GymEnv("CartPole-v1")


def run(steps: int = 20_000, seed: int = 0, out: str | Path = "runs/cartpole", progress: bool = True,
        **agent_overrides: Any) -> tuple[list[tuple[int, float]], float]:  # fmt: skip
    """Train and return ([(env_step, return) per episode], mean return of the last 10 episodes)."""
    agent = DreamerV2Config(**{**AGENT, **agent_overrides})
    cfg = TrainConfig(steps=steps, seed=seed, **TRAIN)
    run_dir = Path(out) / f"seed{seed}"
    train(cartpole, agent, cfg, run_dir, force=True, progress=progress)
    with (run_dir / "metrics.csv").open() as f:
        rows = [(int(r["env_step"]), float(r["return"])) for r in csv.DictReader(f)]
    last = [r for _, r in rows[-10:]]
    return rows, sum(last) / len(last)


def main() -> int:
    """Run the check and print the curve."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps", type=int, default=20_000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="runs/cartpole")
    p.add_argument("--train-every", type=int, default=AGENT["train_every"], help="env steps per update")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--threads", type=int, default=1, help="torch threads (1 is fastest for tiny nets on 2 cores)")
    args = p.parse_args()
    t0 = time.time()
    torch.set_num_threads(args.threads)
    rows, final = run(args.steps, args.seed, args.out, progress=not args.no_progress, train_every=args.train_every)
    print(f"{'env_step':>9} {'mean return (episodes ending in this 1k steps)':>48}")
    for k in range(0, args.steps, 1000):
        rets = [r for s, r in rows if k < s <= k + 1000]
        if rets:
            print(f"{k + 1000:>9} {sum(rets) / len(rets):>10.1f}  ({len(rets)} episodes)")
    print(f"mean return, last 10 episodes: {final:.1f}   ({time.time() - t0:.0f} s)")
    return 0 if final >= 300 else 1


if __name__ == "__main__":
    sys.exit(main())
