"""Roll a policy out in a recipe's environment; print each episode's return and distance, optionally a video."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from embody.commands.common import add_recipe_arguments, load_recipe
from embody.errors import UserError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """RECIPE, --set, --policy, --episodes, --steps, --seed, --video."""
    add_recipe_arguments(parser)
    parser.add_argument("--policy", choices=["random"], default="random", help="the policy to roll out")
    parser.add_argument("--episodes", type=int, default=1)
    parser.add_argument("--steps", type=int, help="steps per episode (default: the recipe's episode length)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--video", type=Path, help="write an mp4 of the first episode")


def run(args: argparse.Namespace) -> int:
    """Run the episodes with the uniform random policy."""
    from embody.sim.simulation import Simulation

    if args.episodes < 1:
        raise UserError(f"--episodes must be at least 1, got {args.episodes}")
    recipe = load_recipe(args)
    sim = Simulation(recipe)
    sim.seed(args.seed)
    rng = np.random.default_rng(args.seed)
    steps = args.steps or sim.episode_steps
    frames = []
    for episode in range(args.episodes):
        sim.reset()
        x0, ret = float(sim.data.qpos[0]), 0.0
        for _ in range(steps):
            step = sim.step(int(rng.integers(sim.num_actions)))
            ret += step.reward
            if args.video and episode == 0:
                frames.append(sim.render())
            if step.terminated or step.truncated:
                break
        distance = float(sim.data.qpos[0]) - x0
        print(f"episode {episode}: return {ret:.2f}, distance {distance:.2f} m, {sim.t} steps")
    if args.video:
        import imageio.v2 as imageio

        args.video.parent.mkdir(parents=True, exist_ok=True)
        imageio.mimwrite(args.video, frames, fps=round(1 / sim.control_dt), macro_block_size=1)
        print(f"wrote {args.video} ({len(frames)} frames)")
    return 0
