"""EmbodyEnv steps/s against a bare MuJoCo loop over the same compiled model, substeps and render.

Run: MUJOCO_GL=egl python benchmarks/env_throughput.py [--recipe presets/passive_walk.yaml] [--steps 300]
The two loops are interleaved over several rounds so that machine noise hits both alike; the ratio is the figure.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

from embody.envs.torchrl import make_env  # noqa: E402
from embody.sim.compose import CAMERA, RIG  # noqa: E402


def bare_loop(env, actions: np.ndarray) -> float:
    """The same work without the framework: set ctrl, N substeps, render; seconds per step."""
    sim = env.sim
    m, d = sim.model, mujoco.MjData(sim.model)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    renderer = mujoco.Renderer(m, *sim.observation_shape()[1:])
    ctrl = sim.composed.actions.ctrl
    rig, height = m.body_mocapid[m.body(RIG).id], sim.parts.standing_height
    start = time.perf_counter()
    for a in actions:
        d.ctrl[:] = ctrl[a]
        for _ in range(sim.substeps):
            mujoco.mj_step(m, d)
        d.mocap_pos[rig] = (d.qpos[0], 0.0, height)  # the same camera, following the robot
        mujoco.mj_kinematics(m, d)
        renderer.update_scene(d, camera=CAMERA)
        renderer.render()
    elapsed = time.perf_counter() - start
    renderer.close()
    return elapsed / len(actions)


def env_loop(env, actions: np.ndarray) -> float:
    """EmbodyEnv.step with one-hot actions, including the tensordict round trip; seconds per step."""
    td = env.reset()
    onehot = torch.eye(env.action_spec.shape[-1], dtype=torch.int64)
    start = time.perf_counter()
    for a in actions:
        td["action"] = onehot[a]
        td = env.step(td)["next"]
        if td["done"].item():
            td = env.reset()
    return (time.perf_counter() - start) / len(actions)


def main() -> None:
    """Print steps/s of both loops and their ratio."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--recipe", default="presets/passive_walk.yaml")
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    env = make_env(args.recipe, seed=0)
    actions = np.random.default_rng(0).integers(env.action_spec.shape[-1], size=args.steps)
    env_loop(env, actions[:20])  # warm-up: allocations, renderer context
    bare, fw = [], []
    for _ in range(args.rounds):
        bare.append(bare_loop(env, actions))
        fw.append(env_loop(env, actions))
    b, f = float(np.median(bare)), float(np.median(fw))
    print(f"recipe: {args.recipe}; {env.sim.substeps} substeps + {env.sim.observation_shape()} render per step")
    print(f"bare MuJoCo: {1 / b:8.1f} steps/s ({b * 1e3:.2f} ms/step)")
    print(f"EmbodyEnv:   {1 / f:8.1f} steps/s ({f * 1e3:.2f} ms/step)")
    print(f"ratio EmbodyEnv / bare = {b / f:.3f} (target >= 0.90)")


if __name__ == "__main__":
    main()
