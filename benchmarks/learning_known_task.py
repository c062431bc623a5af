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
import yaml

from embody.agents.dreamerv2 import DreamerV2Config
from embody.training.config import TrainConfig
from embody.training.loop import train

# The tiny agent with a few CartPole-specific choices, all plain config overrides (results: seed 0, 2 busy cores).
# Learning rates above DreamerV2's Atari set (model 3e-4, actor 1e-4, critic 2e-4), because the budget is only
# 20k env steps (~2k updates): last-10 mean 310 in 14 min. Tried and rejected: one update every 5 env steps (263,
# 26 min) and actor lr 2e-4 (500 from 2.5k to 8.5k steps, then unstable: 284). fp32: tiny matmuls gain nothing
# from bf16 casts. Pass --eval-every to also print greedy evaluations (it changes the RNG stream).
AGENT = {"size": "tiny", "precision": "fp32", "train_every": 10, "model_lr": 3e-4, "actor_lr": 1e-4,
         "critic_lr": 2e-4}  # fmt: skip
TRAIN = {"prefill_episodes": 10, "pretrain_updates": 100, "eval_every": 0, "eval_episodes": 3,
         "checkpoint_every": 100_000, "log_every": 1_000, "replay_capacity": 100_000, "save_episodes": False}  # fmt: skip


def cartpole() -> Any:
    """CartPole-v1 through TorchRL (state vector, one-hot action)."""
    from torchrl.envs import GymEnv

    return GymEnv("CartPole-v1")


def run(steps: int = 20_000, seed: int = 0, out: str | Path = "runs/cartpole", progress: bool = True,
        eval_every: int = 0, **agent_overrides: Any) -> tuple[list[tuple[int, float]], float]:  # fmt: skip
    """Train and return ([(env_step, return) per episode], mean return of the last 10 episodes)."""
    agent = DreamerV2Config(**{**AGENT, **agent_overrides})
    cfg = TrainConfig(**{**TRAIN, "steps": steps, "seed": seed, "eval_every": eval_every})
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
    p.add_argument("--agent", action="append", default=[], metavar="KEY=VALUE", help="agent config override")
    p.add_argument("--eval-every", type=int, default=0, help="greedy evaluation (3 episodes) every N env steps")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--threads", type=int, default=1, help="torch threads (1 is fastest for tiny nets on 2 cores)")
    args = p.parse_args()
    t0 = time.time()
    torch.set_num_threads(args.threads)
    over = {k: yaml.safe_load(v) for k, v in (item.split("=", 1) for item in args.agent)}
    rows, final = run(args.steps, args.seed, args.out, progress=not args.no_progress, eval_every=args.eval_every,
                      train_every=args.train_every, **over)  # fmt: skip
    print(f"{'env_step':>9} {'mean return (episodes ending in this 1k steps)':>48}")
    for k in range(0, args.steps, 1000):
        rets = [r for s, r in rows if k < s <= k + 1000]
        if rets:
            print(f"{k + 1000:>9} {sum(rets) / len(rets):>10.1f}  ({len(rets)} episodes)")
    evals = Path(args.out) / f"seed{args.seed}" / "eval.csv"
    if evals.exists():
        with evals.open() as f:
            print("greedy eval (mean of 3):", ", ".join(f"{r['env_step']}: {float(r['return']):.0f}"
                                                     for r in csv.DictReader(f)))  # fmt: skip
    print(f"mean return, last 10 episodes: {final:.1f}   ({time.time() - t0:.0f} s)")
    return 0 if final >= 300 else 1


if __name__ == "__main__":
    sys.exit(main())
