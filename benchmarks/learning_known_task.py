"""Learning check on a known task: DreamerV2 (or PPO) with the shipped defaults on a Gymnasium task from its state.

Default: CartPole-v1, 3 seeds × 20,000 env steps, the tiny agent and every other setting as shipped
(``DreamerV2Config(size="tiny")``, ``TrainConfig()``); only the budget, the seed and bookkeeping (no
evaluations, no npz files, no mid-run checkpoints) are set here. Prints the learning curve of each seed (mean
return per 1,000 steps), its last-10-episode mean and its wall time, and writes ``curves.png`` beside the runs.
For CartPole the check passes when every seed's last-10 mean is at least 350 and their mean at least 430 (a
random policy gets about 22). ``--agent-type ppo`` checks the model-free baseline instead: 100,000 env steps and
every seed's last-10 mean at least 475. Any Gymnasium id with discrete actions works (``--task``); the
thresholds are CartPole's, so other tasks only print.

    python benchmarks/learning_known_task.py [--agent-type dreamerv2|ppo] [--task CartPole-v1] [--seeds 0,1,2]
        [--jobs 3] [--out runs/known] [--agent KEY=VALUE ...] [--train KEY=VALUE ...]

``--agent`` and ``--train`` override one field of the agent or train config for a probe; the check is of the
defaults. ``benchmarks/diagnostics/known_task_diagnosis.py`` then says how a run's episodes end.
"""

from __future__ import annotations

import argparse
import csv
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import yaml

# (every seed's last-10 mean, the mean over seeds) and the budget, per agent type
FLOOR = {"dreamerv2": {"CartPole-v1": (350.0, 430.0)}, "ppo": {"CartPole-v1": (475.0, 475.0)}}
STEPS = {"dreamerv2": 20_000, "ppo": 100_000}
BOOKKEEPING = {"eval_every": 0, "checkpoint_every": 10**9, "save_episodes": False}


def run(
    task: str = "CartPole-v1",
    steps: int = 20_000,
    seed: int = 0,
    out: str | Path = "runs/known",
    progress: bool = False,
    threads: int = 1,
    train_overrides: dict[str, Any] | None = None,
    agent_type: str = "dreamerv2",
    **agent_overrides: Any,
) -> tuple[list[tuple[int, float]], float, float]:
    """Train one seed; return ([(env_step, return) per episode], last-10-episode mean, wall seconds)."""
    import torch
    from torchrl.envs import GymEnv

    from embody.agents.dreamerv2 import DreamerV2Config
    from embody.agents.ppo.config import PPOConfig
    from embody.training.config import TrainConfig
    from embody.training.loop import train

    torch.set_num_threads(threads)
    t0 = time.time()
    if agent_type == "ppo":
        agent: Any = PPOConfig(**agent_overrides)
    else:
        agent = DreamerV2Config(**{"size": "tiny", **agent_overrides})
    cfg = TrainConfig(steps=steps, seed=seed, **{**BOOKKEEPING, **(train_overrides or {})})
    run_dir = Path(out) / agent_type / task / f"seed{seed}"
    train(lambda: GymEnv(task), agent, cfg, run_dir, force=True, progress=progress)
    with (run_dir / "metrics.csv").open() as f:
        rows = [(int(r["env_step"]), float(r["return"])) for r in csv.DictReader(f)]
    last = [r for _, r in rows[-10:]]
    return rows, sum(last) / len(last), time.time() - t0


def plot(curves: dict[int, list[tuple[int, float]]], task: str, path: Path, agent_type: str) -> None:
    """Each seed's episode returns and their running mean of 10, against env steps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(7, 4))
    for seed, rows in curves.items():
        steps, rets = np.array([s for s, _ in rows]), np.array([r for _, r in rows])
        w = min(10, len(rets))
        line = ax.plot(steps[w - 1 :], np.convolve(rets, np.ones(w) / w, mode="valid"), label=f"seed {seed}")
        ax.plot(steps, rets, ".", alpha=0.2, color=line[0].get_color())
    ax.set_xlabel("env step")
    ax.set_ylabel("episode return (mean of last 10)")
    ax.set_title(f"{agent_type} (shipped defaults) on {task}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> int:
    """Run the seeds, print curves and times, write the PNG, and check CartPole's floor."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", default="CartPole-v1", help="a Gymnasium id with a discrete action space")
    p.add_argument("--agent-type", choices=list(STEPS), default="dreamerv2")
    p.add_argument("--steps", type=int, help="env steps per seed (default: 20,000 for dreamerv2, 100,000 for ppo)")
    p.add_argument("--seeds", default="0,1,2")
    p.add_argument("--jobs", type=int, default=1, help="seeds run in parallel processes")
    p.add_argument("--threads", type=int, default=1, help="torch threads per process")
    p.add_argument("--out", default="runs/known")
    p.add_argument("--agent", action="append", default=[], metavar="KEY=VALUE", help="agent config override")
    p.add_argument("--train", action="append", default=[], metavar="KEY=VALUE", help="train config override")
    args = p.parse_args()
    over, train_over = (
        {k: yaml.safe_load(v) for k, v in (item.split("=", 1) for item in items)} for items in (args.agent, args.train)
    )
    seeds = [int(s) for s in args.seeds.split(",")]
    args.steps = args.steps or STEPS[args.agent_type]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        futures = {
            s: pool.submit(
                run, args.task, args.steps, s, args.out, False, args.threads, train_over, args.agent_type, **over
            )
            for s in seeds
        }
        results = {s: f.result() for s, f in futures.items()}
    for seed, (rows, final, seconds) in results.items():
        curve = []
        for k in range(0, args.steps, 1000):
            rets = [r for s, r in rows if k < s <= k + 1000]
            curve.append(f"{sum(rets) / len(rets):.0f}" if rets else "-")
        print(f"seed {seed}: last-10 mean {final:.1f}, wall {seconds / 60:.1f} min; per 1k steps: {' '.join(curve)}")
    finals = [r[1] for r in results.values()]
    print(f"mean over seeds of the last-10 means: {statistics.mean(finals):.1f}")
    png = Path(args.out) / args.agent_type / args.task / "curves.png"
    plot({s: r[0] for s, r in results.items()}, args.task, png, args.agent_type)
    print(f"curves: {png}")
    if args.task not in FLOOR[args.agent_type]:
        return 0
    each, mean = FLOOR[args.agent_type][args.task]
    ok = min(finals) >= each and statistics.mean(finals) >= mean
    print(f"{'PASS' if ok else 'FAIL'}: every seed ≥ {each:.0f} and mean ≥ {mean:.0f}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
