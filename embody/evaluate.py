"""Evaluate a trained run: its final policy, trained on level ground, on each slope (the paper's Fig. 8).

Writes RUN_DIR/eval/: slope{angle:+g}/ep{n:03d}.npz trajectories, summary.csv (slope, episode, distance,
energy_kj, positive_work_kj, return, the gait metrics and label of `embody.analysis.gait`, and the limit cycle's
max |Floquet multiplier|, section count and cost of transport of `embody.analysis.stability`), frames for the
snapshot strip, the world model's open-loop predictions, and with `video` an mp4 per slope. Each episode file
also holds the body's `mass` [kg], which the cost of transport needs.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import numpy as np
import torch

from embody.analysis.gait import episode_gait
from embody.analysis.stability import stability_row
from embody.analysis.summary import episode_summary
from embody.envs.keys import observation_key
from embody.envs.torchrl import make_env
from embody.recipe import load
from embody.rundir import RunDir, open_run
from embody.training.checkpoint import newest_state
from embody.training.episode import run_episode
from embody.training.loop import make_agent

SNAPSHOT_EVERY = 5  # control steps between stored snapshot frames (0.25 s)
FRAME_SIZE = (128, 160)  # multiples of 16, as video codecs want


def load_agent(run: RunDir, env: Any, device: str = "cpu") -> Any:
    """The run's agent with the weights of its newest readable checkpoint (a damaged newer one is skipped)."""
    recipe = load(run.recipe)
    agent = make_agent(recipe.agent, env.observation_spec, env.action_spec, device)
    _, state = newest_state(run.checkpoints, map_location=device)
    agent.load_state_dict(state["agent"])
    return agent


def _episode(env: Any, agent: Any, obs_key: str, every: int | None) -> tuple[Any, list[np.ndarray]]:
    """One greedy episode; with `every`, an RGB frame each `every` control steps."""
    frames: list[np.ndarray] = []

    def grab() -> None:
        if every and env.sim.t % every == 0:
            frames.append(env.sim.render(FRAME_SIZE[1], FRAME_SIZE[0]))

    return run_episode(env, agent, obs_key, explore=False, on_step=grab), frames


def evaluate(
    run_dir: str | Path,
    slopes: list[float],
    episodes: int = 1,
    video: bool = False,
    device: str = "cpu",
    seed: int = 0,
) -> Path:
    """Run the final policy greedily on each slope; return the eval directory."""
    from embody.analysis.media import write_video

    run = open_run(run_dir)
    run.eval.mkdir(exist_ok=True)
    # The greedy actor still samples the world model's latent state: the same seed gives the same evaluation.
    torch.manual_seed(seed)
    rows = []
    agent = None
    for angle in slopes:
        env = make_env(run.recipe, [f"terrain.angle={angle}"], seed=seed)
        agent = agent or load_agent(run, env, device)
        obs_key = observation_key(env.observation_spec)
        folder = run.slope(angle)
        folder.mkdir(exist_ok=True)
        for n in range(episodes):
            every = (1 if video else SNAPSHOT_EVERY if angle == 0 else None) if n == 0 else None
            ep, frames = _episode(env, agent, obs_key, every)
            arrays = {**ep.arrays(env.control_dt), "mass": np.float64(env.sim.model.body_subtreemass[0])}
            np.savez_compressed(folder / f"ep{n:03d}.npz", **arrays)
            metrics = episode_gait(arrays, env.control_dt)
            gait_row = metrics.row() if metrics else {}
            stability = stability_row(arrays, env.control_dt)
            rows.append({"slope": angle, "episode": n, **episode_summary(arrays), **gait_row, **stability})
            if video and n == 0:
                write_video(np.stack(frames), run.slope_video(angle), fps=round(1 / env.control_dt), scale=1)
            if angle == 0 and n == 0:
                snapshots = np.stack(frames[:: SNAPSHOT_EVERY // every])
                np.savez_compressed(run.snapshots, frames=snapshots, dt=env.control_dt * SNAPSHOT_EVERY)
                if obs_key == "pixels" and "openloop" in agent.capabilities:
                    _openloop(agent, ep, run.openloop)
        env.close()
    with open(run.eval_summary, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return run.eval


def _openloop(agent: Any, ep: Any, path: Path, context: int = 5, length: int = 50) -> None:
    obs, prev_action = ep.observations()
    real, imagined = agent.openloop(obs[:length], prev_action[:length], context)
    np.savez_compressed(path, real=real[:, 0].numpy(), imagined=imagined[:, 0].numpy(), context=context)
