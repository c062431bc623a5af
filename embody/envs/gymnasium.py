"""A Gymnasium adapter, for users of other RL libraries: `embody.envs.gymnasium.make("presets/passive_walk.yaml")`."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
from pydantic import BaseModel

from embody.recipe import load
from embody.sim.simulation import Simulation


class EmbodyGymEnv(gymnasium.Env):
    """Discrete(n) actions; a uint8 (C, H, W) or float32 vector observation; reward terms and diagnostics in info."""

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(self, recipe: BaseModel, render_mode: str | None = None) -> None:
        self.sim = Simulation(recipe)
        self.render_mode = render_mode
        shape = self.sim.observation_shape()
        if recipe.observation.type == "pixels":
            self.observation_space = gymnasium.spaces.Box(0, 255, shape=shape, dtype=np.uint8)
        else:
            self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, shape=shape, dtype=np.float32)
        self.action_space = gymnasium.spaces.Discrete(self.sim.num_actions)
        self.metadata = {**self.metadata, "render_fps": round(1 / self.sim.control_dt)}

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """Stand the robot up; `seed` seeds the reset noise."""
        super().reset(seed=seed)
        if seed is not None:
            self.sim.seed(seed)
        return self.sim.reset(), {}

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict]:
        """One control step."""
        out = self.sim.step(int(action))
        info = {"reward_terms": out.terms, "diagnostics": out.diagnostics}
        return out.observation, out.reward, out.terminated, out.truncated, info

    def render(self) -> np.ndarray:
        """An RGB frame from the tracking camera."""
        return self.sim.render()

    def close(self) -> None:
        """Free the renderer."""
        self.sim.close()


def make(recipe: BaseModel | str | Path, overrides: list[str] | None = None, **kwargs: Any) -> EmbodyGymEnv:
    """A Gymnasium env from a recipe or a recipe path with `a.b=value` overrides."""
    if not isinstance(recipe, BaseModel):
        recipe = load(recipe, overrides)
    return EmbodyGymEnv(recipe, **kwargs)
